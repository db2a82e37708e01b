#pragma once
// The evaluation as one self-contained HTML page: no script, style sheet, font or
// image is fetched; every figure is inline SVG. Shows the summed and per-round confusion
// matrices as heat maps, accuracy per round, per-stage timing bars (classification on one
// thread, training per round) and example scans drawn as their NDT cell means, projected on
// their two main axes and coloured by predicted class (right and wrong examples).
#include <string>

#include "ironbag/eval/evaluate.hpp"

namespace ironbag::eval {

std::string report_html(const EvalResult& result);

/// Writes report_html(result) to `path`; throws IoError when it cannot be written.
void write_report_html(const EvalResult& result, const std::string& path);

}  // namespace ironbag::eval
