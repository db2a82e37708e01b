// The `ironbag` command: train, classify, scene, bench, dataset, scan, eval, eval-scenes.
#include <iostream>

#include "commands.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag::cli {
int& exit_status() {
  static int status = 0;
  return status;
}
}  // namespace ironbag::cli

int main(int argc, char** argv) {
  CLI::App app{"ironbag: tell humans and objects apart in depth data (IRON-BAG)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(IRONBAG_CLI_VERSION));
  ironbag::cli::add_train(app);
  ironbag::cli::add_classify(app);
  ironbag::cli::add_bench(app);
  ironbag::cli::add_dataset(app);
  ironbag::cli::add_scan(app);
  ironbag::cli::add_eval(app);
  ironbag::cli::add_scene(app);
  ironbag::cli::add_eval_scenes(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ironbag::Error& e) {
    std::cerr << "ironbag: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ironbag: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return ironbag::cli::exit_status();
}
