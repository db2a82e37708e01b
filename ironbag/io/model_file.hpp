#pragma once
// The model file (docs/model-format.md): magic, format version, a JSON header that describes
// the model and every binary section, the sections, and a CRC-32 of everything before it.
// Written to a temporary file beside the target and renamed, so a crash never leaves a
// half-written model. Loading checks everything and throws ModelFileError naming the file.
#include <string>

#include "ironbag/classify/model.hpp"

namespace ironbag::io {

inline constexpr int kModelFormatVersion = 1;

void save_model(const Model& model, const std::string& path);
Model load_model(const std::string& path);

}  // namespace ironbag::io
