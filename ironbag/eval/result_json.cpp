#include "ironbag/eval/result_json.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"

namespace ironbag::eval {
namespace {

using nlohmann::json;

constexpr int kIndent = 2;

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json numbers(const std::vector<double>& xs) {
  json out = json::array();
  for (double x : xs) out.push_back(number(x));
  return out;
}

json confusion_json(const ConfusionMatrix& m) {
  json counts = json::array(), percent = json::array(), failed = json::array(), totals = json::array();
  for (std::size_t r = 0; r < m.rows(); ++r) {
    json row = json::array(), row_pc = json::array();
    for (std::size_t c = 0; c < m.columns(); ++c) row.push_back(m.count(r, c)), row_pc.push_back(m.row_percent(r, c));
    counts.push_back(row);
    percent.push_back(row_pc);
    failed.push_back(m.failed(r));
    totals.push_back(m.row_total(r));
  }
  return {{"rows", m.row_names()}, {"columns", m.column_names()}, {"counts", counts}, {"percent", percent},
          {"failed", failed}, {"row_totals", totals}, {"classifications", m.total()}};
}

json summary_json(const ConfusionSummary& s) {
  return {{"class_accuracy", numbers(s.class_accuracy)},
          {"mean_accuracy", number(s.mean_accuracy)},
          {"overall_accuracy", number(s.overall_accuracy)},
          {"unknown_class_rejection", numbers(s.unknown_class_rejection)},
          {"unknown_rejection", number(s.unknown_rejection)},
          {"known_rejection", number(s.known_rejection)},
          {"unknown_refusal", number(s.unknown_refusal)},
          {"one_vs_rest_accuracy", numbers(s.one_vs_rest_accuracy)},
          {"known_scans", s.known_scans},
          {"unknown_scans", s.unknown_scans},
          {"failed", s.failed}};
}

json timing_json(const StageTimes& t) {
  json stages = json::object();
  for (std::size_t s = 0; s < kStages; ++s) stages[to_string(static_cast<Stage>(s))] = t.mean_seconds[s];
  return {{"samples", t.samples}, {"threads", 1}, {"mean_seconds", stages}, {"mean_total_seconds", t.mean_total_seconds}};
}

json training_json(const TrainReport& r) {
  return {{"clouds", r.clouds},
          {"skipped_clouds", r.skipped_clouds},
          {"descriptors", r.descriptors},
          {"whitened_dim", r.whitened_dim},
          {"kmeans_iterations", r.kmeans.iterations},
          {"kmeans_converged", r.kmeans.converged},
          {"kmeans_samples", r.kmeans.samples},
          {"grid_copy_clouds", r.grid_copy_clouds},
          {"cut_copy_clouds", r.cut_copy_clouds},
          {"background_clouds", r.background_clouds},
          {"skipped_background", r.skipped_background},
          {"seconds", {{"descriptors", r.seconds_descriptors},
                       {"whitening", r.seconds_whitening},
                       {"kmeans", r.seconds_kmeans},
                       {"signatures", r.seconds_signatures},
                       {"classifier", r.seconds_classifier},
                       {"outliers", r.seconds_outliers},
                       {"total", r.seconds_total}}}};
}

json dataset_json(const DatasetSummary& d) {
  return {{"root", d.root}, {"classes", d.classes}, {"scans_per_class", d.scans_per_class},
          {"objects_per_class", d.objects_per_class}};
}

json round_json(const RoundResult& r) {
  return {{"round", r.round},
          {"train_scans", r.train_scans},
          {"test_scans", r.test_scans},
          {"unknown_scans", r.unknown_scans},
          {"train_objects", r.train_objects},
          {"test_objects", r.test_objects},
          {"training", training_json(r.training)},
          {"confusion", confusion_json(r.confusion)},
          {"summary", summary_json(r.summary)},
          {"classification_timing", timing_json(r.timing)},
          {"classify_wall_seconds", r.classify_wall_seconds}};
}

}  // namespace

std::string to_json(const EvalResult& result) {
  json rounds = json::array();
  for (const RoundResult& r : result.rounds) rounds.push_back(round_json(r));
  json j;
  j["protocol"] = to_string(result.options.protocol);
  j["rounds_requested"] = result.options.rounds;
  j["train_fraction"] = result.options.train_fraction;
  j["seed"] = result.options.seed;
  j["rejection"] = result.rejection;
  j["config"] = json::parse(config_to_json(result.config));
  j["dataset"] = {{"known", dataset_json(result.known)}};
  if (result.rejection) j["dataset"]["unknown"] = dataset_json(result.unknown);
  if (!result.train_data.root.empty()) j["dataset"]["train"] = dataset_json(result.train_data);
  if (!result.background_data.root.empty()) j["dataset"]["background"] = dataset_json(result.background_data);
  j["machine"] = {{"cpu_model", result.machine.cpu_model},
                  {"hardware_threads", result.machine.hardware_threads},
                  {"threads_used", result.machine.threads_used},
                  {"timing_threads", 1}};
  j["rounds"] = rounds;
  j["total"] = {{"confusion", confusion_json(result.confusion)},
                {"summary", summary_json(result.summary)},
                {"classification_timing", timing_json(result.timing)}};
  json objects = json::array();
  for (const ObjectResult& o : result.objects) {
    json said = json::object();
    for (std::size_t c = 0; c < o.said.size(); ++c) said[result.confusion.column_names()[c]] = o.said[c];
    objects.push_back({{"class", result.confusion.row_names()[static_cast<std::size_t>(o.row)]},
                       {"object", o.object},
                       {"scans", o.scans},
                       {"right", o.right},
                       {"failed", o.failed},
                       {"accuracy", o.accuracy()},
                       {"said", said}});
  }
  j["objects"] = objects;
  json curve = json::array();
  for (const RejectionPoint& point : result.rejection_curve)
    curve.push_back({{"p", point.p},
                     {"parameter", rejection_parameter_name(result.config)},
                     {"threshold", point.threshold},
                     {"config_p", point.p == rejection_parameter(result.config)},
                     {"confusion", confusion_json(point.confusion)},
                     {"summary", summary_json(point.summary)}});
  j["rejection_curve"] = curve;
  if (result.rejection)
    j["closed_set"] = {{"confusion", confusion_json(result.closed_set)}, {"summary", summary_json(result.closed_set_summary)}};
  if (!result.background_data.root.empty()) {
    json per_round = json::array();
    for (const RoundResult& r : result.rounds)
      per_round.push_back({{"train_scans", r.background_train_scans},
                           {"test_scans", r.background_test_scans},
                           {"train_objects", r.background_train_objects},
                           {"test_objects", r.background_test_objects}});
    // The held-out background objects (rejection on only): unknown_rejection is the share refused.
    j["background"] = {{"rounds", per_round},
                       {"confusion", confusion_json(result.background)},
                       {"summary", summary_json(result.background_summary)}};
  }
  j["seconds_total"] = result.seconds_total;
  return j.dump(kIndent);
}

void write_json(const EvalResult& result, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open for writing");
  out << to_json(result) << "\n";
  if (!out) throw IoError(path, "write failed");
}

}  // namespace ironbag::eval
