// ironbag dataset sweethome3d: the built-in data set rendered from Debian's sweethome3d-furniture
// models by the virtual PrimeSense sensor (library: ironbag/sim/catalog_dataset.hpp).
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/sim/catalog_dataset.hpp"

namespace ironbag::cli {

namespace {
constexpr int kProgressSteps = 20;  // a progress line every 5 %

struct Sh3dOptions {
  std::string catalog, out, unknown_out, classes, unknown_classes = "toy,rock,plant", preset = "quick";
  std::string furniture = sim::kDefaultFurnitureDir, format, resolution, capture;  // empty: the preset's
  double frame_rate_hz = 0;  // 0: the preset's
  double region_margin_m = *sim::ScanConfig{}.region_margin_m;
  bool no_region = false;
  int scans_per_class = 0;
  int objects_per_class = 0;  // 0: all
  sim::ShapeVariation variation;
  std::uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;
};

// Progress lines on stderr: every skipped model, and the render stage in 5 % steps.
sim::DatasetProgressCallback progress_printer(bool quiet) {
  auto last = std::make_shared<int>(-1);
  return [quiet, last](const sim::DatasetProgress& p) {
    if (!p.message.empty()) std::fprintf(stderr, "warning: %s\n", p.message.c_str());
    if (quiet || p.total == 0) return;
    const int step = static_cast<int>(p.done * kProgressSteps / p.total);
    if (p.stage == "load" && p.done == p.total) std::fprintf(stderr, "loaded %zu models\n", p.total);
    if (p.stage == "render" && step != *last) {
      *last = step;
      std::fprintf(stderr, "rendered %zu/%zu scans (%d%%)\n", p.done, p.total, step * 100 / kProgressSteps);
    }
  };
}

void print_summary(const sim::DatasetSummary& s, const sim::ViewConfig& views) {
  std::printf("objects: %d, scans: %zu, %.1f MB, %.1f s\n", s.objects, s.scans, static_cast<double>(s.bytes) / 1e6, s.seconds);
  if (views.capture == sim::Capture::Walk) std::printf("capture: walk at %g Hz\n", views.frame_rate_hz);
  else std::printf("capture: independent views\n");
  for (const auto& c : s.classes)
    std::printf("  %-12s %s %3d objects %6zu scans\n", c.name.c_str(), c.unknown ? "(unknown)" : "         ", c.objects, c.scans);
  std::printf("points per scan: min %zu, median %zu, max %zu\n", s.points_min, s.points_median, s.points_max);
  if (s.dropped_views > 0 && views.capture == sim::Capture::Walk)
    std::printf("walk frames dropped (too few points): %d\n", s.dropped_views);
  else if (s.dropped_views > 0)
    std::printf("views dropped (too few points after redrawing): %d\n", s.dropped_views);
  std::printf("skipped models: %zu\n", s.skipped.size());
  for (const auto& k : s.skipped) std::printf("  %s/%s: %s\n", k.class_name.c_str(), k.instance.c_str(), k.reason.c_str());
}

void run(const Sh3dOptions& o) {
  sim::DatasetOptions d = sim::DatasetOptions::from_preset(sim::preset_from_string(o.preset));
  if (o.scans_per_class > 0) d.scans_per_class = d.unknown_scans_per_class = o.scans_per_class;
  d.objects_per_class = o.objects_per_class;
  d.furniture_dir = o.furniture;
  d.out_dir = o.out;
  d.unknown_out_dir = o.unknown_out;
  d.classes = split_list(o.classes);
  d.unknown_classes = split_list(o.unknown_classes);
  if (!o.format.empty()) d.format = sim::scan_format_from_string(o.format);
  if (o.resolution == "qvga") d.scan.sensor.intrinsics = CameraIntrinsics::qvga();
  else if (o.resolution == "vga") d.scan.sensor.intrinsics = CameraIntrinsics::vga();
  else if (!o.resolution.empty()) throw InputError("--resolution must be vga or qvga, not '" + o.resolution + "'");
  if (!o.capture.empty()) d.scan.views.capture = sim::capture_from_string(o.capture);
  if (o.frame_rate_hz > 0) d.scan.views.frame_rate_hz = o.frame_rate_hz;
  d.scan.region_margin_m = region_margin(o.region_margin_m, o.no_region);
  d.variation = o.variation;
  d.seed = o.seed;
  d.threads = o.threads;
  print_summary(sim::build_catalog_dataset(sim::read_catalog(o.catalog), d, progress_printer(o.quiet)), d.scan.views);
}
}  // namespace

void add_dataset_sweethome3d(CLI::App& dataset) {
  auto opt = std::make_shared<Sh3dOptions>();
  auto* cmd = dataset.add_subcommand("sweethome3d",
      "Scans rendered by a virtual PrimeSense sensor from the sweethome3d-furniture models");
  cmd->add_option("--catalog", opt->catalog, "Catalog TSV (e.g. ../shared/data/sweethome3d-classes.tsv)")->required();
  cmd->add_option("--out", opt->out, "Folder for the known classes: OUT/<class>/<object>/<scan>")->required();
  cmd->add_option("--unknown-out", opt->unknown_out, "Folder for the unknown classes (not rendered without it)");
  cmd->add_option("--preset", opt->preset, "quick (~300 scans per class, views, PCD), paper (5000 per known "
                                           "class, 4000 per unknown class, 30 Hz walks, PNG) or views (1000 per "
                                           "class, views, PNG: training for new objects); all VGA")
      ->capture_default_str();
  cmd->add_option("--scans-per-class", opt->scans_per_class, "Scans per class, known and unknown (overrides the preset)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--classes", opt->classes, "Only these classes, comma-separated (default: all)");
  cmd->add_option("--objects-per-class", opt->objects_per_class,
                  "At most N objects of each known class, drawn with the seed (the paper recorded 5; default: all)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--unknown-classes", opt->unknown_classes, "Classes written to --unknown-out")->capture_default_str();
  cmd->add_option("--format", opt->format, "pcd (binary, float x y z; quick's choice) or png (16-bit mm + JSON "
                                           "intrinsics, a seventh of the size; paper's and views' choice)")
      ->check(CLI::IsMember({"pcd", "png"}));
  cmd->add_option("--resolution", opt->resolution, "vga (640x480, every preset's choice) or qvga (320x240, the "
                                                   "sensor's other mode, a quarter of the points; see docs/sim.md)")
      ->check(CLI::IsMember({"vga", "qvga"}));
  cmd->add_option("--capture", opt->capture, "views (independent random poses; quick's and views' choice) or walk (each object's "
                                             "scans one walk around it, as the paper recorded; paper's choice)")
      ->check(CLI::IsMember({"views", "walk"}));
  cmd->add_option("--frame-rate", opt->frame_rate_hz, "Frames per second of a walk [Hz] (default 30, the Xtion's; "
                                                      "ignored for views)")
      ->check(CLI::PositiveNumber);
  add_region_options(*cmd, opt->region_margin_m, opt->no_region);
  cmd->add_option("--variants", opt->variation.variants,
                  "Shape variants of every known object, its scans spread over them: the model, then mirrored "
                  "and rescaled copies (1 = the model only)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--variant-scale", opt->variation.scale,
                  "Variants' overall size change: a factor in [1/(1+S), 1+S]")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--variant-aspect", opt->variation.aspect,
                  "Variants' further change of each axis: a factor in [1/(1+A), 1+A]")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--furniture-dir", opt->furniture, "Folder of the .sh3f archives")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "Random seed (same seed, same data set)")->capture_default_str();
  cmd->add_option("--threads", opt->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "No progress lines (warnings and the summary are still printed)");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace ironbag::cli
