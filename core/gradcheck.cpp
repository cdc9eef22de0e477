#include "core/gradcheck.h"

#include <cmath>
#include <sstream>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"

namespace rag6d {

namespace {
constexpr double kSentinel = 7.0;

double dot(const Tensor& a, const Tensor& r) {
  const std::vector<double> x = a.to_doubles(), y = r.to_doubles();
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i) s += x[i] * y[i];
  return s;
}
}  // namespace

GradcheckResult gradcheck(const GradcheckFn& f, const std::vector<Tensor>& inputs, const GradcheckOptions& options) {
  std::vector<Tensor> x;
  for (const Tensor& in : inputs) {
    Tensor d = in.detach().to(DType::F64).clone();
    if (in.requires_grad()) {
      d.requires_grad_();
      d.set_grad(full(d.shape(), kSentinel, DType::F64));
    }
    x.push_back(d);
  }
  const Tensor out = f(x);
  Generator gen(options.seed);
  const Tensor r = randn(out.shape(), gen, DType::F64);
  GradcheckResult result;
  if (!out.requires_grad()) {
    result.ok = false;
    result.message = "the output does not require grad";
    return result;
  }
  sum(mul(out, r)).backward();

  NoGradGuard no_grad;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!inputs[i].requires_grad()) continue;
    const Tensor g = x[i].grad();
    if (!g.defined() || g.shape() != x[i].shape()) {
      result.ok = false;
      result.message = "input " + std::to_string(i) + ": no gradient of its shape";
      return result;
    }
    const std::vector<double> analytic = g.to_doubles();
    double* p = x[i].data<double>();  // x[i] is a contiguous clone
    for (int64_t j = 0; j < x[i].numel(); ++j) {
      const double orig = p[j];
      p[j] = orig + options.eps;
      const double plus = dot(f(x), r);
      p[j] = orig - options.eps;
      const double minus = dot(f(x), r);
      p[j] = orig;
      const double numeric = (plus - minus) / (2 * options.eps);
      const double a = analytic[j] - kSentinel;
      const double err = std::abs(a - numeric);
      result.max_abs_error = std::max(result.max_abs_error, err);
      if (result.ok && err > options.atol + options.rtol * std::abs(numeric)) {
        std::ostringstream msg;
        msg.precision(10);
        msg << "input " << i << " " << shape_str(x[i].shape()) << " element " << j << ": analytic " << a
            << " vs numeric " << numeric;
        result.ok = false;
        result.message = msg.str();
      }
    }
  }
  return result;
}

}  // namespace rag6d
