#include "ironbag/eval/evaluate.hpp"

#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "ironbag/classify/novelty.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag::eval {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Test scans classified per parallel chunk; progress is reported between chunks.
constexpr std::size_t kChunk = 256;
/// Scans per parallel block (one Classifier each: its construction is cheap next to this).
constexpr std::size_t kBlock = 16;

struct TestItem {
  const std::string* path;
  int true_row;
  const std::string* object;
  const std::optional<Eigen::Vector3d>* up;  // from the scan's manifest (io::ScanEntry::up)
};

struct Outcome {
  int predicted = kFailed;
  int nearest = -1;
  double score = 0.0;  ///< the rejection test's statistic (with rejection on)
  bool background = false;  ///< the background class refused it (Classification::background_rejected)
};

Outcome classify_item(Classifier& classifier, const TestItem& item, bool reject, Classification* timed) {
  const Cloud cloud = io::read_cloud(*item.path);
  Classification c;
  try {
    c = classifier.classify(cloud, {.reject = reject, .timed = timed != nullptr, .up = *item.up});
  } catch (const InputError&) {
    return {};  // no descriptor: counted as failed
  }
  if (timed) *timed = c;
  return {c.label >= 0 ? c.label : kRejected, c.nearest_class, c.score, c.background_rejected};
}

std::vector<TestItem> test_items(const io::Dataset& known, const Split& split, const io::Dataset* unknown) {
  std::vector<TestItem> items;
  for (std::size_t i : split.test)
    items.push_back({&known.scans[i].path, known.scans[i].class_index, &known.scans[i].object, &known.scans[i].up});
  if (unknown) {
    const int offset = static_cast<int>(known.classes.size());
    for (const auto& scan : unknown->scans) items.push_back({&scan.path, offset + scan.class_index, &scan.object, &scan.up});
  }
  return items;
}

/// Indices spread evenly over [0, n) (every class gets its share of the timed scans).
std::vector<bool> timed_mask(std::size_t n, std::size_t wanted) {
  std::vector<bool> mask(n, wanted == 0);
  const std::size_t count = std::min(n, wanted);
  for (std::size_t i = 0; i < count; ++i) mask[i * n / count] = true;
  return mask;
}

StageTimes add_timing(const StageTimes& a, std::size_t n_b, const std::array<double, kStages>& sum_b) {
  StageTimes out;
  out.samples = a.samples + n_b;
  if (out.samples == 0) return out;
  for (std::size_t s = 0; s < kStages; ++s) {
    out.mean_seconds[s] = (a.mean_seconds[s] * static_cast<double>(a.samples) + sum_b[s]) / static_cast<double>(out.samples);
    out.mean_total_seconds += out.mean_seconds[s];
  }
  return out;
}

std::vector<Outcome> classify_all(const Model& model, const std::vector<TestItem>& items, bool reject,
                                  const EvalOptions& options, StageTimes& timing, int round,
                                  const EvalProgressFn& progress) {
  std::vector<Outcome> outcomes(items.size());
  const std::vector<bool> timed = timed_mask(items.size(), options.timed_scans);
  // Timed scans first, alone on this thread: the per-stage figures see no other work.
  Classifier classifier(model);
  std::array<double, kStages> sums{};
  std::size_t samples = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!timed[i]) continue;
    Classification c;
    outcomes[i] = classify_item(classifier, items[i], reject, &c);
    if (outcomes[i].predicted == kFailed) continue;
    for (std::size_t s = 0; s < kStages; ++s) sums[s] += c.seconds[s];
    ++samples;
  }
  timing = add_timing({}, samples, sums);
  std::vector<std::size_t> rest;
  for (std::size_t i = 0; i < items.size(); ++i)
    if (!timed[i]) rest.push_back(i);
  const std::size_t timed_count = items.size() - rest.size();
  for (std::size_t begin = 0; begin < rest.size(); begin += kChunk) {
    const std::size_t end = std::min(rest.size(), begin + kChunk);
    with_threads(options.threads, [&] {
      for_each_block(end - begin, kBlock, [&](std::size_t, std::size_t b, std::size_t e) {
        Classifier local(model);
        for (std::size_t k = begin + b; k < begin + e; ++k)
          outcomes[rest[k]] = classify_item(local, items[rest[k]], reject, nullptr);
      });
    });
    if (progress) progress({round, options.rounds, EvalPhase::Classifying, {}, timed_count + end, items.size()});
  }
  return outcomes;
}

std::size_t count_objects(const io::Dataset& dataset, const std::vector<std::size_t>& scans) {
  std::set<std::string> objects;
  for (std::size_t i : scans) objects.insert(dataset.scans[i].object);
  return objects.size();
}

DatasetSummary summarise_dataset(const io::Dataset& d) {
  DatasetSummary s{d.root, d.classes, d.scans_per_class(), std::vector<std::size_t>(d.classes.size(), 0)};
  std::vector<std::set<std::string>> objects(d.classes.size());
  for (const auto& scan : d.scans) objects[static_cast<std::size_t>(scan.class_index)].insert(scan.object);
  for (std::size_t c = 0; c < objects.size(); ++c) s.objects_per_class[c] = objects[c].size();
  return s;
}

ExampleScan make_example(const TestItem& item, const Outcome& outcome, const NdtConfig& ndt) {
  ExampleScan e{*item.path, item.true_row, outcome.predicted, outcome.nearest, {}};
  const NdtMap map = NdtBuilder(ndt).build(io::read_cloud(*item.path));
  for (const NdtCell& cell : map.cells)
    e.cell_means.push_back({static_cast<float>(cell.mean.x()), static_cast<float>(cell.mean.y()),
                            static_cast<float>(cell.mean.z())});
  return e;
}

/// Per row, the first `per_row` right and the first `per_row` wrong classifications.
std::vector<ExampleScan> pick_examples(const std::vector<TestItem>& items, const std::vector<Outcome>& outcomes,
                                       std::size_t rows, int known, std::size_t per_row, const NdtConfig& ndt) {
  std::vector<std::size_t> right(rows, 0), wrong(rows, 0);
  std::vector<ExampleScan> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto row = static_cast<std::size_t>(items[i].true_row);
    const bool is_right = items[i].true_row < known ? outcomes[i].predicted == items[i].true_row
                                                    : outcomes[i].predicted == kRejected;
    std::size_t& n = is_right ? right[row] : wrong[row];
    if (n >= per_row || outcomes[i].predicted == kFailed) continue;
    ++n;
    out.push_back(make_example(items[i], outcomes[i], ndt));
  }
  return out;
}

// Adds one round's outcomes to the per-object tally (keyed by row and object name).
void tally_objects(const std::vector<TestItem>& items, const std::vector<Outcome>& outcomes, int known,
                   std::size_t columns, std::map<std::pair<int, std::string>, ObjectResult>& tally) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    ObjectResult& o = tally[{items[i].true_row, *items[i].object}];
    if (o.said.empty()) {
      o.row = items[i].true_row;
      o.object = *items[i].object;
      o.said.assign(columns, 0);
    }
    const int p = outcomes[i].predicted;
    ++o.scans;
    if (p == kFailed) { ++o.failed; continue; }
    const bool right = items[i].true_row < known ? p == items[i].true_row : p == kRejected;
    o.right += right ? 1 : 0;
    ++o.said[p == kRejected ? columns - 1 : static_cast<std::size_t>(p)];
  }
}

// Adds one round's outcomes to every point of the rejection curve, each decided at its own
// threshold (failed scans stay failed). "neighbour": the thresholds are this round's model's,
// summed into point.threshold (evaluate() divides by the rounds).
void tally_curve(const Model& model, const std::vector<TestItem>& items, const std::vector<Outcome>& outcomes,
                 std::vector<RejectionPoint>& curve) {
  const bool per_round = model.config.uses_neighbour_rejection();
  for (RejectionPoint& point : curve) {
    const double threshold = per_round ? rejection_threshold_at(model, point.p) : point.threshold;
    if (per_round) point.threshold += threshold;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Outcome& o = outcomes[i];
      const int predicted =
          o.predicted == kFailed ? kFailed : (o.score > threshold || o.background ? kRejected : o.nearest);
      point.confusion.add(items[i].true_row, predicted);
    }
  }
}

// The scans of `train_data` whose objects train in `split` (evaluate's `train_data`).
std::vector<std::size_t> training_scans_from(const io::Dataset& train_data, const io::Dataset& known, const Split& split) {
  std::set<std::string> objects;
  for (std::size_t i : split.train) objects.insert(known.scans[i].object);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < train_data.scans.size(); ++i)
    if (objects.count(train_data.scans[i].object)) out.push_back(i);
  return out;
}

void check_train_data(const io::Dataset& train_data, const io::Dataset& known, Protocol protocol) {
  if (protocol != Protocol::Object)
    throw InputError("separate training data (" + train_data.root + ") needs the object protocol");
  if (train_data.classes != known.classes)
    throw InputError("training data " + train_data.root + " has other classes than " + known.root);
  std::set<std::string> have;
  for (const auto& s : train_data.scans) have.insert(s.object);
  for (const auto& s : known.scans)
    if (!have.count(s.object))
      throw InputError("training data " + train_data.root + " has no scans of object " + s.object + " of " + known.root);
}

// The same scans as one class (the background's split: a class of it may hold one object).
io::Dataset pooled(const io::Dataset& dataset) {
  io::Dataset one = dataset;
  one.classes = {"background"};
  for (io::ScanEntry& scan : one.scans) scan.class_index = 0;
  return one;
}

RoundResult run_round(const io::Dataset& known, const io::Dataset* unknown, const io::Dataset* train_data,
                      const io::Dataset* background, const Config& config, const EvalOptions& options, int round,
                      const EvalProgressFn& progress,
                      std::vector<ExampleScan>* examples, std::map<std::pair<int, std::string>, ObjectResult>& objects,
                      std::vector<RejectionPoint>& curve) {
  RoundResult r;
  r.round = round;
  const Split split = make_split(known, options.protocol, options.train_fraction, options.seed, round);
  const io::Dataset& trainer = train_data ? *train_data : known;
  const std::vector<std::size_t> train_scans = train_data ? training_scans_from(*train_data, known, split) : split.train;
  r.train_scans = train_scans.size();
  r.test_scans = split.test.size();
  r.unknown_scans = unknown ? unknown->scans.size() : 0;
  r.train_objects = count_objects(known, split.train);
  r.test_objects = count_objects(known, split.test);
  TrainOptions train_options;
  train_options.threads = options.threads;
  if (progress)
    train_options.progress = [&](const TrainProgress& p) {
      progress({round, options.rounds, EvalPhase::Training, p, 0, 0});
    };
  // The background's objects are split like the known ones, pooled over its classes (a class
  // may hold one thing): the held-out ones are tested.
  const Split background_split =
      background ? make_split(pooled(*background), Protocol::Object, options.train_fraction, options.seed, round)
                 : Split{};
  const io::DatasetSource background_source(background ? *background : known, background_split.train);
  const Model model = train(io::DatasetSource(trainer, train_scans), known.classes, config, train_options,
                            &r.training, background ? &background_source : nullptr);
  const std::vector<TestItem> items = test_items(known, split, unknown);
  const bool reject = unknown != nullptr;
  const auto t0 = Clock::now();
  const std::vector<Outcome> outcomes = classify_all(model, items, reject, options, r.timing, round, progress);
  r.classify_wall_seconds = seconds_since(t0);
  if (background) {
    r.background_train_scans = background_split.train.size();
    r.background_test_scans = background_split.test.size();
    r.background_train_objects = count_objects(*background, background_split.train);
    r.background_test_objects = count_objects(*background, background_split.test);
    r.background = ConfusionMatrix(known.classes, background->classes, true);
    if (reject) {
      std::vector<TestItem> held_out;
      const int offset = static_cast<int>(known.classes.size());
      for (std::size_t i : background_split.test) {
        const io::ScanEntry& scan = background->scans[i];
        held_out.push_back({&scan.path, offset + scan.class_index, &scan.object, &scan.up});
      }
      StageTimes untimed;  // the known test scans' timing stands; these run in parallel (one timed)
      EvalOptions quiet = options;
      quiet.timed_scans = 1;
      const std::vector<Outcome> said = classify_all(model, held_out, true, quiet, untimed, round, {});
      for (std::size_t i = 0; i < held_out.size(); ++i) r.background.add(held_out[i].true_row, said[i].predicted);
    }
  }
  r.confusion = ConfusionMatrix(known.classes, unknown ? unknown->classes : std::vector<std::string>{}, reject);
  for (std::size_t i = 0; i < items.size(); ++i) r.confusion.add(items[i].true_row, outcomes[i].predicted);
  r.summary = summarise(r.confusion);
  tally_objects(items, outcomes, static_cast<int>(known.classes.size()), r.confusion.columns(), objects);
  tally_curve(model, items, outcomes, curve);
  if (reject) {
    const int k = static_cast<int>(known.classes.size());
    r.closed_set = ConfusionMatrix(known.classes, {}, false);
    for (std::size_t i = 0; i < items.size(); ++i)
      if (items[i].true_row < k)
        r.closed_set.add(items[i].true_row, outcomes[i].predicted == kFailed ? kFailed : outcomes[i].nearest);
  }
  if (examples)
    *examples = pick_examples(items, outcomes, r.confusion.rows(), static_cast<int>(known.classes.size()),
                              options.examples_per_row, config.ndt);
  return r;
}

}  // namespace

std::vector<double> rejection_curve_p(double config_p) {
  std::vector<double> ps;
  bool listed = false;
  for (int k = 1; k <= 10; ++k) {
    const double tail = std::pow(10.0, -k);
    double p = 1.0 - tail;
    // The config's p stands in for the listed value it equals up to rounding (0.999 and
    // 1 - 1e-3), so that point uses the model's own threshold.
    if (std::abs(p - config_p) <= 1e-9 * tail) {
      p = config_p;
      listed = true;
    }
    ps.push_back(p);
  }
  if (!listed) ps.insert(std::upper_bound(ps.begin(), ps.end(), config_p), config_p);
  return ps;
}

std::vector<double> rejection_curve_acceptance(double config_acceptance) {
  std::vector<double> values{0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99};
  bool listed = false;
  for (double& v : values)
    if (std::abs(v - config_acceptance) <= 1e-12) v = config_acceptance, listed = true;
  if (!listed) values.insert(std::upper_bound(values.begin(), values.end(), config_acceptance), config_acceptance);
  return values;
}

double rejection_threshold_at(const Model& model, double value) {
  const OutlierConfig& o = model.config.outlier;
  if (!model.config.uses_neighbour_rejection())
    return value == o.p ? model.threshold : rejection_threshold(model.config.codebook.words, value);
  return value == o.acceptance ? model.threshold : quantile_from_table(model.rejection_quantiles, value);
}

const char* rejection_parameter_name(const Config& config) {
  return config.uses_neighbour_rejection() ? "acceptance" : "p";
}

double rejection_parameter(const Config& config) {
  return config.uses_neighbour_rejection() ? config.outlier.acceptance : config.outlier.p;
}

MachineInfo machine_info(int threads_used) {
  MachineInfo m;
  m.cpu_model = "unknown";
  m.hardware_threads = std::thread::hardware_concurrency();
  m.threads_used = threads_used > 0 ? threads_used : tbb::info::default_concurrency();
  std::ifstream in("/proc/cpuinfo");
  const std::string key = "model name";
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(':');
    if (line.compare(0, key.size(), key) == 0 && colon != std::string::npos) {
      const auto start = line.find_first_not_of(" \t", colon + 1);
      if (start != std::string::npos) m.cpu_model = line.substr(start);
      break;
    }
  }
  return m;
}

EvalResult evaluate(const io::Dataset& known, const io::Dataset* unknown, const Config& config,
                    const EvalOptions& options, const EvalProgressFn& progress, const io::Dataset* train_data,
                    const io::Dataset* background) {
  if (options.rounds < 1) throw InputError("evaluation needs at least one round");
  config.validate();
  if (train_data) check_train_data(*train_data, known, options.protocol);
  const auto t0 = Clock::now();
  EvalResult result;
  result.config = config;
  result.options = options;
  result.rejection = unknown != nullptr;
  result.known = summarise_dataset(known);
  if (unknown) result.unknown = summarise_dataset(*unknown);
  if (train_data) result.train_data = summarise_dataset(*train_data);
  if (background) {
    if (!config.uses_linear())
      throw InputError("background data (" + background->root + ") needs classifier.method \"linear\"");
    result.background_data = summarise_dataset(*background);
    result.background = ConfusionMatrix(known.classes, background->classes, true);
  }
  result.machine = machine_info(options.threads);
  result.confusion = ConfusionMatrix(known.classes, unknown ? unknown->classes : std::vector<std::string>{},
                                     result.rejection);
  std::map<std::pair<int, std::string>, ObjectResult> objects;
  if (result.rejection) result.closed_set = ConfusionMatrix(known.classes, {}, false);
  if (result.rejection) {
    const bool neighbour = config.uses_neighbour_rejection();
    for (double p : neighbour ? rejection_curve_acceptance(config.outlier.acceptance) : rejection_curve_p(config.outlier.p))
      result.rejection_curve.push_back({p, neighbour ? 0.0 : rejection_threshold(config.codebook.words, p),
                                        ConfusionMatrix(known.classes, unknown->classes, true), {}});
  }
  for (int round = 0; round < options.rounds; ++round) {
    RoundResult r = run_round(known, unknown, train_data, background, config, options, round, progress,
                              round == 0 ? &result.examples : nullptr, objects, result.rejection_curve);
    result.confusion.merge(r.confusion);
    if (background) result.background.merge(r.background);
    if (result.rejection) result.closed_set.merge(r.closed_set);
    std::array<double, kStages> sums{};
    for (std::size_t s = 0; s < kStages; ++s) sums[s] = r.timing.mean_seconds[s] * static_cast<double>(r.timing.samples);
    result.timing = add_timing(result.timing, r.timing.samples, sums);
    result.rounds.push_back(std::move(r));
  }
  result.summary = summarise(result.confusion);
  if (background) result.background_summary = summarise(result.background);
  if (result.rejection) result.closed_set_summary = summarise(result.closed_set);
  for (RejectionPoint& point : result.rejection_curve) {
    point.summary = summarise(point.confusion);
    if (config.uses_neighbour_rejection()) point.threshold /= static_cast<double>(options.rounds);
  }
  for (auto& [key, o] : objects) result.objects.push_back(std::move(o));
  result.seconds_total = seconds_since(t0);
  return result;
}

}  // namespace ironbag::eval
