#pragma once
// The model file (docs/model-format.md): magic, format version, a JSON header that describes
// the model and every binary section, the sections, and a CRC-32 of everything before it.
// Written to a temporary file beside the target and renamed, so a crash never leaves a
// half-written model. Loading checks everything and throws ModelFileError naming the file.
#include <string>
#include <string_view>

#include "ironbag/classify/model.hpp"

namespace ironbag {

/// The version written. Version 2 added the linear classifier's and the neighbour rejection's
/// sections and the config's shape, classifier and outlier.method fields; version 3 the
/// header's recall distance (classifier.recall). Older files load as they were trained: version
/// 1 as the paper's method, versions 1 and 2 without recall (docs/model-format.md).
inline constexpr int kModelFormatVersion = 3;
/// The oldest version read.
inline constexpr int kOldestModelFormatVersion = 1;

/// Writes `model` to `path` atomically. Throws InputError for an inconsistent model (naming the
/// problem), ConfigError for an invalid config, IoError when the file cannot be written.
void save_model(const Model& model, const std::string& path);
/// The bytes save_model writes, in memory (the same checks, the same errors but IoError).
std::string save_model_to_memory(const Model& model);
/// Reads the model at `path`. Throws ModelFileError naming the file and the problem.
Model load_model(const std::string& path);
/// The same from the bytes of a model file held in memory; `name` stands for the file in messages.
Model load_model_from_memory(std::string_view bytes, const std::string& name = "<memory>");

}  // namespace ironbag
