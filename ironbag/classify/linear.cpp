#include "ironbag/classify/linear.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <string>

#include "ironbag/core/error.hpp"

namespace ironbag {

namespace {

/// L-BFGS memory (pairs of steps and gradient changes kept).
constexpr std::size_t kMemory = 10;
/// Armijo constant and step shrink of the backtracking line search.
constexpr double kArmijo = 1e-4, kShrink = 0.5;
constexpr int kMaxLineSteps = 40;

// The objective of linear.hpp and its gradient, parameters packed as [W row-major | b].
class Objective {
 public:
  // `weights`: one per sample, or empty for 1 each; the loss is their weighted mean.
  Objective(const Eigen::MatrixXd& x, const std::vector<int>& labels, const std::vector<double>& weights,
            int classes, double l2)
      : x_(x), labels_(labels), weights_(weights), classes_(classes), l2_(l2),
        total_weight_(weights.empty() ? static_cast<double>(x.rows())
                                      : std::accumulate(weights.begin(), weights.end(), 0.0)) {}
  Eigen::Index size() const { return classes_ * (x_.cols() + 1); }

  double operator()(const Eigen::VectorXd& theta, Eigen::VectorXd& gradient) const {
    const Eigen::Index f = x_.cols(), n = x_.rows();
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> w(theta.data(),
                                                                                                      classes_, f);
    const Eigen::Map<const Eigen::VectorXd> b(theta.data() + classes_ * f, classes_);
    Eigen::MatrixXd z = x_ * w.transpose();  // n x classes
    z.rowwise() += b.transpose();
    double loss = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {  // z becomes the weight times (softmax - one-hot)
      const double top = z.row(i).maxCoeff();
      double sum = 0.0;
      for (int c = 0; c < classes_; ++c) sum += std::exp(z(i, c) - top);
      const int y = labels_[static_cast<std::size_t>(i)];
      const double wi = weights_.empty() ? 1.0 : weights_[static_cast<std::size_t>(i)];
      loss += wi * (std::log(sum) + top - z(i, y));
      for (int c = 0; c < classes_; ++c) z(i, c) = wi * std::exp(z(i, c) - top) / sum;
      z(i, y) -= wi;
    }
    const double inv_n = 1.0 / total_weight_;
    gradient.resize(size());
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> gw(gradient.data(), classes_, f);
    gw = inv_n * (z.transpose() * x_) + l2_ * w;
    Eigen::Map<Eigen::VectorXd>(gradient.data() + classes_ * f, classes_) = inv_n * z.colwise().sum().transpose();
    return loss * inv_n + 0.5 * l2_ * w.squaredNorm();
  }

 private:
  const Eigen::MatrixXd& x_;
  const std::vector<int>& labels_;
  const std::vector<double>& weights_;
  int classes_;
  double l2_;
  double total_weight_;
};

// L-BFGS two-loop recursion: the search direction -H g from the kept pairs.
Eigen::VectorXd lbfgs_direction(const Eigen::VectorXd& g, const std::deque<Eigen::VectorXd>& s,
                                const std::deque<Eigen::VectorXd>& y) {
  Eigen::VectorXd q = g;
  std::vector<double> alpha(s.size());
  for (std::size_t k = s.size(); k-- > 0;) {
    alpha[k] = s[k].dot(q) / y[k].dot(s[k]);
    q -= alpha[k] * y[k];
  }
  if (!s.empty()) q *= s.back().dot(y.back()) / y.back().squaredNorm();
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double beta = y[k].dot(q) / y[k].dot(s[k]);
    q += (alpha[k] - beta) * s[k];
  }
  return -q;
}

}  // namespace

FeatureScaler fit_feature_scaler(const RowMatrixf& samples) {
  if (samples.rows() < 1) throw InputError("fit_feature_scaler needs at least one sample");
  const Eigen::MatrixXd x = samples.cast<double>();
  const Eigen::VectorXd mean = x.colwise().mean().transpose();
  FeatureScaler s;
  s.mean = mean.cast<float>();
  s.scale.resize(samples.cols());
  for (Eigen::Index j = 0; j < samples.cols(); ++j) {
    const double sd = std::sqrt((x.col(j).array() - mean(j)).square().mean());
    s.scale(j) = sd > 1e-12 ? static_cast<float>(1.0 / sd) : 1.0f;
  }
  return s;
}

void apply_feature_scaler(const FeatureScaler& scaler, RowMatrixf& samples) {
  if (samples.cols() != scaler.size()) throw InputError("feature scaler: wrong number of features");
  for (Eigen::Index i = 0; i < samples.rows(); ++i)
    samples.row(i) = (samples.row(i) - scaler.mean.transpose()).cwiseProduct(scaler.scale.transpose());
}

LinearModel fit_logistic(const RowMatrixf& samples, const std::vector<int>& labels, int classes,
                         const ClassifierConfig& config, LinearFitReport* report,
                         const std::vector<double>& weights) {
  if (static_cast<Eigen::Index>(labels.size()) != samples.rows() || samples.rows() < 1 || classes < 1)
    throw InputError("fit_logistic: " + std::to_string(labels.size()) + " labels for " +
                     std::to_string(samples.rows()) + " samples of " + std::to_string(classes) + " classes");
  for (const int y : labels)
    if (y < 0 || y >= classes) throw InputError("fit_logistic: label " + std::to_string(y) + " is not a class");
  if (!weights.empty()) {
    if (weights.size() != labels.size())
      throw InputError("fit_logistic: " + std::to_string(weights.size()) + " weights for " +
                       std::to_string(labels.size()) + " samples");
    for (const double w : weights)
      if (!(w >= 0.0) || !std::isfinite(w)) throw InputError("fit_logistic: a sample weight is negative or not finite");
    if (!(std::accumulate(weights.begin(), weights.end(), 0.0) > 0.0))
      throw InputError("fit_logistic: the sample weights sum to 0");
  }
  const Eigen::MatrixXd x = samples.cast<double>();
  const Objective objective(x, labels, weights, classes, config.l2);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(objective.size()), g, g_new, theta_new;
  double f = objective(theta, g);
  const double g0 = std::max(g.lpNorm<Eigen::Infinity>(), 1e-300);
  std::deque<Eigen::VectorXd> s_hist, y_hist;
  LinearFitReport r;
  for (r.iterations = 0; r.iterations < config.max_iterations; ++r.iterations) {
    if (g.lpNorm<Eigen::Infinity>() <= config.tolerance * g0) {
      r.converged = true;
      break;
    }
    Eigen::VectorXd d = lbfgs_direction(g, s_hist, y_hist);
    double slope = g.dot(d);
    if (!(slope < 0.0)) {  // not a descent direction: restart from the gradient
      s_hist.clear(), y_hist.clear();
      d = -g;
      slope = -g.squaredNorm();
    }
    double step = s_hist.empty() ? std::min(1.0, 1.0 / std::max(g.norm(), 1e-300)) : 1.0;
    double f_new = 0.0;
    int line = 0;
    for (; line < kMaxLineSteps; ++line, step *= kShrink) {
      theta_new = theta + step * d;
      f_new = objective(theta_new, g_new);
      if (f_new <= f + kArmijo * step * slope) break;
    }
    if (line == kMaxLineSteps) {  // no decrease left at double precision
      r.converged = true;
      break;
    }
    Eigen::VectorXd s = theta_new - theta, yk = g_new - g;
    if (s.dot(yk) > 1e-12 * s.norm() * yk.norm()) {
      s_hist.push_back(std::move(s)), y_hist.push_back(std::move(yk));
      if (s_hist.size() > kMemory) s_hist.pop_front(), y_hist.pop_front();
    }
    theta.swap(theta_new), g.swap(g_new);
    f = f_new;
  }
  r.loss = f;
  if (report) *report = r;
  LinearModel m;
  const Eigen::Index nf = samples.cols();
  m.weights = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(theta.data(),
                                                                                                        classes, nf)
                  .cast<float>();
  m.bias = Eigen::Map<const Eigen::VectorXd>(theta.data() + classes * nf, classes).cast<float>();
  return m;
}

int linear_predict(const LinearModel& model, const Eigen::Ref<const VectorXf>& features,
                   std::vector<double>& probabilities) {
  const int classes = model.classes();
  probabilities.resize(static_cast<std::size_t>(classes));
  double top = -INFINITY;
  for (int c = 0; c < classes; ++c) {
    double z = model.bias(c);
    for (Eigen::Index j = 0; j < features.size(); ++j)
      z += static_cast<double>(model.weights(c, j)) * static_cast<double>(features(j));
    probabilities[static_cast<std::size_t>(c)] = z;
    top = std::max(top, z);
  }
  double sum = 0.0;
  for (double& p : probabilities) sum += (p = std::exp(p - top));
  int best = 0;
  for (int c = 0; c < classes; ++c) {
    probabilities[static_cast<std::size_t>(c)] /= sum;
    if (probabilities[static_cast<std::size_t>(c)] > probabilities[static_cast<std::size_t>(best)]) best = c;
  }
  return best;
}

}  // namespace ironbag
