#include "ironbag/eval/report_html.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "ironbag/core/error.hpp"
#include "ironbag/eval/detail/html.hpp"

namespace ironbag::eval {
namespace {

// ---- layout (pixels) ---------------------------------------------------------------------
constexpr int kCell = 64;          ///< heat-map cell of the summed matrix
constexpr int kSmallCell = 18;     ///< heat-map cell of a per-round matrix
constexpr int kLabelWidth = 150;   ///< row labels left of a heat map ("container (14970)" fits)
constexpr int kHeaderHeight = 70;  ///< column labels above a heat map
constexpr int kBarHeight = 22;
constexpr int kBarWidth = 520;     ///< longest bar
constexpr int kChartWidth = 620, kChartHeight = 220, kChartMargin = 40;
constexpr int kExampleSize = 240;  ///< square drawing of one example scan
constexpr double kDotRadius = 2.2;
constexpr double kPercent = 100.0, kMs = 1e3;

/// Colours of predicted classes (cycled), of `unknown` and of a failed scan.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#393b79"};
constexpr const char* kUnknownColour = "#7f7f7f";
constexpr const char* kFailedColour = "#000000";

using detail::escape;
using detail::fmt;


std::string class_colour(int predicted) {
  if (predicted == kRejected) return kUnknownColour;
  if (predicted < 0) return kFailedColour;
  return kPalette[static_cast<std::size_t>(predicted) % std::size(kPalette)];
}

std::string pct(double fraction) { return std::isfinite(fraction) ? fmt("%.2f%%", kPercent * fraction) : "n/a"; }

/// White (0%) to dark blue (100%).
std::string heat(double percent) {
  const double t = std::clamp(percent / kPercent, 0.0, 1.0);
  const auto channel = [t](double from, double to) { return static_cast<int>(std::lround(from + (to - from) * t)); };
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", channel(255, 8), channel(255, 48), channel(255, 107));
  return buf;
}

void heat_map(std::ostringstream& o, const ConfusionMatrix& m, int cell, bool labelled) {
  const int left = labelled ? kLabelWidth : 0, top = labelled ? kHeaderHeight : 0;
  const int w = left + cell * static_cast<int>(m.columns()), h = top + cell * static_cast<int>(m.rows());
  const int right = labelled ? kHeaderHeight : 0;  // room for the last rotated column label
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w + right + 2 << "' height='" << h + 2 << "'>";
  for (std::size_t r = 0; r < m.rows(); ++r) {
    const int y = top + cell * static_cast<int>(r);
    if (labelled)
      o << "<text x='" << left - 6 << "' y='" << y + cell / 2 + 4 << "' text-anchor='end' font-size='13'>"
        << escape(m.row_names()[r]) << " (" << m.row_total(r) << ")</text>";
    for (std::size_t c = 0; c < m.columns(); ++c) {
      const int x = left + cell * static_cast<int>(c);
      const double p = m.row_percent(r, c);
      o << "<rect x='" << x << "' y='" << y << "' width='" << cell << "' height='" << cell << "' fill='" << heat(p)
        << "' stroke='#ccc'><title>" << escape(m.row_names()[r]) << " as " << escape(m.column_names()[c]) << ": "
        << fmt("%.2f%%", p) << " (" << m.count(r, c) << ")</title></rect>";
      if (!labelled) continue;
      const char* ink = p > kPercent / 2 ? "#fff" : "#000";
      o << "<text x='" << x + cell / 2 << "' y='" << y + cell / 2 << "' text-anchor='middle' font-size='13' fill='"
        << ink << "'>" << fmt("%.1f", p) << "</text><text x='" << x + cell / 2 << "' y='" << y + cell / 2 + 15
        << "' text-anchor='middle' font-size='10' fill='" << ink << "'>" << m.count(r, c) << "</text>";
    }
  }
  if (labelled)
    for (std::size_t c = 0; c < m.columns(); ++c) {
      const int x = left + cell * static_cast<int>(c) + cell / 2;
      o << "<text transform='translate(" << x << "," << top - 6 << ") rotate(-35)' font-size='13'>"
        << escape(m.column_names()[c]) << "</text>";
    }
  o << "</svg>";
}

void bars(std::ostringstream& o, const std::vector<std::string>& labels, const std::vector<double>& values,
          const std::string& unit, const char* format) {
  const double top = std::max(1e-12, *std::max_element(values.begin(), values.end()));
  const int h = kBarHeight * static_cast<int>(values.size());
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kLabelWidth + kBarWidth + 120 << "' height='" << h + 4 << "'>";
  for (std::size_t i = 0; i < values.size(); ++i) {
    const int y = kBarHeight * static_cast<int>(i);
    const double w = kBarWidth * values[i] / top;
    o << "<text x='" << kLabelWidth - 6 << "' y='" << y + kBarHeight - 7 << "' text-anchor='end' font-size='13'>"
      << escape(labels[i]) << "</text><rect x='" << kLabelWidth << "' y='" << y + 3 << "' width='" << fmt("%.1f", w)
      << "' height='" << kBarHeight - 6 << "' fill='" << kPalette[0] << "'/><text x='" << fmt("%.1f", kLabelWidth + w + 6)
      << "' y='" << y + kBarHeight - 7 << "' font-size='12'>" << fmt(format, values[i]) << " " << unit << "</text>";
  }
  o << "</svg>";
}

/// Mean accuracy (line) and per-class accuracy (dots) per round, 0-100%.
void accuracy_chart(std::ostringstream& o, const EvalResult& r) {
  const int n = static_cast<int>(r.rounds.size());
  const double plot_w = kChartWidth - 2 * kChartMargin, plot_h = kChartHeight - 2 * kChartMargin;
  auto x = [&](int i) { return kChartMargin + (n == 1 ? plot_w / 2 : plot_w * i / (n - 1)); };
  auto y = [&](double fraction) { return kChartMargin + plot_h * (1.0 - fraction); };
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kChartWidth << "' height='" << kChartHeight << "'>";
  for (int tick = 0; tick <= 4; ++tick) {
    const double f = tick / 4.0;
    o << "<line x1='" << kChartMargin << "' x2='" << kChartWidth - kChartMargin << "' y1='" << y(f) << "' y2='" << y(f)
      << "' stroke='#ddd'/><text x='" << kChartMargin - 4 << "' y='" << y(f) + 4
      << "' text-anchor='end' font-size='11'>" << static_cast<int>(kPercent * f) << "%</text>";
  }
  std::string line;
  for (int i = 0; i < n; ++i) {
    const ConfusionSummary& s = r.rounds[static_cast<std::size_t>(i)].summary;
    for (std::size_t c = 0; c < s.class_accuracy.size(); ++c)
      if (std::isfinite(s.class_accuracy[c]))
        o << "<circle cx='" << x(i) << "' cy='" << y(s.class_accuracy[c]) << "' r='3' fill='"
          << class_colour(static_cast<int>(c)) << "'><title>" << escape(r.known.classes[c]) << " round " << i + 1
          << ": " << pct(s.class_accuracy[c]) << "</title></circle>";
    if (std::isfinite(s.mean_accuracy)) line += fmt("%.1f", x(i)) + "," + fmt("%.1f", y(s.mean_accuracy)) + " ";
    o << "<text x='" << x(i) << "' y='" << kChartHeight - kChartMargin + 16 << "' text-anchor='middle' font-size='11'>"
      << i + 1 << "</text>";
  }
  o << "<polyline points='" << line << "' fill='none' stroke='#000' stroke-width='2'/></svg>";
}

/// Cell means projected on their two largest principal axes, fitted into a square.
void example_svg(std::ostringstream& o, const ExampleScan& e) {
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kExampleSize << "' height='" << kExampleSize
    << "' style='background:#fafafa;border:1px solid #ddd'>";
  if (e.cell_means.size() >= 2) {
    Eigen::MatrixXd p(static_cast<Eigen::Index>(e.cell_means.size()), 3);
    for (std::size_t i = 0; i < e.cell_means.size(); ++i)
      for (int k = 0; k < 3; ++k) p(static_cast<Eigen::Index>(i), k) = e.cell_means[i][static_cast<std::size_t>(k)];
    const Eigen::RowVector3d mean = p.colwise().mean();
    p.rowwise() -= mean;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p.transpose() * p);  // ascending eigenvalues
    const Eigen::MatrixXd q = p * eig.eigenvectors().rightCols<2>().rowwise().reverse();
    const double extent = std::max(1e-9, q.cwiseAbs().maxCoeff());
    const double scale = (kExampleSize / 2.0 - 2 * kDotRadius) / extent;
    const std::string colour = class_colour(e.predicted);
    for (Eigen::Index i = 0; i < q.rows(); ++i)
      o << "<circle cx='" << fmt("%.1f", kExampleSize / 2.0 + scale * q(i, 0)) << "' cy='"
        << fmt("%.1f", kExampleSize / 2.0 - scale * q(i, 1)) << "' r='" << kDotRadius << "' fill='" << colour << "'/>";
  }
  o << "</svg>";
}

std::string predicted_name(const EvalResult& r, int predicted) {
  if (predicted == kRejected) return "unknown";
  if (predicted < 0) return "failed";
  return r.known.classes[static_cast<std::size_t>(predicted)];
}

void header(std::ostringstream& o, const EvalResult& r) {
  o << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>ironbag evaluation</title><style>"
       "body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f0f0f0}"
       ".ex{display:inline-block;margin:6px;vertical-align:top;font-size:12px;width:"
    << kExampleSize << "px}.right{color:#2ca02c}.wrong{color:#d62728}.round{display:inline-block;margin:6px;"
    "font-size:12px}</style></head><body>";
  o << "<h1>ironbag evaluation</h1><p>Protocol <b>" << to_string(r.options.protocol) << "</b>, " << r.rounds.size()
    << " round(s), train fraction " << r.options.train_fraction << ", seed " << r.options.seed
    << ", outlier rejection <b>" << (r.rejection ? "on" : "off") << "</b>. Data: " << escape(r.known.root);
  if (r.rejection) o << " (unknown: " << escape(r.unknown.root) << ")";
  o << ". Machine: " << escape(r.machine.cpu_model) << ", " << r.machine.threads_used << " thread(s) used; "
    << "stage timing on one thread. Total " << fmt("%.1f", r.seconds_total) << " s.</p>";
  o << "<table><tr><th>mean accuracy</th><th>overall accuracy</th>";
  if (r.rejection) o << "<th>unknowns rejected</th><th>knowns rejected</th>";
  o << "<th>classifications</th><th>failed (no descriptor)</th></tr><tr><td>" << pct(r.summary.mean_accuracy)
    << "</td><td>" << pct(r.summary.overall_accuracy) << "</td>";
  if (r.rejection) o << "<td>" << pct(r.summary.unknown_rejection) << "</td><td>" << pct(r.summary.known_rejection) << "</td>";
  o << "<td>" << r.confusion.total() << "</td><td>" << r.summary.failed << "</td></tr></table>";
  if (!r.background_data.root.empty()) {  // docs/method.md §10
    o << "<p>Trained with a background of things of no class (" << escape(r.background_data.root)
      << "), its objects split every round.";
    if (r.rejection)
      o << " Its held-out objects' scans refused: <b>" << pct(r.background_summary.unknown_refusal) << "</b> of "
        << r.background.total() << ".";
    o << "</p>";
  }
}

void timing_section(std::ostringstream& o, const EvalResult& r) {
  std::vector<std::string> labels;
  std::vector<double> ms;
  for (std::size_t s = 0; s < kStages; ++s) labels.push_back(to_string(static_cast<Stage>(s))), ms.push_back(kMs * r.timing.mean_seconds[s]);
  labels.push_back("total"), ms.push_back(kMs * r.timing.mean_total_seconds);
  o << "<h2>Classification time per stage</h2><p>Mean over " << r.timing.samples
    << " classifications, one thread, loading excluded.</p>";
  bars(o, labels, ms, "ms", "%.3f");
  const char* stages[] = {"descriptors", "whitening", "k-means", "signatures", "classifier", "outliers", "total"};
  std::vector<double> train(std::size(stages), 0.0);
  for (const RoundResult& round : r.rounds) {
    const TrainReport& t = round.training;
    const double v[] = {t.seconds_descriptors, t.seconds_whitening, t.seconds_kmeans, t.seconds_signatures,
                        t.seconds_classifier, t.seconds_outliers, t.seconds_total};
    for (std::size_t i = 0; i < train.size(); ++i) train[i] += v[i] / static_cast<double>(r.rounds.size());
  }
  o << "<h2>Training time per stage</h2><p>Mean wall time per round (" << r.machine.threads_used
    << " thread(s)).</p>";
  bars(o, {std::begin(stages), std::end(stages)}, train, "s", "%.2f");
}

void examples_section(std::ostringstream& o, const EvalResult& r) {
  o << "<h2>Example scans (round 1)</h2><p>NDT cell means on their two main axes, coloured by predicted class:";
  for (std::size_t c = 0; c < r.known.classes.size(); ++c)
    o << " <span style='color:" << class_colour(static_cast<int>(c)) << "'>&#9679; " << escape(r.known.classes[c]) << "</span>";
  if (r.rejection) o << " <span style='color:" << kUnknownColour << "'>&#9679; unknown</span>";
  o << "</p>";
  const std::size_t known = r.known.classes.size();
  for (const ExampleScan& e : r.examples) {
    const auto row = static_cast<std::size_t>(e.true_row);
    const std::string truth = row < known ? r.known.classes[row] : r.unknown.classes[row - known];
    const bool right = row < known ? e.predicted == e.true_row : e.predicted == kRejected;
    o << "<div class='ex'>";
    example_svg(o, e);
    o << "<br><span class='" << (right ? "right'>right" : "wrong'>wrong") << "</span>: " << escape(truth) << " &rarr; "
      << escape(predicted_name(r, e.predicted)) << " (" << e.cell_means.size() << " cells)<br><small>"
      << escape(e.path) << "</small></div>";
  }
}

void rejection_section(std::ostringstream& o, const EvalResult& r) {
  if (r.rejection_curve.empty()) return;
  const std::string name = rejection_parameter_name(r.config);
  o << "<h2>Rejection at other values of " << name << "</h2><p>The same classifications, each rejected when "
    << (r.config.uses_neighbour_rejection()
            ? "its neighbour distance exceeds the threshold that accepts this share of the held-out training "
              "objects' scans (the threshold shown is the mean over the rounds)"
            : "its d&sup2; exceeds the chi-squared quantile at p")
    << " (bold: the config's " << name << ", the table above).</p><table><tr><th>" << name
    << "</th><th>threshold</th><th>known mean accuracy</th><th>knowns rejected</th><th>unknowns rejected</th></tr>";
  for (const RejectionPoint& point : r.rejection_curve) {
    const bool own = point.p == rejection_parameter(r.config);
    o << "<tr" << (own ? " style='font-weight:bold'" : "") << "><td>" << fmt("%.10g", point.p) << "</td><td>"
      << fmt("%.4g", point.threshold) << "</td><td>" << pct(point.summary.mean_accuracy) << "</td><td>"
      << pct(point.summary.known_rejection) << "</td><td>" << pct(point.summary.unknown_rejection) << "</td></tr>";
  }
  o << "</table>";
}

}  // namespace

std::string report_html(const EvalResult& r) {
  std::ostringstream o;
  header(o, r);
  o << "<h2>Confusion matrix, all rounds (row %, count)</h2>";
  heat_map(o, r.confusion, kCell, true);
  o << "<h2>Accuracy per round</h2><p>Line: mean accuracy; dots: per-class accuracy (colour = class).</p>";
  accuracy_chart(o, r);
  o << "<h2>Confusion matrix per round</h2>";
  for (const RoundResult& round : r.rounds) {
    o << "<div class='round'>";
    heat_map(o, round.confusion, kSmallCell, false);
    o << "<br>round " << round.round + 1 << ": " << pct(round.summary.mean_accuracy) << "</div>";
  }
  rejection_section(o, r);
  timing_section(o, r);
  examples_section(o, r);
  o << "</body></html>\n";
  return o.str();
}

void write_report_html(const EvalResult& result, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open for writing");
  out << report_html(result);
  if (!out) throw IoError(path, "write failed");
}

}  // namespace ironbag::eval
