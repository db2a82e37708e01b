// ironbag eval --data DIR [--unknown DIR2] [--protocol random|object] [--rounds 10]
//   [--train-fraction 0.7] [--seed S] [--json OUT.json] [--report OUT.html] [--preset default|paper] [--config FILE]
//   [--threads N] [--timed-scans N] [--quiet]
// The paper's evaluation (VI-D, Tables I and II) and the object hold-out (whole objects left out of training).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/eval/evaluate.hpp"
#include "ironbag/eval/report_html.hpp"
#include "ironbag/eval/result_json.hpp"

namespace ironbag::cli {
namespace {

constexpr double kPercent = 100.0, kMs = 1e3;
constexpr int kNameWidth = 12, kCellWidth = 16;

std::string pct(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f%%", kPercent * fraction);
  return buf;
}

void print_matrix(const eval::ConfusionMatrix& m) {
  bool any_failed = false;
  for (std::size_t r = 0; r < m.rows(); ++r) any_failed |= m.failed(r) > 0;
  std::printf("%-*s", kNameWidth, "true \\ said");
  for (const auto& name : m.column_names()) std::printf(" %*s", kCellWidth, name.c_str());
  if (any_failed) std::printf(" %*s", kCellWidth, "failed");
  std::printf(" %8s\n", "scans");
  for (std::size_t r = 0; r < m.rows(); ++r) {
    std::printf("%-*s", kNameWidth, m.row_names()[r].c_str());
    for (std::size_t c = 0; c < m.columns(); ++c) {
      char cell[48];
      std::snprintf(cell, sizeof cell, "%.2f (%zu)", m.row_percent(r, c), m.count(r, c));
      std::printf(" %*s", kCellWidth, cell);
    }
    if (any_failed) std::printf(" %*zu", kCellWidth, m.failed(r));
    std::printf(" %8zu\n", m.row_total(r));
  }
}

void print_stage_times(const eval::StageTimes& t) {
  for (std::size_t s = 0; s < eval::kStages; ++s)
    std::printf(" %s %.3f", to_string(static_cast<Stage>(s)), kMs * t.mean_seconds[s]);
  std::printf(" | total %.3f ms (%zu scans, one thread)\n", kMs * t.mean_total_seconds, t.samples);
}

void print_round(const eval::RoundResult& r, int rounds) {
  const TrainReport& t = r.training;
  std::printf("round %d/%d: train %zu scans (%zu objects), test %zu scans (%zu objects)", r.round + 1, rounds,
              r.train_scans, r.train_objects, r.test_scans, r.test_objects);
  if (r.unknown_scans) std::printf(" + %zu unknown", r.unknown_scans);
  std::printf("; mean accuracy %s", pct(r.summary.mean_accuracy).c_str());
  if (r.unknown_scans) std::printf(", unknowns rejected %s, knowns rejected %s", pct(r.summary.unknown_rejection).c_str(),
                                   pct(r.summary.known_rejection).c_str());
  std::printf("\n  training %.2f s: descriptors %.2f, whitening %.2f, k-means %.2f (%d iterations%s), signatures %.2f, "
              "classifier %.2f, outliers %.2f\n",
              t.seconds_total, t.seconds_descriptors, t.seconds_whitening, t.seconds_kmeans, t.kmeans.iterations,
              t.kmeans.converged ? ", converged" : ", limit", t.seconds_signatures, t.seconds_classifier,
              t.seconds_outliers);
  std::printf("  classification ms per stage:");
  print_stage_times(r.timing);
}

// The objects with the lowest accuracy (every object is in the JSON): what lowers the figure.
void print_worst_objects(const eval::EvalResult& r) {
  constexpr std::size_t kShown = 10;
  std::vector<const eval::ObjectResult*> order;
  for (const auto& o : r.objects) order.push_back(&o);
  std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) { return a->accuracy() < b->accuracy(); });
  if (order.size() > kShown) order.resize(kShown);
  if (order.empty()) return;
  std::printf("objects with the lowest accuracy (all %zu in --json):\n", r.objects.size());
  const auto& columns = r.confusion.column_names();
  for (const auto* o : order) {
    std::size_t top = 0;
    for (std::size_t c = 1; c < o->said.size(); ++c) top = o->said[c] > o->said[top] ? c : top;
    std::printf("  %-10s %-28s %7s of %zu scans", r.confusion.row_names()[static_cast<std::size_t>(o->row)].c_str(),
                o->object.c_str(), pct(o->accuracy()).c_str(), o->scans);
    if (!o->said.empty() && o->said[top] > 0) std::printf(", mostly said %s", columns[top].c_str());
    if (o->failed) std::printf(", %zu gave no descriptor", o->failed);
    std::printf("\n");
  }
}

// Table II's trade-off: the same classifications at other values of outlier.p (chi-squared)
// or outlier.acceptance (neighbour).
void print_rejection_curve(const eval::EvalResult& r) {
  const bool neighbour = r.config.uses_neighbour_rejection();
  const char* name = neighbour ? "acceptance" : "p";
  const double own = neighbour ? r.config.outlier.acceptance : r.config.outlier.p;
  std::printf("the same classifications at other values of outlier.%s (* = the config's%s):\n", name,
              neighbour ? "; threshold: mean over the rounds" : "");
  std::printf("  %-14s %9s %12s %16s %18s\n", name, "threshold", "known mean", "knowns rejected", "unknowns rejected");
  for (const eval::RejectionPoint& point : r.rejection_curve) {
    char p[32];
    std::snprintf(p, sizeof p, "%.10g%s", point.p, point.p == own ? " *" : "");
    std::printf("  %-14s %9.4g %12s %16s %18s\n", p, point.threshold, pct(point.summary.mean_accuracy).c_str(),
                pct(point.summary.known_rejection).c_str(), pct(point.summary.unknown_rejection).c_str());
  }
}

// Per-class and mean accuracy, and human against everything else when there is a human class.
void print_accuracy(const eval::ConfusionSummary& s, const std::vector<std::string>& classes, const char* note) {
  std::printf("\nper-class accuracy:");
  for (std::size_t c = 0; c < s.class_accuracy.size(); ++c)
    std::printf(" %s %s", classes[c].c_str(), pct(s.class_accuracy[c]).c_str());
  std::printf("\nmean accuracy %s (overall %s)%s\n", pct(s.mean_accuracy).c_str(), pct(s.overall_accuracy).c_str(), note);
  for (std::size_t c = 0; c < classes.size(); ++c)
    if (classes[c] == "human")
      std::printf("human against everything else (known scans): %s\n", pct(s.one_vs_rest_accuracy[c]).c_str());
}

void print_result(const eval::EvalResult& r) {
  std::printf("\n%s protocol, %zu rounds, rejection %s: confusion matrix of all rounds, row %% (count)\n",
              eval::to_string(r.options.protocol), r.rounds.size(), r.rejection ? "on" : "off");
  print_matrix(r.confusion);
  print_accuracy(r.summary, r.known.classes, r.rejection ? ", right and accepted" : "");
  if (r.rejection) {
    std::printf("rejection rate of unknowns %s (", pct(r.summary.unknown_rejection).c_str());
    for (std::size_t c = 0; c < r.summary.unknown_class_rejection.size(); ++c)
      std::printf("%s%s %s", c ? ", " : "", r.unknown.classes[c].c_str(), pct(r.summary.unknown_class_rejection[c]).c_str());
    std::printf("), of knowns %s; unknowns given no known label (no descriptor counted too) %s\n",
                pct(r.summary.known_rejection).c_str(), pct(r.summary.unknown_refusal).c_str());
    if (!r.background_data.root.empty()) {
      const eval::ConfusionSummary& b = r.background_summary;
      std::printf("held-out background objects (%zu scans): refused %s (", b.unknown_scans, pct(b.unknown_refusal).c_str());
      for (std::size_t c = 0; c < b.unknown_class_rejection.size(); ++c)
        std::printf("%s%s %s", c ? ", " : "", r.background_data.classes[c].c_str(),
                    pct(b.unknown_class_rejection[c]).c_str());
      std::printf(" rejected)\n");
    }
    print_rejection_curve(r);
    std::printf("\nthe same known scans without rejection (closed set, the same models):");
    print_accuracy(r.closed_set_summary, r.known.classes, "");
  }
  if (r.summary.failed) std::printf("%zu scans gave no descriptor (counted as failed, i.e. wrong)\n", r.summary.failed);
  print_worst_objects(r);
  std::printf("classification ms per stage, all rounds:");
  print_stage_times(r.timing);
  std::printf("machine: %s, %d thread(s) used for training and parallel classification; timing on one thread\n",
              r.machine.cpu_model.c_str(), r.machine.threads_used);
  std::printf("total time %.1f s\n", r.seconds_total);
}

eval::EvalProgressFn eval_progress(bool quiet) {
  if (quiet) return {};
  auto train_printer = progress_printer(false);
  return [train_printer, last_round = -1](const eval::EvalProgress& p) mutable {
    if (p.round != last_round) {
      std::fprintf(stderr, "round %d/%d\n", p.round + 1, p.rounds);
      last_round = p.round;
    }
    if (p.phase == eval::EvalPhase::Training) {
      train_printer(p.train);
      return;
    }
    std::fprintf(stderr, "\rclassifying: %zu/%zu scans", p.done, p.total);
    if (p.done == p.total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

}  // namespace

void add_eval(CLI::App& app) {
  struct Options {
    std::string data, unknown, train_data, background, protocol = "random", json, report, config, preset = "default";
    eval::EvalOptions eval;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("eval", "Evaluate as the paper does (Tables I/II): rounds of train/test splits");
  cmd->add_option("--data", opt->data, "Data set folder of known classes")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--unknown", opt->unknown,
                  "Data set of classes never trained (turns outlier rejection on; also shows the result at "
                  "other values of outlier.p)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--train-data", opt->train_data,
                  "Object protocol: train on this data set's scans of the training objects (the same objects, "
                  "e.g. rendered with --variants), test on --data's scans of the held-out ones")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--background", opt->background,
                  "Data set of things of no class: every round trains on part of its objects as background "
                  "(classifier.background_weight) and, with --unknown, tests the held-out ones")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--protocol", opt->protocol, "random (paper: scans) or object (whole objects held out)")
      ->check(CLI::IsMember({"random", "object"}));
  cmd->add_option("--rounds", opt->eval.rounds, "Rounds with new draws")->check(CLI::PositiveNumber);
  cmd->add_option("--train-fraction", opt->eval.train_fraction, "Share of scans (random) or objects (object) that train")
      ->check(CLI::Range(0.0, 1.0));
  auto* seed = cmd->add_option("--seed", opt->eval.seed, "Seed of the splits and of training (overrides the config's)");
  cmd->add_option("--json", opt->json, "Write every figure as JSON to this file");
  cmd->add_option("--report", opt->report, "Write a self-contained HTML report to this file");
  add_preset_option(*cmd, opt->preset);
  cmd->add_option("--config", opt->config, "JSON file overriding the preset's parameters")->check(CLI::ExistingFile);
  cmd->add_option("--threads", opt->eval.threads, "Threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--timed-scans", opt->eval.timed_scans,
                  "Test scans per round timed per stage on one thread (0 = all, then all run on one thread)");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  cmd->callback([opt, seed] {
    Config config = load_config(opt->config, opt->preset);
    if (seed->count() > 0) config.seed = opt->eval.seed;
    else opt->eval.seed = config.seed;
    opt->eval.protocol = eval::protocol_from_string(opt->protocol);
    const io::Dataset known = io::list_dataset(opt->data);
    io::Dataset unknown;
    if (!opt->unknown.empty()) unknown = io::list_dataset(opt->unknown);
    io::Dataset train_data;
    if (!opt->train_data.empty()) train_data = io::list_dataset(opt->train_data);
    io::Dataset background;
    if (!opt->background.empty()) background = io::list_dataset(opt->background);
    if (!opt->quiet) {
      std::fprintf(stderr, "data set %s: %zu scans in %zu classes", opt->data.c_str(), known.scans.size(),
                   known.classes.size());
      if (!opt->unknown.empty()) std::fprintf(stderr, "; unknown %s: %zu scans in %zu classes", opt->unknown.c_str(),
                                              unknown.scans.size(), unknown.classes.size());
      if (!opt->train_data.empty()) std::fprintf(stderr, "; training scans from %s: %zu", opt->train_data.c_str(),
                                                 train_data.scans.size());
      if (!opt->background.empty()) std::fprintf(stderr, "; background %s: %zu scans", opt->background.c_str(),
                                                 background.scans.size());
      std::fprintf(stderr, "\n");
    }
    const eval::EvalResult result = eval::evaluate(known, opt->unknown.empty() ? nullptr : &unknown, config, opt->eval,
                                                   eval_progress(opt->quiet),
                                                   opt->train_data.empty() ? nullptr : &train_data,
                                                   opt->background.empty() ? nullptr : &background);
    for (const auto& round : result.rounds) print_round(round, opt->eval.rounds);
    print_result(result);
    if (!opt->json.empty()) eval::write_json(result, opt->json), std::printf("JSON written to %s\n", opt->json.c_str());
    if (!opt->report.empty())
      eval::write_report_html(result, opt->report), std::printf("report written to %s\n", opt->report.c_str());
  });
}

}  // namespace ironbag::cli
