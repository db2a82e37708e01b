// ironbag train --data DIR --out MODEL [--preset default|paper] [--config FILE.json] [--threads N] [--seed S]
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/classify/model_file.hpp"

namespace ironbag::cli {

void add_train(CLI::App& app) {
  struct Options {
    std::string data, out, config, preset = "default";
    int threads = 0;
    std::uint64_t seed = 0;
    bool seed_given = false, quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("train", "Train a model on a data set DIR/<class>/[<object>/]<scan>.<ext>");
  cmd->add_option("--data", opt->data, "Data set folder")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opt->out, "Model file to write")->required();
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
    TrainOptions options;
    options.threads = opt->threads;
    options.progress = progress_printer(opt->quiet);
    TrainReport report;
    const Model model = train(source, dataset.classes, config, options, &report);
    save_model(model, opt->out);
    print_train_summary(report, dataset.classes);
    std::printf("model written to %s\n", opt->out.c_str());
  });
}

}  // namespace ironbag::cli
