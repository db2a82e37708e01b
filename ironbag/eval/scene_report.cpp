// The figures of evaluate_scenes as JSON and as a self-contained HTML page (scene_eval.hpp).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "ironbag/eval/detail/html.hpp"
#include "ironbag/eval/scene_eval.hpp"

namespace ironbag::eval {
namespace {

constexpr double kPercent = 100.0, kMs = 1e3;

using detail::escape;
using detail::fmt;

std::string pct(std::size_t part, std::size_t whole) {
  return whole ? fmt("%.1f%%", kPercent * static_cast<double>(part) / static_cast<double>(whole)) : "n/a";
}


// RFC 4648 base64, for pictures embedded as data: URIs. Written here because none of the
// project's libraries offers it in a public interface (Boost's is a detail of Beast).
std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto b = [&](std::size_t k) { return k < bytes.size() ? static_cast<unsigned char>(bytes[k]) : 0u; };
    const unsigned v = (b(i) << 16) | (b(i + 1) << 8) | b(i + 2);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

}  // namespace

std::string scene_eval_json(const SceneEvalResult& r, const SceneEvalOptions& options) {
  nlohmann::ordered_json j;
  j["options"] = {{"min_iou", options.min_iou},
                  {"min_visible_fraction", options.min_visible_fraction},
                  {"min_part", options.min_part},
                  {"min_part_pixels", options.min_part_pixels},
                  {"threads", options.threads}};
  j["frames"] = r.frames;
  j["objects_in_view"] = r.objects_in_view;
  j["split"] = r.split;
  j["merged"] = r.merged;
  j["clusters"] = r.clusters;
  j["false_clusters"] = r.false_clusters;
  j["unmatched_clusters"] = r.unmatched_clusters;
  j["classes"] = nlohmann::ordered_json::array();
  for (const SceneClassFigures& f : r.classes)
    j["classes"].push_back({{"name", f.name},
                            {"known", f.known},
                            {"objects", f.objects},
                            {"found", f.found},
                            {"found_right", f.found_right},
                            {"recall_found", f.recall_found()},
                            {"recall_right", f.recall_right()},
                            {"clusters", f.clusters},
                            {"clusters_matched", f.clusters_matched},
                            {"clusters_matched_right", f.clusters_matched_right},
                            {"precision_found", f.precision_found()},
                            {"precision_right", f.precision_right()}});
  j["objects"] = nlohmann::ordered_json::array();
  for (const SceneObjectOutcome& o : r.objects)
    j["objects"].push_back({{"frame", o.frame},
                            {"class", o.class_name},
                            {"instance", o.instance},
                            {"visible_fraction", o.visible_fraction},
                            {"visible_pixels", o.visible_pixels},
                            {"parts", o.parts},
                            {"merged", o.merged},
                            {"iou", o.iou},
                            {"called", o.called.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(o.called)}});
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (int s = 0; s < static_cast<int>(SceneStage::Count); ++s)
    stages[to_string(static_cast<SceneStage>(s))] = r.mean_stage_seconds[static_cast<std::size_t>(s)];
  j["time"] = {{"mean_stage_seconds", stages},
               {"mean_seconds", r.mean_seconds},
               {"median_seconds", r.median_seconds},
               {"max_seconds", r.max_seconds},
               {"mean_points", r.mean_points}};
  return j.dump(2) + "\n";
}

std::string scene_eval_html(const SceneEvalResult& r, const SceneEvalOptions& options, const std::string& title) {
  std::string h = "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + escape(title) +
                  "</title><style>body{font-family:sans-serif;margin:24px;max-width:1400px}"
                  "table{border-collapse:collapse;margin:12px 0}td,th{border:1px solid #ccc;padding:4px 8px;"
                  "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}"
                  "img{image-rendering:pixelated;width:48%;margin:0 1% 8px 0}</style></head><body>";
  h += "<h1>" + escape(title) + "</h1>";
  h += "<p>" + std::to_string(r.frames) + " frames, " + std::to_string(r.objects_in_view) +
       " objects in view, " + std::to_string(r.clusters) + " clusters. An object is found when a cluster covers it at "
       "an intersection over union of at least " + fmt("%.2f", options.min_iou) + "; recall counts the objects at "
       "least " + fmt("%.0f%%", kPercent * options.min_visible_fraction) + " visible.</p>";
  h += "<h2>Per class</h2><table><tr><th>class</th><th>objects</th><th>found</th><th>found, right class</th>"
       "<th>clusters called it</th><th>precision (found)</th><th>precision (right)</th></tr>";
  for (const SceneClassFigures& f : r.classes) {
    h += "<tr><td>" + escape(f.name) + (f.known ? "" : " (unknown class: right = called unknown)") + "</td><td>" +
         std::to_string(f.objects) + "</td><td>" + pct(f.found, f.objects) + "</td><td>" + pct(f.found_right, f.objects) +
         "</td>";
    if (f.known)
      h += "<td>" + std::to_string(f.clusters) + "</td><td>" + pct(f.clusters_matched, f.clusters) + "</td><td>" +
           pct(f.clusters_matched_right, f.clusters) + "</td>";
    else
      h += "<td></td><td></td><td></td>";
    h += "</tr>";
  }
  h += "</table><h2>Segmentation</h2><table><tr><th>what</th><th>count</th><th>share</th></tr>";
  h += "<tr><td>objects split into several clusters</td><td>" + std::to_string(r.split) + "</td><td>" +
       pct(r.split, r.objects_in_view) + " of objects</td></tr>";
  h += "<tr><td>objects merged with another</td><td>" + std::to_string(r.merged) + "</td><td>" +
       pct(r.merged, r.objects_in_view) + " of objects</td></tr>";
  h += "<tr><td>clusters of floor, wall or no object</td><td>" + std::to_string(r.false_clusters) + "</td><td>" +
       pct(r.false_clusters, r.clusters) + " of clusters</td></tr>";
  h += "<tr><td>clusters matching no object</td><td>" + std::to_string(r.unmatched_clusters) + "</td><td>" +
       pct(r.unmatched_clusters, r.clusters) + " of clusters</td></tr></table>";
  h += "<h2>Time per frame</h2><p>" + fmt("%.0f", r.mean_points) + " pixels per frame on average; mean " +
       fmt("%.2f ms", kMs * r.mean_seconds) + ", median " + fmt("%.2f ms", kMs * r.median_seconds) + ", largest " +
       fmt("%.2f ms", kMs * r.max_seconds) + ", each frame on one core.</p><table><tr><th>stage</th><th>mean</th></tr>";
  for (int s = 0; s < static_cast<int>(SceneStage::Count); ++s)
    h += "<tr><td>" + std::string(to_string(static_cast<SceneStage>(s))) + "</td><td>" +
         fmt("%.3f ms", kMs * r.mean_stage_seconds[static_cast<std::size_t>(s)]) + "</td></tr>";
  h += "</table><h2>Frames: predicted (left) and ground truth (right)</h2>";
  for (const ScenePicture& p : r.pictures)
    h += "<p>" + escape(p.frame) + "</p><img alt=\"predicted\" src=\"data:image/png;base64," + base64(p.predicted_png) +
         "\"><img alt=\"ground truth\" src=\"data:image/png;base64," + base64(p.truth_png) + "\">";
  return h + "</body></html>\n";
}

}  // namespace ironbag::eval
