#pragma once
// Helpers shared by the subcommands: config files, progress lines, option parsing.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/config.hpp"
#include "ironbag/io/dataset.hpp"

namespace ironbag::cli {

/// The preset's values (preset_config: "default" or "paper"), overridden by the JSON file at
/// `path` when it is not empty (a "preset" key in the file overrides `preset`).
Config load_config(const std::string& path, const std::string& preset = "default");
/// The --preset option of train and eval, bound to `preset`.
void add_preset_option(CLI::App& cmd, std::string& preset);
/// The --acceptance option of scene and eval-scenes (SceneConfig::acceptance), bound to `acceptance`.
void add_acceptance_option(CLI::App& cmd, std::optional<double>& acceptance);

/// The whole text of `path`; IoError when it cannot be read.
std::string read_text_file(const std::string& path);

/// Natural order of names: runs of digits compare as numbers ("frame-2" < "frame-10").
bool natural_less(const std::string& a, const std::string& b);

/// Prints training progress lines to stderr ("descriptors: 512/2100 clouds" ...).
std::function<void(const TrainProgress&)> progress_printer(bool quiet);

/// Prints the training summary (classes, scans per class, descriptors, time per stage).
void print_train_summary(const TrainReport& report, const std::vector<std::string>& classes);

/// "a,b,,c" -> {"a", "b", "c"}: a comma-separated option value, empty items dropped.
std::vector<std::string> split_list(const std::string& list);

/// The scanning commands' region of interest (sim::ScanConfig::region_margin_m): options
/// --region-margin M (metres, >= 0) and --no-region, bound to `margin_m` and `off`.
void add_region_options(CLI::App& cmd, double& margin_m, bool& off);
/// The margin those options chose: empty with --no-region.
inline std::optional<double> region_margin(double margin_m, bool off) {
  return off ? std::nullopt : std::optional<double>(margin_m);
}

/// Median and mean of a sample (the sample is reordered).
double median(std::vector<double>& values);

}  // namespace ironbag::cli
