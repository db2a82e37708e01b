// ironbag train --data DIR --out MODEL [--background DIR2] [--preset default|paper] [--config FILE.json] [--threads N] [--seed S]
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/classify/model_file.hpp"

namespace ironbag::cli {

void add_train(CLI::App& app) {
  struct Options {
    std::string data, out, background, config, preset = "default";
    int threads = 0;
    std::uint64_t seed = 0;
    bool seed_given = false, quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("train", "Train a model on a data set DIR/<class>/[<object>/]<scan>.<ext>");
  cmd->add_option("--data", opt->data, "Data set folder")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opt->out, "Model file to write")->required();
  cmd->add_option("--background", opt->background,
                  "Data set of things that belong to no class (any class folders): learned as background, "
                  "and a scan like them is rejected as unknown (default preset only)")
      ->check(CLI::ExistingDirectory);
  add_preset_option(*cmd, opt->preset);
  cmd->add_option("--config", opt->config, "JSON file overriding the preset's parameters")->check(CLI::ExistingFile);
  cmd->add_option("--threads", opt->threads, "Threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  auto* seed = cmd->add_option("--seed", opt->seed, "Random seed (overrides the config's)");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  cmd->callback([opt, seed] {
    Config config = load_config(opt->config, opt->preset);
    if (seed->count() > 0) config.seed = opt->seed;
    const io::Dataset dataset = io::list_dataset(opt->data);
    if (!opt->quiet)
      std::fprintf(stderr, "data set %s: %zu scans in %zu classes\n", opt->data.c_str(), dataset.scans.size(),
                   dataset.classes.size());
    io::DatasetSource source(dataset);
    io::Dataset background;
    if (!opt->background.empty()) {
      background = io::list_dataset(opt->background);
      if (!opt->quiet)
        std::fprintf(stderr, "background %s: %zu scans\n", opt->background.c_str(), background.scans.size());
    }
    const io::DatasetSource background_source(background);
    TrainOptions options;
    options.threads = opt->threads;
    options.progress = progress_printer(opt->quiet);
    TrainReport report;
    const Model model = train(source, dataset.classes, config, options, &report,
                              opt->background.empty() ? nullptr : &background_source);
    save_model(model, opt->out);
    print_train_summary(report, dataset.classes);
    std::printf("model written to %s\n", opt->out.c_str());
  });
}

}  // namespace ironbag::cli
