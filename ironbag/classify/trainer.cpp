#include "ironbag/classify/trainer.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>

#include "ironbag/bag/shape.hpp"
#include "ironbag/bag/signature.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/classify/copies.hpp"
#include "ironbag/classify/features.hpp"
#include "ironbag/classify/novelty.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/core/random.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kCloudsPerChunk = 256;  // progress is reported after every chunk
constexpr std::size_t kCloudsPerBlock = 4;     // clouds per parallel task
constexpr int kRejectionQuantiles = 101;       // Model::rejection_quantiles: 0, 0.01, ..., 1

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void notify(const TrainOptions& options, TrainStage stage, std::size_t done, std::size_t total, double changed = 0.0) {
  if (options.progress) options.progress(TrainProgress{stage, done, total, changed});
}

// Per-thread workers of the descriptor stage.
struct DescriptorWorker {
  NdtBuilder ndt;
  IronExtractor iron;
  ShapeExtractor shape;
  NdtMap map;
  Descriptors descriptors;
  int shape_size;
  DescriptorWorker(const Config& c) : ndt(c.ndt), iron(c.iron), shape(c.shape), shape_size(ShapeFeatures::size(c.shape)) {}
};

// One cloud's NDT map, IRON descriptors (standardised, into w.descriptors) and, when `shape` is
// given, shape features.
void describe(DescriptorWorker& w, const Cloud& cloud, std::uint64_t seed, const TrainingSource& source,
              std::size_t i, float* shape) {
  try {
    w.ndt.build(cloud, w.map, seed);
    w.iron.compute(w.map, w.descriptors);
  } catch (const InputError& refused) {  // a cloud the stages refuse (its extent): name it
    throw InputError(source.name(i) + ": " + refused.what());
  }
  standardise_rows(w.descriptors.values);
  if (shape) w.shape.compute(w.map, w.descriptors.rows(), Eigen::Map<VectorXf>(shape, w.shape_size), source.up(i));
}

// Stage 1 (docs/method.md §1-3): read, NDT map, IRON, standardise; one matrix per cloud; and the
// shape features of each map (bag/shape.hpp) into the rows of `shapes` when they are used.
std::vector<RowMatrixf> compute_descriptors(const TrainingSource& source, const Config& config,
                                            const TrainOptions& options, RowMatrixf& shapes,
                                            TrainStage stage = TrainStage::Descriptors) {
  const std::size_t n = source.size();
  std::vector<RowMatrixf> per_cloud(n);
  const bool with_shape = config.uses_linear() && config.shape.enabled;
  shapes.resize(with_shape ? static_cast<Eigen::Index>(n) : 0, ShapeFeatures::size(config.shape));
  tbb::enumerable_thread_specific<DescriptorWorker> workers([&] { return DescriptorWorker(config); });
  for (std::size_t chunk = 0; chunk < n; chunk += kCloudsPerChunk) {
    const std::size_t end = std::min(n, chunk + kCloudsPerChunk);
    for_each_block(end - chunk, kCloudsPerBlock, [&](std::size_t, std::size_t b, std::size_t e) {
      DescriptorWorker& w = workers.local();
      for (std::size_t i = chunk + b; i < chunk + e; ++i) {
        describe(w, source.cloud(i), mix64(config.seed ^ i), source, i,
                 with_shape ? shapes.row(static_cast<Eigen::Index>(i)).data() : nullptr);
        per_cloud[i] = w.descriptors.values;
      }
    });
    notify(options, stage, end, n);
  }
  return per_cloud;
}

// The linear features of the copies of every used cloud, in the rows of `features` after the
// first used.size(), copy by copy: the translated ones 1..grid_copies-1, then the cut ones
// (classify/copies.hpp).
// The clouds are read again: keeping their descriptors from stage 1 would take copies times the
// memory of the largest matrix of training.
void copy_features(const TrainingSource& source, const Config& config, const Model& model,
                   const std::vector<std::size_t>& used, const TrainOptions& options, RowMatrixf& features,
                   TrainStage stage = TrainStage::Copies) {
  const bool with_shape = config.shape.enabled;
  const int grid = config.classifier.grid_copies, copies = config.classifier.fitted_copies();
  const std::size_t n = used.size();
  struct Worker {
    DescriptorWorker describe;
    SignatureEncoder encoder;
    Cloud copy;
    VectorXf signature, shape;
  };
  tbb::enumerable_thread_specific<Worker> workers([&] {
    return Worker{DescriptorWorker(config), SignatureEncoder(model.whitening, model.codebook, config.signature), {},
                  VectorXf(config.codebook.words), VectorXf(ShapeFeatures::size(config.shape))};
  });
  for (std::size_t chunk = 0; chunk < n; chunk += kCloudsPerChunk) {
    const std::size_t end = std::min(n, chunk + kCloudsPerChunk);
    for_each_block(end - chunk, kCloudsPerBlock, [&](std::size_t, std::size_t b, std::size_t e) {
      Worker& w = workers.local();
      for (std::size_t u = chunk + b; u < chunk + e; ++u) {
        const std::size_t i = used[u];
        const Cloud cloud = source.cloud(i);
        for (int j = 1; j < copies; ++j) {
          if (j < grid) grid_copy(cloud, j, config.ndt.cell_size_m, w.copy);
          else cut_copy(cloud, config.seed, i, j - grid, w.copy);
          describe(w.describe, w.copy, mix64(config.seed ^ i), source, i, with_shape ? w.shape.data() : nullptr);
          const auto row = static_cast<Eigen::Index>(static_cast<std::size_t>(j) * n + u);
          if (w.describe.descriptors.rows() == 0) {  // the copy lost the cloud's few cells: repeat the cloud
            features.row(row) = features.row(static_cast<Eigen::Index>(u));
            continue;
          }
          w.encoder.encode(w.describe.descriptors.values, w.signature);
          assemble_features(w.signature, with_shape ? w.shape : VectorXf(), config, features.row(row).transpose());
        }
      }
    });
    notify(options, stage, end, n);
  }
}

// The linear features of the background clouds that give a descriptor (their copies after
// them, as copy_features orders them), encoded with the known classes' code book; how many
// gave one goes to `used_count`, and each row's share of the background's weight (the same for
// every object, split evenly over its scans and copies; summing to 1) to `shares`.
RowMatrixf background_features(const TrainingSource& background, const Config& config, const Model& model,
                               const TrainOptions& options, std::size_t& used_count, std::vector<double>& shares) {
  // One progress count over both passes (the clouds, then their copies when there are any).
  const int copies = config.classifier.fitted_copies();
  const std::size_t n = background.size(), passes = copies > 1 ? 2 : 1;
  auto pass_options = [&](std::size_t pass) {
    TrainOptions o = options;
    if (options.progress)
      o.progress = [&options, pass, n, passes](const TrainProgress& p) {
        options.progress({p.stage, pass * n + p.done * n / std::max<std::size_t>(p.total, 1), passes * n});
      };
    return o;
  };
  RowMatrixf shapes;
  std::vector<RowMatrixf> per_cloud =
      compute_descriptors(background, config, pass_options(0), shapes, TrainStage::Background);
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < per_cloud.size(); ++i)
    if (per_cloud[i].rows() > 0) used.push_back(i);
  used_count = used.size();
  if (used.empty()) throw InputError("no background cloud gives an IRON descriptor (" + background.name(0) + "...)");
  RowMatrixf features(static_cast<Eigen::Index>(used.size() * static_cast<std::size_t>(copies)),
                      linear_feature_count(config));
  tbb::enumerable_thread_specific<std::pair<SignatureEncoder, VectorXf>> encoders([&] {
    return std::pair(SignatureEncoder(model.whitening, model.codebook, config.signature), VectorXf(config.codebook.words));
  });
  for_each_block(used.size(), kCloudsPerBlock, [&](std::size_t, std::size_t b, std::size_t e) {
    auto& [encoder, signature] = encoders.local();
    for (std::size_t u = b; u < e; ++u) {
      encoder.encode(per_cloud[used[u]], signature);
      per_cloud[used[u]] = RowMatrixf();
      const VectorXf shape = shapes.rows() > 0 ? VectorXf(shapes.row(static_cast<Eigen::Index>(used[u])).transpose())
                                               : VectorXf();
      assemble_features(signature, shape, config, features.row(static_cast<Eigen::Index>(u)).transpose());
    }
  });
  if (copies > 1) copy_features(background, config, model, used, pass_options(1), features, TrainStage::Background);
  // Every object weighs the same, however many scans show it (a scan without an object name
  // is its own object): a background of many views of a few things would otherwise be those.
  std::map<std::string, std::size_t> scans_of;
  std::vector<std::string> object(used.size());
  for (std::size_t u = 0; u < used.size(); ++u) {
    object[u] = background.object(used[u]);
    if (object[u].empty()) {  // a key no real name has: it holds a newline
      object[u] = std::to_string(u);
      object[u].push_back('\n');
    }
    ++scans_of[object[u]];
  }
  shares.resize(used.size() * static_cast<std::size_t>(copies));
  for (std::size_t u = 0; u < used.size(); ++u)
    for (int j = 0; j < copies; ++j)
      shares[static_cast<std::size_t>(j) * used.size() + u] =
          1.0 / (static_cast<double>(scans_of.size()) * static_cast<double>(scans_of[object[u]]) * copies);
  return features;
}

}  // namespace

const char* to_string(TrainStage stage) {
  switch (stage) {
    case TrainStage::Read: return "read";
    case TrainStage::Descriptors: return "descriptors";
    case TrainStage::Whitening: return "whitening";
    case TrainStage::KMeans: return "kmeans";
    case TrainStage::Signatures: return "signatures";
    case TrainStage::Copies: return "copies";
    case TrainStage::Background: return "background";
    case TrainStage::Classifier: return "classifier";
    case TrainStage::Outliers: return "outliers";
  }
  return "?";
}

InMemorySource::InMemorySource(const std::vector<Cloud>& clouds, const std::vector<int>& labels,
                               const std::vector<std::string>* objects)
    : clouds_(clouds), labels_(labels), objects_(objects) {
  if (clouds.size() != labels.size()) throw InputError("clouds and labels differ in number");
  if (objects && objects->size() != clouds.size()) throw InputError("clouds and objects differ in number");
}

Model train(const TrainingSource& source, const std::vector<std::string>& class_names, const Config& config,
            const TrainOptions& options, TrainReport* report_out, const TrainingSource* background) {
  config.validate();
  if (background && background->size() == 0) background = nullptr;
  if (background && !config.uses_linear())
    throw InputError("background clouds need classifier.method \"linear\" (the paper preset's kNN has no use for them)");
  const auto t_start = Clock::now();
  const int classes = static_cast<int>(class_names.size());
  if (classes < 1) throw InputError("training needs at least one class");
  for (std::size_t i = 0; i < source.size(); ++i)
    if (source.label(i) < 0 || source.label(i) >= classes)
      throw InputError(source.name(i) + ": label " + std::to_string(source.label(i)) + " is not a class");

  TrainReport report;
  report.clouds = source.size();
  Model model;
  model.config = config;
  model.class_names = class_names;

  with_threads(options.threads, [&] {
    // 1. Descriptors per cloud (parallel over clouds, written by index).
    auto t = Clock::now();
    RowMatrixf shapes;
    std::vector<RowMatrixf> per_cloud = compute_descriptors(source, config, options, shapes);
    std::vector<std::size_t> used;  // clouds with at least one descriptor
    for (std::size_t i = 0; i < per_cloud.size(); ++i) {
      if (per_cloud[i].rows() > 0) used.push_back(i);
      else report.skipped_names.push_back(source.name(i));
    }
    report.skipped_clouds = report.skipped_names.size();
    std::vector<Eigen::Index> offset(used.size() + 1, 0);
    for (std::size_t u = 0; u < used.size(); ++u) offset[u + 1] = offset[u] + per_cloud[used[u]].rows();
    const int dim = config.iron.dimension();
    RowMatrixf all(offset.back(), dim);
    for (std::size_t u = 0; u < used.size(); ++u) {
      all.middleRows(offset[u], per_cloud[used[u]].rows()) = per_cloud[used[u]];
      per_cloud[used[u]] = RowMatrixf();
    }
    report.descriptors = static_cast<std::size_t>(all.rows());
    report.clouds_per_class.assign(static_cast<std::size_t>(classes), 0);
    for (std::size_t i : used) ++report.clouds_per_class[static_cast<std::size_t>(source.label(i))];
    for (int c = 0; c < classes; ++c)
      if (report.clouds_per_class[static_cast<std::size_t>(c)] < 2)
        throw InputError("class '" + class_names[static_cast<std::size_t>(c)] + "' has " +
                         std::to_string(report.clouds_per_class[static_cast<std::size_t>(c)]) +
                         " usable cloud(s) (with at least one IRON descriptor); training needs at least 2");
    report.seconds_descriptors = seconds_since(t);

    // 2. PCA whitening over all descriptors (paper V-C).
    t = Clock::now();
    notify(options, TrainStage::Whitening, 0, 1);
    model.whitening = fit_whitening(all, config.whitening);
    report.whitened_dim = model.whitening.output_dim();
    report.seconds_whitening = seconds_since(t);
    notify(options, TrainStage::Whitening, 1, 1);

    // 3. Code book: K-means on (a sample of) the whitened descriptors (paper V-D).
    t = Clock::now();
    {
      // Whiten only the descriptors K-means will see (config.codebook.max_descriptors).
      RowMatrixf whitened;
      const long long cap = config.codebook.max_descriptors;
      if (cap > 0 && all.rows() > cap) {
        const std::vector<Eigen::Index> rows = sample_rows(all.rows(), cap, kmeans_sample_seed(config.seed));
        RowMatrixf subset(static_cast<Eigen::Index>(rows.size()), all.cols());
        for (std::size_t r = 0; r < rows.size(); ++r) subset.row(static_cast<Eigen::Index>(r)) = all.row(rows[r]);
        model.whitening.apply(subset, whitened);
      } else {
        model.whitening.apply(all, whitened);
      }
      model.codebook = train_codebook(whitened, config.codebook, config.seed, &report.kmeans, [&](int it, double changed) {
        notify(options, TrainStage::KMeans, static_cast<std::size_t>(it),
               static_cast<std::size_t>(config.codebook.max_iterations), changed);
      });
    }
    report.seconds_kmeans = seconds_since(t);

    // 4. One signature per cloud (paper V-E), parallel over clouds.
    t = Clock::now();
    model.signatures.resize(static_cast<Eigen::Index>(used.size()), config.codebook.words);
    model.labels.resize(used.size());
    // The same encoder as Classifier (whitening folded into the code book), so a training
    // cloud classified later gets exactly its stored signature.
    tbb::enumerable_thread_specific<SignatureEncoder> encoders(
        [&] { return SignatureEncoder(model.whitening, model.codebook, config.signature); });
    for_each_block(used.size(), kCloudsPerBlock, [&](std::size_t, std::size_t b, std::size_t e) {
      SignatureEncoder& encoder = encoders.local();
      for (std::size_t u = b; u < e; ++u) {
        Eigen::Map<VectorXf> target(model.signatures.row(static_cast<Eigen::Index>(u)).data(), model.signatures.cols());
        encoder.encode(all.middleRows(offset[u], offset[u + 1] - offset[u]), target);
        model.labels[u] = source.label(used[u]);
      }
    });
    report.seconds_signatures = seconds_since(t);
    notify(options, TrainStage::Signatures, used.size(), used.size());

    // 5. The linear classifier on the Hellinger signature and the shape features.
    if (config.uses_linear()) {
      t = Clock::now();
      notify(options, TrainStage::Classifier, 0, 1);
      const int copies = config.classifier.fitted_copies();
      RowMatrixf features(static_cast<Eigen::Index>(used.size() * static_cast<std::size_t>(copies)),
                          linear_feature_count(config));
      for (std::size_t u = 0; u < used.size(); ++u) {
        const auto row = static_cast<Eigen::Index>(u);
        const VectorXf shape = shapes.rows() > 0 ? VectorXf(shapes.row(static_cast<Eigen::Index>(used[u])).transpose())
                                                 : VectorXf();
        assemble_features(model.signatures.row(row).transpose(), shape, config, features.row(row).transpose());
      }
      std::vector<int> labels;  // every copy has its cloud's label
      for (int j = 0; j < copies; ++j) labels.insert(labels.end(), model.labels.begin(), model.labels.end());
      if (copies > 1) {
        copy_features(source, config, model, used, options, features);
        report.grid_copy_clouds = used.size() * static_cast<std::size_t>(config.classifier.grid_copies - 1);
        report.cut_copy_clouds = used.size() * static_cast<std::size_t>(config.classifier.cut_copies);
      }
      // The scaler is the known classes' alone: with background clouds, the known classes'
      // features are standardised as without them.
      model.scaler = fit_feature_scaler(features);
      apply_feature_scaler(model.scaler, features);
      if (background) {
        std::vector<double> shares;
        RowMatrixf extra = background_features(*background, config, model, options, report.background_clouds, shares);
        report.skipped_background = background->size() - report.background_clouds;
        apply_feature_scaler(model.scaler, extra);
        // Every known row weighs 1; the background's rows together weigh background_weight
        // times an average known class's rows.
        const double total = config.classifier.background_weight * static_cast<double>(labels.size()) /
                             static_cast<double>(classes);
        std::vector<double> weights(labels.size(), 1.0);
        for (const double share : shares) weights.push_back(total * share);
        labels.resize(weights.size(), classes);
        RowMatrixf joined(features.rows() + extra.rows(), features.cols());
        joined << features, extra;
        features = RowMatrixf();
        model.linear = fit_logistic(joined, labels, classes + 1, config.classifier, &report.linear, weights);
        model.background = true;
      } else {
        model.linear = fit_logistic(features, labels, classes, config.classifier, &report.linear);
      }
      report.seconds_classifier = seconds_since(t);
      notify(options, TrainStage::Classifier, 1, 1);
    }

    // 6. Class Gaussians (paper V-G) and the rejection threshold: the chi-squared quantile, or
    // the leave-object-out calibration of the neighbour distance (classify/novelty.hpp).
    t = Clock::now();
    std::map<std::string, int> object_ids;
    std::vector<int> objects(used.size());
    for (std::size_t u = 0; u < used.size(); ++u) {
      const std::string name = source.object(used[u]);
      objects[u] = name.empty() ? -1 - static_cast<int>(u)  // its own object
                                : object_ids.emplace(name, static_cast<int>(object_ids.size())).first->second;
    }
    report.objects = object_ids.size() + static_cast<std::size_t>(std::count_if(objects.begin(), objects.end(), [](int o) { return o < 0; }));
    model.gaussians = fit_class_gaussians(model.signatures, model.labels, classes, config.outlier);
    // One leave-object-out pass for both: the rejection's rank and the recall's nearest.
    const bool neighbour = config.uses_neighbour_rejection(), recall = config.uses_linear() && config.classifier.recall > 0;
    std::vector<int> ranks;
    if (neighbour) ranks.push_back(config.outlier.neighbour_rank);
    if (recall) ranks.push_back(1);
    const std::vector<std::vector<double>> held_out =
        ranks.empty() ? std::vector<std::vector<double>>{}
                      : leave_object_out_scores(model.signatures, model.labels, objects, classes, ranks);
    auto any_finite = [](const std::vector<double>& v) {
      return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (neighbour) {
      const std::vector<double>& scores = held_out.front();
      if (!any_finite(scores))
        throw InputError("the neighbour rejection needs at least two objects in some class (or no object names)");
      model.rejection_quantiles = quantile_table(scores, kRejectionQuantiles);
      model.threshold = quantile(scores, config.outlier.acceptance);
    }
    if (recall) {
      const std::vector<double>& nearest = held_out.back();
      if (!any_finite(nearest))
        throw InputError("classifier.recall needs at least two objects in some class (or no object names)");
      model.recall_distance = quantile(nearest, config.classifier.recall);
    }
    if (!neighbour) model.threshold = rejection_threshold(config.codebook.words, config.outlier.p);
    report.seconds_outliers = seconds_since(t);
    notify(options, TrainStage::Outliers, 1, 1);
  });
  report.seconds_total = seconds_since(t_start);
  if (report_out) *report_out = report;
  return model;
}

}  // namespace ironbag
