// ironbag bench --model MODEL --data DIR [--json] [--repeat N] [--limit N] [--index scan|kdtree]
// Per-stage time per cloud on one thread, loading from disk excluded (as in the paper).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/classify/classifier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/classify/model_file.hpp"

namespace ironbag::cli {

void add_bench(CLI::App& app) {
  struct Options {
    std::string model, data, index = "scan";
    bool json = false;
    int repeat = 3;
    std::size_t limit = 500;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("bench", "Time every classification stage on one thread (loading excluded)");
  cmd->add_option("--model", opt->model, "Model file")->required();
  cmd->add_option("--data", opt->data, "Data set folder (or any folder of clouds)")->required()->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", opt->json, "Print the figures as JSON");
  cmd->add_option("--repeat", opt->repeat, "Passes over the clouds (the first warms up and is not counted when > 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--limit", opt->limit, "At most this many clouds (spread over the whole set; 0 = all)");
  cmd->add_option("--index", opt->index, "Nearest-neighbour search")->check(CLI::IsMember({"scan", "kdtree"}));
  cmd->callback([opt] {
    const Model model = load_model(opt->model);
    const io::Dataset dataset = io::list_dataset(opt->data);
    std::vector<std::size_t> picks;
    const std::size_t n = dataset.scans.size();
    const std::size_t count = opt->limit == 0 ? n : std::min(n, opt->limit);
    for (std::size_t i = 0; i < count; ++i) picks.push_back(i * n / count);
    std::vector<Cloud> clouds;
    std::vector<double> points;
    for (std::size_t i : picks) {
      clouds.push_back(io::read_cloud(dataset.scans[i].path));
      points.push_back(static_cast<double>(clouds.back().size()));
    }
    Classifier classifier(model, opt->index == "kdtree" ? IndexKind::KdTree : IndexKind::Scan);
    ClassifyOptions options;
    options.timed = true;
    constexpr std::size_t kStages = static_cast<std::size_t>(Stage::Count);
    std::vector<std::vector<double>> per_stage(kStages);
    std::vector<double> totals;
    std::size_t failed = 0;
    double counted_wall = 0.0;
    for (int pass = 0; pass < opt->repeat; ++pass) {
      const bool counted = opt->repeat == 1 || pass > 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const Cloud& cloud : clouds) {
        Classification c;
        try {
          c = classifier.classify(cloud, options);
        } catch (const InputError&) {
          if (pass == 0) ++failed;
          continue;
        }
        if (!counted) continue;
        double total = 0.0;
        for (std::size_t s = 0; s < kStages; ++s) per_stage[s].push_back(c.seconds[s]), total += c.seconds[s];
        totals.push_back(total);
      }
      if (counted) counted_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (totals.empty()) throw InputError("no cloud of " + opt->data + " could be classified");
    auto mean = [](const std::vector<double>& v) { double s = 0; for (double x : v) s += x; return s / static_cast<double>(v.size()); };
    const double mean_total = mean(totals);
    const double per_second = static_cast<double>(totals.size()) / counted_wall;
    std::vector<double> pts = points;
    const double median_points = median(pts);
    if (opt->json) {
      nlohmann::json j;
      j["clouds"] = clouds.size();
      j["failed"] = failed;
      j["classifications"] = totals.size();
      j["median_points"] = median_points;
      j["index"] = opt->index;
      j["threads"] = 1;
      nlohmann::json stages = nlohmann::json::array();
      for (std::size_t s = 0; s < kStages; ++s) {
        std::vector<double> v = per_stage[s];
        stages.push_back({{"stage", to_string(static_cast<Stage>(s))}, {"mean_ms", 1e3 * mean(v)}, {"median_ms", 1e3 * median(v)}});
      }
      j["stages"] = stages;
      std::vector<double> tv = totals;
      j["total"] = {{"mean_ms", 1e3 * mean_total}, {"median_ms", 1e3 * median(tv)}};
      j["classifications_per_second"] = per_second;
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%zu clouds (median %.0f points), %zu classifications on one thread, %s search over %lld signatures\n",
                clouds.size(), median_points, totals.size(), opt->index.c_str(),
                static_cast<long long>(model.signatures.rows()));
    if (failed) std::printf("%zu clouds gave no descriptor and were left out\n", failed);
    std::printf("%-14s %10s %10s\n", "stage", "mean ms", "median ms");
    for (std::size_t s = 0; s < kStages; ++s) {
      std::vector<double> v = per_stage[s];
      std::printf("%-14s %10.4f %10.4f\n", to_string(static_cast<Stage>(s)), 1e3 * mean(v), 1e3 * median(v));
    }
    std::vector<double> tv = totals;
    std::printf("%-14s %10.4f %10.4f\n", "total", 1e3 * mean_total, 1e3 * median(tv));
    std::printf("classifications per second per core: %.0f\n", per_second);
  });
}

}  // namespace ironbag::cli
