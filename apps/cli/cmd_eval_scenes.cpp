// ironbag eval-scenes --model MODEL --data DIR [--json OUT] [--report OUT.html]: the frame
// pipeline on rendered scenes against their ground truth (library: ironbag/eval/scene_eval.hpp).
#include <cstdio>
#include <fstream>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/eval/scene_eval.hpp"

namespace ironbag::cli {
namespace {

struct EvalScenesOptions {
  std::string model, data, json, report, config;
  eval::SceneEvalOptions eval;
  bool no_reject = false, quiet = false;
  std::optional<double> acceptance;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw IoError(path, "cannot write");
}

void print(const eval::SceneEvalResult& r, const eval::SceneEvalOptions& o) {
  std::printf("%zu frames, %zu objects in view, %zu clusters (min IoU %.2f; recall over objects at least %.0f%% "
              "visible)\n",
              r.frames, r.objects_in_view, r.clusters, o.min_iou, 100.0 * o.min_visible_fraction);
  std::printf("%-12s %8s %8s %12s %9s %10s %10s\n", "class", "objects", "found", "found+right", "clusters",
              "prec.found", "prec.right");
  auto pct = [](std::size_t a, std::size_t b) { return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; };
  for (const eval::SceneClassFigures& f : r.classes) {
    std::printf("%-12s %8zu %7.1f%% %11.1f%%", (f.name + (f.known ? "" : "*")).c_str(), f.objects, pct(f.found, f.objects),
                pct(f.found_right, f.objects));
    if (f.known)
      std::printf(" %9zu %9.1f%% %9.1f%%\n", f.clusters, pct(f.clusters_matched, f.clusters),
                  pct(f.clusters_matched_right, f.clusters));
    else
      std::printf("\n");
  }
  std::printf("(* a class the model does not know: right = called unknown)\n");
  std::printf("split objects %zu (%.1f%%), merged objects %zu (%.1f%%), false clusters %zu (%.1f%% of clusters), "
              "unmatched clusters %zu\n",
              r.split, pct(r.split, r.objects_in_view), r.merged, pct(r.merged, r.objects_in_view), r.false_clusters,
              pct(r.false_clusters, r.clusters), r.unmatched_clusters);
  std::printf("time per frame (%.0f pixels): mean %.2f ms, median %.2f ms, max %.2f ms;", r.mean_points,
              1e3 * r.mean_seconds, 1e3 * r.median_seconds, 1e3 * r.max_seconds);
  for (int s = 0; s < static_cast<int>(SceneStage::Count); ++s)
    std::printf(" %s %.3f", to_string(static_cast<SceneStage>(s)), 1e3 * r.mean_stage_seconds[static_cast<std::size_t>(s)]);
  std::printf(" ms\n");
}

}  // namespace

void add_eval_scenes(CLI::App& app) {
  auto opt = std::make_shared<EvalScenesOptions>();
  auto* cmd = app.add_subcommand("eval-scenes", "Run the frame pipeline on rendered scenes (`ironbag dataset scenes`) "
                                                "and compare with their ground truth");
  cmd->add_option("--model", opt->model, "Model file from `ironbag train`")->required();
  cmd->add_option("--data", opt->data, "Folder of scenes (DIR/scene-*/frame-*.png with truth/)")->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--json", opt->json, "Write the figures as JSON to this file");
  cmd->add_option("--report", opt->report, "Write a self-contained HTML page with pictures to this file");
  cmd->add_option("--config", opt->config, "JSON file with the scene settings (as `ironbag scene --config`)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--min-iou", opt->eval.min_iou, "Intersection over union at which a cluster finds an object")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--min-visible", opt->eval.min_visible_fraction, "Recall counts objects at least this visible")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--pictures", opt->eval.pictures, "Frames drawn in the report")->capture_default_str();
  cmd->add_option("--threads", opt->eval.threads, "Frames in parallel, each on one core (0 = all cores)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-reject", opt->no_reject, "Turn outlier rejection off");
  add_acceptance_option(*cmd, opt->acceptance);
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  cmd->callback([opt] {
    SceneConfig config = opt->config.empty() ? SceneConfig{} : scene_config_from_json(read_text_file(opt->config), opt->config);
    if (opt->no_reject) config.reject = false;
    if (opt->acceptance) config.acceptance = opt->acceptance;
    const Model model = load_model(opt->model);
    const std::vector<std::string> frames = eval::scene_frames(opt->data);
    const bool quiet = opt->quiet;
    const eval::SceneEvalResult r = eval::evaluate_scenes(model, config, frames, opt->eval, [quiet](std::size_t done, std::size_t total) {
      if (!quiet && (done == total || done % 20 == 0)) std::fprintf(stderr, "frames: %zu/%zu\n", done, total);
    });
    print(r, opt->eval);
    if (!opt->json.empty()) write_text(opt->json, eval::scene_eval_json(r, opt->eval));
    if (!opt->report.empty()) write_text(opt->report, eval::scene_eval_html(r, opt->eval, "ironbag eval-scenes: " + opt->data));
  });
}

}  // namespace ironbag::cli
