// ironbag dataset shapes|sweethome3d ...: writes data sets in the DIR/<class>/<object>/<scan> layout;
// ironbag dataset scenes: rooms of several objects with per-pixel ground truth.
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/sim/shapes.hpp"

namespace ironbag::cli {

void add_dataset_sweethome3d(CLI::App& dataset);  // cmd_dataset_sweethome3d.cpp
void add_dataset_scenes(CLI::App& dataset);       // cmd_dataset_scenes.cpp

namespace {

namespace fs = std::filesystem;
constexpr double kObjectScales[] = {0.85, 1.0, 1.15};  // one "object" per size variant

// Writes `per_class` scans of each shape, spread over the size variants.
void write_shapes(const std::vector<std::string>& names, const std::string& out, std::size_t per_class,
                  std::uint64_t seed, int threads, bool quiet) {
  struct Job {
    sim::Shape shape;
    std::size_t scan;
  };
  std::vector<Job> jobs;
  for (const std::string& n : names)
    for (std::size_t s = 0; s < per_class; ++s) jobs.push_back({sim::shape_from_string(n), s});
  std::atomic<std::size_t> done{0}, points{0};
  with_threads(threads, [&] {
    tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t j) {
      const Job& job = jobs[j];
      const std::size_t object = job.scan % std::size(kObjectScales);
      sim::ShapeScanOptions options;
      options.scale = kObjectScales[object];
      const std::string shape = sim::to_string(job.shape);
      const fs::path dir = fs::path(out) / shape / (shape + "-" + std::to_string(object + 1));
      fs::create_directories(dir);
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.pcd", job.scan);
      const Cloud cloud = sim::scan_shape(job.shape, mix64(seed ^ mix64(j + 1)), options);
      io::write_pcd((dir / name).string(), cloud, io::PcdEncoding::Binary);
      points += cloud.size();
      ++done;
    });
  });
  if (!quiet)
    std::fprintf(stderr, "%s: %zu scans of %zu shapes, %.0f points per scan on average\n", out.c_str(), done.load(),
                 names.size(), static_cast<double>(points.load()) / static_cast<double>(std::max<std::size_t>(1, done)));
}

}  // namespace

void add_dataset(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "Make a built-in data set");
  dataset->require_subcommand(1);
  struct Options {
    std::string out, unknown_out, shapes = "box,sphere,cylinder,table,chair", unknown_shapes = "cone,torus";
    std::size_t per_class = 200;
    std::uint64_t seed = 1;
    int threads = 0;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* shapes = dataset->add_subcommand("shapes", "Partial noisy scans of generated shapes at random poses");
  shapes->add_option("--out", opt->out, "Folder for the known classes")->required();
  shapes->add_option("--unknown-out", opt->unknown_out, "Folder for the unknown shapes (outlier tests)");
  shapes->add_option("--shapes", opt->shapes, "Known shapes, comma-separated")->capture_default_str();
  shapes->add_option("--unknown-shapes", opt->unknown_shapes, "Unknown shapes, comma-separated")->capture_default_str();
  shapes->add_option("--scans-per-class", opt->per_class, "Scans per shape")->capture_default_str()->check(CLI::PositiveNumber);
  shapes->add_option("--seed", opt->seed, "Random seed")->capture_default_str();
  shapes->add_option("--threads", opt->threads, "Threads (0 = all cores)");
  shapes->add_flag("--quiet", opt->quiet, "No progress output");
  shapes->callback([opt] {
    write_shapes(split_list(opt->shapes), opt->out, opt->per_class, opt->seed, opt->threads, opt->quiet);
    if (!opt->unknown_out.empty())
      write_shapes(split_list(opt->unknown_shapes), opt->unknown_out, opt->per_class, mix64(opt->seed + 1),
                   opt->threads, opt->quiet);
  });
  add_dataset_sweethome3d(*dataset);
  add_dataset_scenes(*dataset);
}

}  // namespace ironbag::cli
