#include "ironbag/sim/catalog_dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/depth_sensor_rng.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/scanner_folder.hpp"

namespace ironbag::sim {
namespace fs = std::filesystem;
namespace {
constexpr int kQuickScans = 300;
constexpr int kPaperKnownScans = 5000;      // paper section III: 2,000-5,000 images per category
constexpr int kPaperUnknownScans = 4000;    // 3 unknown classes: about 12,000 unknown scans
// Views of every object from every side, distance and height: a model trained on them knows new
// objects better than one trained on the paper preset's walks, even on walks (docs/studies.md).
constexpr int kViewsScans = 1000;
// The Xtion's depth frame rate in VGA, the mode the paper recorded and the presets render.
constexpr double kXtionFrameRateHz = 30.0;

struct Job {
  const CatalogEntry* entry = nullptr;
  bool unknown = false;
  std::optional<Mesh> mesh;   // placed; freed once the object is scanned
  bool loaded = false;
  std::string skip_reason;
  int views = 0;
};

template <typename T, typename U>
bool contains(const std::vector<T>& v, const U& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::vector<Job> select_jobs(const std::vector<CatalogEntry>& catalog, const DatasetOptions& o) {
  for (const auto& c : o.classes) {
    const bool known = std::any_of(catalog.begin(), catalog.end(), [&](const CatalogEntry& e) { return e.class_name == c; });
    if (!known) throw InputError("class '" + c + "' is not in the catalog");
  }
  std::vector<Job> jobs;
  for (const auto& e : catalog) {
    if (!o.classes.empty() && !contains(o.classes, e.class_name)) continue;
    const bool unknown = contains(o.unknown_classes, e.class_name);
    if (unknown && o.unknown_out_dir.empty()) continue;
    jobs.push_back({&e, unknown, std::nullopt, false, "", 0});
  }
  return jobs;
}

// sweethome3d-classes.md "Geometry" (catalog_models.hpp).
void load(Job& job, const DatasetOptions& o) {
  try {
    job.mesh = load_catalog_model(*job.entry, o.furniture_dir);
    job.loaded = true;
  } catch (const std::exception& ex) {  // a broken model must not stop the data set
    job.mesh.reset();
    job.skip_reason = ex.what();
  }
}

// A known class with more than objects_per_class loaded objects keeps that many, drawn with the
// seed: the objects with the smallest hash of (seed, instance name), in catalog order. The draw
// depends only on the seed and the names, not on the standard library (std::shuffle is not
// specified to be the same everywhere).
void keep_drawn_objects(std::vector<Job*>& members, const DatasetOptions& o) {
  const auto limit = static_cast<std::size_t>(o.objects_per_class);
  if (limit == 0 || members.front()->unknown || members.size() <= limit) return;
  constexpr std::uint64_t kDrawStream = 0x6f626a65637473ULL;  // not the render seeds' hash
  auto key = [&](const Job* j) { return hash_combine(hash_combine(o.seed, kDrawStream), name_hash(j->entry->instance)); };
  std::vector<Job*> drawn = members;
  std::stable_sort(drawn.begin(), drawn.end(), [&](const Job* a, const Job* b) { return key(a) < key(b); });
  drawn.resize(limit);
  std::erase_if(members, [&](const Job* j) { return !contains(drawn, j); });
}

// Scans of a class spread evenly over its loaded (and drawn) objects (the first ones get the
// remainder); the others get no views and are not rendered.
void assign_views(std::vector<Job>& jobs, const DatasetOptions& o) {
  std::map<std::string, std::vector<Job*>> by_class;
  for (auto& j : jobs)
    if (j.mesh) by_class[j.entry->class_name].push_back(&j);
  for (auto& [name, members] : by_class) {
    keep_drawn_objects(members, o);
    const int total = members.front()->unknown ? o.unknown_scans_per_class : o.scans_per_class;
    const int n = static_cast<int>(members.size());
    for (int i = 0; i < n; ++i) members[static_cast<std::size_t>(i)]->views = total / n + (i < total % n ? 1 : 0);
  }
}

void validate(const DatasetOptions& o) {
  if (o.out_dir.empty()) throw InputError("data set: no output folder");
  if (o.scans_per_class < 0 || o.unknown_scans_per_class < 0) throw InputError("data set: negative scan count");
  if (o.objects_per_class < 0) throw InputError("data set: negative objects per class");
  if (o.threads < 0) throw InputError("data set: negative thread count");
  o.variation.validate();
  o.scan.validate();
}

void summarise(DatasetSummary& s, const std::vector<Job>& jobs, std::vector<std::size_t>& points) {
  std::map<std::string, std::size_t> index;
  for (const auto& j : jobs) {
    const std::string& c = j.entry->class_name;
    if (!index.count(c)) {
      index[c] = s.classes.size();
      s.classes.push_back({c, j.unknown, 0, 0});
    }
    if (!j.loaded) s.skipped.push_back({c, j.entry->instance, j.skip_reason});
  }
  std::sort(points.begin(), points.end());
  s.scans = points.size();
  if (!points.empty()) {
    s.points_min = points.front();
    s.points_median = points[points.size() / 2];
    s.points_max = points.back();
  }
}
}  // namespace

DatasetPreset preset_from_string(const std::string& name) {
  if (name == "quick") return DatasetPreset::Quick;
  if (name == "paper") return DatasetPreset::Paper;
  if (name == "views") return DatasetPreset::Views;
  throw InputError("preset must be quick, paper or views, not '" + name + "'");
}

DatasetOptions DatasetOptions::from_preset(DatasetPreset preset) {
  DatasetOptions o;
  // All: the sensor's VGA mode (640 x 480), as the paper recorded; it is 7 points more accurate
  // than QVGA on the quick set and 10 on the paper-scale one (docs/evaluation.md). Quick:
  // independent views (Capture::Views), so no two scans nearly coincide, written as PCD. Paper
  // scale: recorded as the paper recorded (section III: moving around the object, over 1,000
  // depth images a minute): each object's scans are the consecutive frames of one walk at the
  // Xtion's 30 Hz (Capture::Walk, docs/sim.md "Capture modes"); written as 16-bit depth PNG in
  // mm, the Xtion's own output, so the 37,000 scans take under 3 GB (as PCD they take 7.8 GB).
  // Views: independent views as quick, in PNG for the disk (8,000 scans: 0.2 GB, 2.4 GB as PCD).
  switch (preset) {
    case DatasetPreset::Quick:
      o.scans_per_class = o.unknown_scans_per_class = kQuickScans;
      break;
    case DatasetPreset::Paper:
      o.scans_per_class = kPaperKnownScans, o.unknown_scans_per_class = kPaperUnknownScans;
      o.scan.views.capture = Capture::Walk;
      o.scan.views.frame_rate_hz = kXtionFrameRateHz;
      o.format = ScanFormat::Png;
      break;
    case DatasetPreset::Views:
      o.scans_per_class = o.unknown_scans_per_class = kViewsScans;
      o.format = ScanFormat::Png;
      break;
  }
  return o;
}

DatasetSummary build_catalog_dataset(const std::vector<CatalogEntry>& catalog, const DatasetOptions& o,
                                     const DatasetProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  validate(o);
  require_furniture(o.furniture_dir);
  std::vector<Job> jobs = select_jobs(catalog, o);
  std::mutex report;
  auto notify = [&](const DatasetProgress& p) {
    if (!progress) return;
    const std::lock_guard lock(report);
    progress(p);
  };
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  std::atomic<std::size_t> loaded{0};
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {  // models load in parallel
      load(jobs[i], o);
      const std::string warning = jobs[i].mesh ? "" : "skipping " + jobs[i].entry->instance + ": " + jobs[i].skip_reason;
      notify({"load", ++loaded, jobs.size(), warning});
    });
  });
  assign_views(jobs, o);
  std::size_t total_views = 0;
  for (const auto& j : jobs) total_views += static_cast<std::size_t>(j.views);

  DatasetSummary summary;
  std::vector<FolderScanResult> results(jobs.size());
  std::atomic<std::size_t> rendered{0};
  // Largest meshes first: the pool stays busy to the end. Results never depend on the order.
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto size = [&](std::size_t i) { return jobs[i].mesh ? jobs[i].mesh->triangles.size() : 0; };
    return size(a) > size(b);
  });
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t k) {  // objects, views nested
      Job& j = jobs[order[k]];
      if (!j.mesh || j.views == 0) return;
      const CatalogEntry& e = *j.entry;
      FolderScanJob fj;
      fj.folder = (fs::path(j.unknown ? o.unknown_out_dir : o.out_dir) / e.class_name / e.instance).string();
      fj.class_name = e.class_name;
      fj.object = e.instance;
      fj.source = e.archive + ":" + e.model;
      fj.views = j.views;
      fj.config = o.scan;
      fj.format = o.format;
      fj.seed = hash_combine(o.seed, name_hash(e.instance));
      const auto tick = [&] { notify({"render", ++rendered, total_views, ""}); };
      if (j.unknown || o.variation.variants == 1) {
        results[order[k]] = scan_into_folder(*j.mesh, fj, tick);
      } else {
        constexpr std::uint64_t kVariantStream = 0x76617269616e74ULL;  // "variant": not a view seed
        const std::vector<VariantTransform> transforms = draw_variants(o.variation, hash_combine(fj.seed, kVariantStream));
        std::vector<Mesh> meshes;
        meshes.reserve(transforms.size());
        for (const auto& t : transforms) meshes.push_back(apply_variant(*j.mesh, t));
        results[order[k]] = scan_into_folder(meshes, transforms, fj, tick);
      }
      j.mesh.reset();  // free the memory of finished objects
    }, tbb::simple_partitioner{});
  });

  std::vector<std::size_t> points;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (jobs[i].views == 0) continue;
    summary.objects += 1;
    summary.dropped_views += results[i].dropped;
    summary.bytes += results[i].bytes;
    points.insert(points.end(), results[i].points.begin(), results[i].points.end());
  }
  summarise(summary, jobs, points);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (jobs[i].views == 0) continue;
    for (auto& c : summary.classes)
      if (c.name == jobs[i].entry->class_name) {
        c.objects += 1;
        c.scans += results[i].points.size();
      }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace ironbag::sim
