#pragma once
// Limited-memory BFGS minimisation with a backtracking (Armijo) line search, for the small smooth
// problems of pose refinement (6 parameters). The objective returns f(x) and fills its gradient.
#include <Eigen/Core>
#include <functional>
#include <string>

namespace rag6d {

struct LbfgsConfig {
  int max_iterations = 100;
  int history = 8;                   // (s, y) pairs kept
  double gradient_tolerance = 1e-6;  // stop when max |g_i| falls below
  double value_tolerance = 1e-10;    // stop when f improves by less than this (relative)
  double first_step = 1.0;           // length of the first step along -g (units of x)
};

struct LbfgsResult {
  Eigen::VectorXd x;
  double value = 0;
  int iterations = 0, evaluations = 0;
  std::string stop_reason;  // "gradient", "value", "line search" or "iterations"
};

using SmoothObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& gradient)>;

LbfgsResult minimise_lbfgs(const SmoothObjective& f, const Eigen::VectorXd& x0, const LbfgsConfig& config = {});

}  // namespace rag6d
