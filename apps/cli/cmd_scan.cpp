// ironbag scan: renders depth scans of one mesh with the virtual PrimeSense sensor
// (library: ironbag/sim/scanner_folder.hpp).
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/sim/mesh.hpp"
#include "ironbag/sim/scanner_folder.hpp"

namespace ironbag::cli {

namespace {
constexpr double kCmToM = 0.01;
constexpr int kProgressSteps = 10;

struct ScanOptions {
  std::string mesh, out, up = "y", format = "pcd", resolution = "vga", capture = "views";
  double frame_rate_hz = sim::ViewConfig{}.frame_rate_hz;
  double region_margin_m = *sim::ScanConfig{}.region_margin_m;
  bool no_region = false;
  int views = 0;
  std::vector<double> size_cm;
  std::uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;
};

void run(const ScanOptions& o) {
  sim::Placement placement;
  placement.up = sim::up_axis_from_string(o.up);
  if (!o.size_cm.empty()) placement.size_m = Eigen::Vector3d(o.size_cm[0], o.size_cm[1], o.size_cm[2]) * kCmToM;
  const sim::Mesh mesh = sim::place(sim::load_mesh(o.mesh), placement);
  sim::FolderScanJob job;
  job.folder = o.out;
  job.object = std::filesystem::path(o.mesh).stem().string();
  job.source = o.mesh;
  job.views = o.views;
  job.format = sim::scan_format_from_string(o.format);
  if (o.resolution == "qvga") job.config.sensor.intrinsics = CameraIntrinsics::qvga();
  else if (o.resolution != "vga") throw InputError("--resolution must be vga or qvga, not '" + o.resolution + "'");
  job.config.views.capture = sim::capture_from_string(o.capture);
  job.config.views.frame_rate_hz = o.frame_rate_hz;
  job.config.region_margin_m = region_margin(o.region_margin_m, o.no_region);
  job.seed = o.seed;
  int done = 0;
  auto progress = [&] {
    ++done;
    if (!o.quiet && (done * kProgressSteps / o.views != (done - 1) * kProgressSteps / o.views || done == o.views))
      std::fprintf(stderr, "rendered %d/%d views\n", done, o.views);
  };
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  sim::FolderScanResult r;
  arena.execute([&] { r = sim::scan_into_folder(mesh, job, progress); });
  std::vector<std::size_t> pts = r.points;
  std::sort(pts.begin(), pts.end());
  const Eigen::Vector3d size = sim::bounding_box(mesh).size();
  std::printf("object: %s, %.3f x %.3f x %.3f m\n", job.object.c_str(), size.x(), size.y(), size.z());
  std::printf("scans: %zu in %s (%.1f MB), dropped views: %d\n", pts.size(), o.out.c_str(), static_cast<double>(r.bytes) / 1e6, r.dropped);
  if (job.config.views.capture == sim::Capture::Walk)
    std::printf("capture: walk at %g Hz, %.1f s\n", o.frame_rate_hz, o.views / o.frame_rate_hz);
  if (!pts.empty())
    std::printf("points per scan: min %zu, median %zu, max %zu\n", pts.front(), pts[pts.size() / 2], pts.back());
}
}  // namespace

void add_scan(CLI::App& app) {
  auto opt = std::make_shared<ScanOptions>();
  auto* cmd = app.add_subcommand("scan", "Render depth scans of a 3D model with a virtual PrimeSense sensor");
  cmd->add_option("--mesh", opt->mesh, "Model file (OBJ, PLY, STL, OFF, glTF, ... anything assimp reads)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", opt->out, "Output folder: scan-NNNNN.<ext> + manifest.json")->required();
  cmd->add_option("--views", opt->views, "Number of views (scans)")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--size-cm", opt->size_cm, "Width depth height in cm (each axis fitted; default: the file's "
                                             "units taken as metres)")->expected(3)->allow_extra_args(false);
  cmd->add_option("--up", opt->up, "Up axis of the model: y or z")->capture_default_str()->check(CLI::IsMember({"y", "z"}));
  cmd->add_option("--seed", opt->seed, "Random seed")->capture_default_str();
  cmd->add_option("--format", opt->format, "pcd or png (16-bit mm depth + JSON intrinsics)")
      ->capture_default_str()->check(CLI::IsMember({"pcd", "png"}));
  cmd->add_option("--resolution", opt->resolution, "vga (640x480) or qvga (320x240)")
      ->capture_default_str()->check(CLI::IsMember({"vga", "qvga"}));
  cmd->add_option("--capture", opt->capture, "views (each scan an independent random pose) or walk (scans are the "
                                             "consecutive frames of one walk around the object)")
      ->capture_default_str()->check(CLI::IsMember({"views", "walk"}));
  cmd->add_option("--frame-rate", opt->frame_rate_hz, "Frames per second of a walk [Hz] (the Xtion's 30; "
                                                      "ignored for views)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  add_region_options(*cmd, opt->region_margin_m, opt->no_region);
  cmd->add_option("--threads", opt->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "No progress lines");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace ironbag::cli
