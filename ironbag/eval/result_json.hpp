#pragma once
// An evaluation as JSON: every figure per round and summed, the config, the data
// set summary and the machine. Fractions are in [0, 1], times in seconds; NaN becomes null.
#include <string>

#include "ironbag/eval/evaluate.hpp"

namespace ironbag::eval {

std::string to_json(const EvalResult& result);

/// Writes to_json(result) to `path`; throws IoError when it cannot be written.
void write_json(const EvalResult& result, const std::string& path);

}  // namespace ironbag::eval
