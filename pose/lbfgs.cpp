#include "pose/lbfgs.h"

#include <cmath>
#include <deque>

namespace rag6d {
namespace {

struct CurvaturePair {
  Eigen::VectorXd s, y;
  double rho;
};

// The two-loop recursion: -H g with H the L-BFGS inverse-Hessian estimate.
Eigen::VectorXd descent_direction(const Eigen::VectorXd& g, const std::deque<CurvaturePair>& history) {
  Eigen::VectorXd q = g;
  std::vector<double> alpha(history.size());
  for (size_t i = history.size(); i-- > 0;) {
    alpha[i] = history[i].rho * history[i].s.dot(q);
    q -= alpha[i] * history[i].y;
  }
  const CurvaturePair& last = history.back();
  q *= last.s.dot(last.y) / last.y.squaredNorm();
  for (size_t i = 0; i < history.size(); ++i) q += (alpha[i] - history[i].rho * history[i].y.dot(q)) * history[i].s;
  return -q;
}

}  // namespace

LbfgsResult minimise_lbfgs(const SmoothObjective& f, const Eigen::VectorXd& x0, const LbfgsConfig& config) {
  constexpr double kArmijo = 1e-4;
  constexpr int kMaxHalvings = 40;
  LbfgsResult r;
  r.x = x0;
  Eigen::VectorXd g(x0.size()), g_new(x0.size());
  r.value = f(r.x, g);
  r.evaluations = 1;
  std::deque<CurvaturePair> history;
  for (r.iterations = 0; r.iterations < config.max_iterations; ++r.iterations) {
    if (g.lpNorm<Eigen::Infinity>() < config.gradient_tolerance) {
      r.stop_reason = "gradient";
      return r;
    }
    Eigen::VectorXd d =
        history.empty() ? Eigen::VectorXd(-g * (config.first_step / g.norm())) : descent_direction(g, history);
    if (g.dot(d) >= 0) {  // not a descent direction: forget the curvature model
      history.clear();
      d = -g * (config.first_step / g.norm());
    }
    double step = 1, value = 0;
    int halvings = 0;
    for (; halvings < kMaxHalvings; ++halvings, step *= 0.5) {
      value = f(r.x + step * d, g_new);
      ++r.evaluations;
      if (value <= r.value + kArmijo * step * g.dot(d)) break;
    }
    if (halvings == kMaxHalvings) {
      r.stop_reason = "line search";
      return r;
    }
    const Eigen::VectorXd s = step * d, y = g_new - g;
    if (s.dot(y) > 1e-12 * s.norm() * y.norm()) {
      history.push_back({s, y, 1.0 / s.dot(y)});
      if (int(history.size()) > config.history) history.pop_front();
    }
    const double improvement = r.value - value;
    r.x += s;
    r.value = value;
    g = g_new;
    if (improvement <= config.value_tolerance * std::max(1.0, std::abs(value))) {
      ++r.iterations;
      r.stop_reason = "value";
      return r;
    }
  }
  r.stop_reason = "iterations";
  return r;
}

}  // namespace rag6d
