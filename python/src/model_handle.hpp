#pragma once
// ironbag.Model: a trained Model shared by Python and by every thread that classifies with it.
// The Model is immutable; each thread that classifies gets its own Classifier (the library's
// threading contract: one Classifier per thread over a shared Model) and point buffer, made on
// the thread's first call and kept while the model lives, so a call allocates no buffers.
#include <tbb/enumerable_thread_specific.h>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "classification.hpp"
#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/trainer.hpp"

namespace ironbag::python {

class ModelHandle {
 public:
  explicit ModelHandle(Model model, std::optional<TrainReport> report = std::nullopt);

  const Model& model() const { return *model_; }
  /// The class names, kept alive by whoever holds them (a Classification keeps them).
  std::shared_ptr<const std::vector<std::string>> class_names() const {
    return {model_, &model_->class_names};
  }
  const std::optional<TrainReport>& report() const { return report_; }
  /// `c` with this model's class names and whether it has a background (ironbag.Classification).
  NamedClassification named(Classification c) const { return {std::move(c), class_names(), model_->background}; }

  /// The calling thread's classifier and point buffer. Needs no GIL.
  struct Worker {
    explicit Worker(const Model& model) : classifier(model) {}
    Classifier classifier;
    Cloud cloud;
  };
  Worker& worker();

 private:
  std::shared_ptr<const Model> model_;
  std::optional<TrainReport> report_;
  tbb::enumerable_thread_specific<std::unique_ptr<Worker>> workers_;
};

using ModelPtr = std::shared_ptr<ModelHandle>;

}  // namespace ironbag::python
