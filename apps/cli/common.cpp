#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"

namespace ironbag::cli {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path, "cannot read");
  return text.str();
}

Config load_config(const std::string& path, const std::string& preset) {
  const Config base = preset_config(preset);
  if (path.empty()) return base;
  return config_from_json(read_text_file(path), path, base);
}

void add_preset_option(CLI::App& cmd, std::string& preset) {
  cmd.add_option("--preset", preset,
                 "Parameters to start from: default (shape features, linear classifier, rejection calibrated on "
                 "held-out training objects) or paper (the paper's exact method: kNN on the signatures, "
                 "chi-squared test); --config overrides single fields")
      ->capture_default_str()
      ->check(CLI::IsMember(preset_names()));
}

void add_acceptance_option(CLI::App& cmd, std::optional<double>& acceptance) {
  cmd.add_option("--acceptance", acceptance, "Share of training objects the rejection accepts (default method "
                                             "models; default 0.7, the model's own for one object 0.8): "
                                             "lower rejects more")
      ->check(CLI::Range(0.0, 1.0));
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && a[ei] == '0') ++ei;  // leading zeros do not count
      while (ej < b.size() && b[ej] == '0') ++ej;
      std::size_t ni = ei, nj = ej;
      while (ni < a.size() && digit(a[ni])) ++ni;
      while (nj < b.size() && digit(b[nj])) ++nj;
      if (ni - ei != nj - ej) return ni - ei < nj - ej;  // fewer digits: smaller
      if (const int c = a.compare(ei, ni - ei, b, ej, nj - ej); c != 0) return c < 0;
      if (ni - i != nj - j) return ni - i < nj - j;  // the same number: fewer zeros first
      i = ni, j = nj;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::function<void(const TrainProgress&)> progress_printer(bool quiet) {
  if (quiet) return {};
  // On a terminal one line is rewritten in place; in a log every line is kept, so K-means
  // reports only every kLogEvery iterations there.
  constexpr std::size_t kLogEvery = 25;
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  const char* end = tty ? "\r" : "\n";
  return [tty, end](const TrainProgress& p) {
    switch (p.stage) {
      case TrainStage::Descriptors:
        std::fprintf(stderr, "descriptors: %zu/%zu clouds read, NDT maps and IRON descriptors done%s", p.done, p.total,
                     p.done == p.total ? "\n" : end);
        break;
      case TrainStage::Whitening:
        if (p.done == p.total) std::fprintf(stderr, "whitening: done\n");
        break;
      case TrainStage::KMeans:
        if (tty || p.done % kLogEvery == 0 || p.done == 1)
          std::fprintf(stderr, "k-means: iteration %zu, %.3f%% of descriptors changed word%s", p.done,
                       100.0 * p.changed_fraction, tty ? "   \r" : "\n");
        break;
      case TrainStage::Signatures:
        std::fprintf(stderr, "%ssignatures: %zu done\n", tty ? "\n" : "", p.done);
        break;
      case TrainStage::Copies:
        std::fprintf(stderr, "copies: %zu/%zu clouds translated or cut and described%s", p.done, p.total,
                     p.done == p.total ? "\n" : end);
        break;
      case TrainStage::Background:
        std::fprintf(stderr, "background: %zu/%zu clouds and copies described%s", p.done, p.total,
                     p.done == p.total ? "\n" : end);
        break;
      case TrainStage::Classifier:
        if (p.done == p.total) std::fprintf(stderr, "linear classifier: done\n");
        break;
      case TrainStage::Outliers: std::fprintf(stderr, "outlier model: done\n"); break;
      case TrainStage::Read: break;
    }
    std::fflush(stderr);
  };
}

void print_train_summary(const TrainReport& r, const std::vector<std::string>& classes) {
  std::printf("trained on %zu clouds (%zu skipped: no descriptor), %zu classes\n", r.clouds - r.skipped_clouds,
              r.skipped_clouds, classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c)
    std::printf("  %-12s %zu scans\n", classes[c].c_str(), r.clouds_per_class[c]);
  if (r.background_clouds > 0)
    std::printf("  %-12s %zu scans (%zu skipped: no descriptor), learned as one more class\n", "(background)",
                r.background_clouds, r.skipped_background);
  std::printf("descriptors: %zu (whitened to %d dimensions)\n", r.descriptors, r.whitened_dim);
  std::printf("k-means: %d iterations on %lld descriptors, %s\n", r.kmeans.iterations, r.kmeans.samples,
              r.kmeans.converged ? "converged" : "stopped at the iteration limit");
  if (r.linear.iterations > 0)
    std::printf("linear classifier: %d L-BFGS iterations, %s, loss %.4f, on %zu scans, %zu translated copies and "
                "%zu cut copies\n",
                r.linear.iterations, r.linear.converged ? "converged" : "stopped at the iteration limit", r.linear.loss,
                r.clouds - r.skipped_clouds, r.grid_copy_clouds, r.cut_copy_clouds);
  std::printf("time: descriptors %.2f s, whitening %.2f s, k-means %.2f s, signatures %.2f s, classifier %.2f s, "
              "outliers %.2f s, total %.2f s\n",
              r.seconds_descriptors, r.seconds_whitening, r.seconds_kmeans, r.seconds_signatures, r.seconds_classifier,
              r.seconds_outliers, r.seconds_total);
  for (std::size_t i = 0; i < std::min<std::size_t>(5, r.skipped_names.size()); ++i)
    std::fprintf(stderr, "warning: no descriptor in %s (skipped)\n", r.skipped_names[i].c_str());
  if (r.skipped_names.size() > 5) std::fprintf(stderr, "warning: ... and %zu more skipped\n", r.skipped_names.size() - 5);
}

void add_region_options(CLI::App& cmd, double& margin_m, bool& off) {
  auto* margin = cmd.add_option("--region-margin", margin_m,
                                "Keep only points within the object's bounding box grown by this margin [m] "
                                "(the paper's scans hold just object points; docs/sim.md)")
                     ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd.add_flag("--no-region", off, "Keep every point the floor removal keeps (far floor remnants too)")->excludes(margin);
}

std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

double median(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace ironbag::cli
