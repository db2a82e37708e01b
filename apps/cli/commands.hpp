#pragma once
// Each subcommand lives in its own file and registers itself on the top-level app.
// A command's callback throws on failure; main() turns errors into messages and exit codes.
#include <CLI/CLI.hpp>

namespace ironbag::cli {

void add_train(CLI::App& app);
void add_classify(CLI::App& app);
void add_bench(CLI::App& app);
void add_dataset(CLI::App& app);   // dataset shapes | dataset sweethome3d | dataset scenes
void add_scan(CLI::App& app);
void add_eval(CLI::App& app);
void add_scene(CLI::App& app);
void add_eval_scenes(CLI::App& app);

/// Exit status a command asks for (0 unless a command sets it, e.g. classify with bad files).
int& exit_status();

}  // namespace ironbag::cli
