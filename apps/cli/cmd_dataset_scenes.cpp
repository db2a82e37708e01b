// ironbag dataset scenes: rooms of several sweethome3d-furniture models rendered by the virtual
// PrimeSense sensor with per-pixel ground truth (library: ironbag/sim/scene_dataset.hpp).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/sim/scene_dataset.hpp"

namespace ironbag::cli {

namespace {
constexpr int kProgressSteps = 20;  // a progress line every 5 %

struct ScenesOptions {
  std::string catalog, out, objects = "2-6", classes, unknown_classes = "toy,rock,plant,mixed";
  std::string resolution = "vga", furniture = sim::kDefaultFurnitureDir;
  int scenes = 0, poses = 3, threads = 0;
  bool walls = false, quiet = false;
  std::uint64_t seed = 1;
};

// "N" or "MIN-MAX", 1 <= MIN <= MAX.
void parse_objects(const std::string& text, int& lo, int& hi) {
  const std::string bad = "--objects must be N or MIN-MAX with 1 <= MIN <= MAX, not '" + text + "'";
  const auto dash = text.find('-');
  try {
    std::size_t used = 0;
    lo = std::stoi(text.substr(0, dash), &used);
    if (used != (dash == std::string::npos ? text.size() : dash)) throw InputError(bad);
    hi = lo;
    if (dash != std::string::npos) {
      const std::string rest = text.substr(dash + 1);
      hi = std::stoi(rest, &used);
      if (used != rest.size()) throw InputError(bad);
    }
  } catch (const std::logic_error&) {  // stoi: not a number, or out of range
    throw InputError(bad);
  }
  if (lo < 1 || hi < lo) throw InputError(bad);
}

sim::DatasetProgressCallback progress_printer(bool quiet) {
  auto last = std::make_shared<int>(-1);
  return [quiet, last](const sim::DatasetProgress& p) {
    if (!p.message.empty()) std::fprintf(stderr, "warning: %s\n", p.message.c_str());
    if (quiet || p.total == 0) return;
    const int step = static_cast<int>(p.done * kProgressSteps / p.total);
    if (p.stage == "load" && p.done == p.total) std::fprintf(stderr, "loaded %zu models\n", p.total);
    if (p.stage == "render" && step != *last) {
      *last = step;
      std::fprintf(stderr, "rendered %zu/%zu frames (%d%%)\n", p.done, p.total, step * 100 / kProgressSteps);
    }
  };
}

void print_summary(const sim::SceneDatasetSummary& s) {
  std::printf("scenes: %d, frames: %zu, objects: %zu, walls: %zu, %.1f MB, %.1f s\n", s.scenes, s.frames, s.objects,
              s.walls, static_cast<double>(s.bytes) / 1e6, s.seconds);
  std::printf("  %-12s %9s %8s %8s %12s\n", "class", "", "objects", "in view", "half visible");
  for (const auto& c : s.classes)
    std::printf("  %-12s %9s %8zu %8zu %12zu\n", c.name.c_str(), c.unknown ? "(unknown)" : "", c.objects, c.in_view,
                c.half_visible);
  std::printf("object frames in view with under 90%% visible: %zu\n", s.occluded);
  if (s.left_out > 0) std::printf("objects left out (no place found): %zu\n", s.left_out);
  std::printf("skipped models: %zu\n", s.skipped.size());
  for (const auto& k : s.skipped) std::printf("  %s/%s: %s\n", k.class_name.c_str(), k.instance.c_str(), k.reason.c_str());
}

void run(const ScenesOptions& o) {
  sim::SceneDatasetOptions d;
  d.furniture_dir = o.furniture;
  d.out_dir = o.out;
  d.scenes = o.scenes;
  d.poses = o.poses;
  parse_objects(o.objects, d.min_objects, d.max_objects);
  d.classes = split_list(o.classes);
  d.unknown_classes = split_list(o.unknown_classes);
  d.layout.walls = o.walls;
  d.sensor.intrinsics = o.resolution == "qvga" ? CameraIntrinsics::qvga() : CameraIntrinsics::vga();
  d.seed = o.seed;
  d.threads = o.threads;
  d.validate();  // before anything is read or written
  if (!std::filesystem::is_regular_file(o.catalog))
    throw IoError(o.catalog, "no such catalog file (the project's catalog is ../shared/data/sweethome3d-classes.tsv; "
                             "sweethome3d-classes.md describes its columns)");
  print_summary(sim::build_scene_dataset(sim::read_catalog(o.catalog), d, progress_printer(o.quiet)));
}
}  // namespace

void add_dataset_scenes(CLI::App& dataset) {
  auto opt = std::make_shared<ScenesOptions>();
  auto* cmd = dataset.add_subcommand("scenes",
      "Rooms of several sweethome3d-furniture models on a floor (optionally walls), rendered by a virtual "
      "PrimeSense sensor from a few poses, with per-pixel ground truth (docs/sim.md \"Scenes\")");
  cmd->add_option("--catalog", opt->catalog, "Catalog TSV (e.g. ../shared/data/sweethome3d-classes.tsv)")->required();
  cmd->add_option("--out", opt->out, "Output folder: OUT/scene-NNNN/frame-KK.png + .json, truth in OUT/scene-NNNN/truth/")
      ->required();
  cmd->add_option("--scenes", opt->scenes, "Number of scenes")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--objects", opt->objects, "Objects per scene: N or MIN-MAX, drawn uniformly")->capture_default_str();
  cmd->add_flag("--walls", opt->walls, "A wall behind the objects, and in half of the scenes a second one at a corner");
  cmd->add_option("--poses", opt->poses, "Frames per scene (camera poses)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--classes", opt->classes, "Draw objects of these classes only, comma-separated (default: all)");
  cmd->add_option("--unknown-classes", opt->unknown_classes, "Classes marked unknown (known: false) in the truth")
      ->capture_default_str();
  cmd->add_option("--resolution", opt->resolution, "vga (640x480) or qvga (320x240)")
      ->capture_default_str()->check(CLI::IsMember({"vga", "qvga"}));
  cmd->add_option("--furniture-dir", opt->furniture, "Folder of the .sh3f archives")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "Random seed (same seed, same files)")->capture_default_str();
  cmd->add_option("--threads", opt->threads, "Threads (0 = all cores)")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", opt->quiet, "No progress lines (warnings and the summary are still printed)");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace ironbag::cli
