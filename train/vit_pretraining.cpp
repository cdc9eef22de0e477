#include "train/vit_pretraining.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "core/ops.h"
#include "nn/optim.h"
#include "nn/state_dict.h"
#include "train/checkpoint.h"
#include "train/training_batch.h"

namespace rag6d {

namespace {

constexpr double kExcluded = -1e4;  // a logit that softmax turns into 0

// The options a resumed run must share with the checkpoint: all but the step count.
std::string resume_signature(const VitPretrainingOptions& options) {
  nlohmann::json j = options;
  j.erase("steps");
  return j.dump();
}

// Unit-length rows.
Tensor normalize_rows(const Tensor& x) { return x / sqrt(sum(x * x, {1}, true) + 1e-12); }

// Renders one step's pairs from the generator of (seed, step).
std::vector<ViewPair> step_pairs(ObjectViewRenderer& views, const VitPretrainingOptions& o, int64_t step) {
  Generator rng(derive_seed(o.seed, {static_cast<uint64_t>(step)}));
  std::vector<ViewPair> pairs(o.pairs);
  for (ViewPair& pair : pairs) {
    const int object = static_cast<int>(rng.randint(0, views.objects()));
    pair.a = views.render(object, rng);
    pair.b = views.render(object, rng);
    pair.matches = match_pixels(pair.a, pair.b, o.pixels_per_pair, o.match_distance, rng);
  }
  return pairs;
}

}  // namespace

std::vector<PixelMatch> match_pixels(const ObjectView& a, const ObjectView& b, int count, double max_distance,
                                     Generator& rng) {
  std::vector<cv::Point> in_a, in_b;
  cv::findNonZero(a.mask, in_a);
  cv::findNonZero(b.mask, in_b);
  for (size_t i = in_a.size(); i > 1; --i)  // Fisher-Yates with our generator
    std::swap(in_a[i - 1], in_a[rng.randint(0, static_cast<int64_t>(i))]);
  const double limit = max_distance * max_distance;
  std::vector<PixelMatch> matches;
  for (const cv::Point& pa : in_a) {
    if (static_cast<int>(matches.size()) >= count) break;
    const cv::Vec3f x = a.coords.at<cv::Vec3f>(pa);
    double best = std::numeric_limits<double>::max();
    cv::Point best_b;
    for (const cv::Point& pb : in_b) {
      const cv::Vec3f d = b.coords.at<cv::Vec3f>(pb) - x;
      const double d2 = d.dot(d);
      if (d2 < best) {
        best = d2;
        best_b = pb;
      }
    }
    if (best <= limit) matches.push_back({pa, best_b, x});
  }
  return matches;
}

Tensor dense_contrastive_loss(nn::VisionTransformer& vit, const std::vector<ViewPair>& pairs,
                              const VitPretrainingOptions& o) {
  std::vector<cv::Mat> images;
  for (const ViewPair& pair : pairs) {
    images.push_back(pair.a.rgb);
    images.push_back(pair.b.rgb);
  }
  const int64_t S = images.front().rows, P = S / vit.options.patch, D = vit.options.embed_dim;
  const int64_t n_images = static_cast<int64_t>(images.size());
  // (2B, P*P, D) tokens -> (2B, D, P, P) -> upsampled (2B, D, S, S) -> one row per pixel.
  const Tensor tokens = vit.forward(image_tensor(images, o.input_normalization)).patch_tokens;  // as pixel_features
  const Tensor grid = tokens.permute({0, 2, 1}).reshape({n_images, D, P, P});
  const Tensor rows = interpolate_bilinear(grid, static_cast<int>(S), static_cast<int>(S), false)
                          .permute({0, 2, 3, 1})
                          .reshape({n_images * S * S, D});
  std::vector<int64_t> index_a, index_b, object;
  std::vector<cv::Vec3f> point;
  for (size_t p = 0; p < pairs.size(); ++p)
    for (const PixelMatch& m : pairs[p].matches) {
      index_a.push_back((2 * static_cast<int64_t>(p) * S + m.a.y) * S + m.a.x);
      index_b.push_back(((2 * static_cast<int64_t>(p) + 1) * S + m.b.y) * S + m.b.x);
      object.push_back(pairs[p].a.object);
      point.push_back(m.point);
    }
  const int64_t M = static_cast<int64_t>(index_a.size());
  if (M < 2) throw std::runtime_error("dense_contrastive_loss: fewer than 2 matched pixels in the step's views");
  // Same-object pixels near each other on the surface are neither positives nor negatives.
  const double exclusion = o.negative_exclusion * o.negative_exclusion;
  std::vector<float> excluded(static_cast<size_t>(M * M), 0.0f);
  for (int64_t i = 0; i < M; ++i)
    for (int64_t j = 0; j < M; ++j) {
      const cv::Vec3f d = point[i] - point[j];
      if (i != j && object[i] == object[j] && d.dot(d) < exclusion) excluded[i * M + j] = kExcluded;
    }
  const Tensor mask = from_vector(excluded, {M, M});  // symmetric: serves both directions
  const Tensor fa = normalize_rows(index_select(rows, 0, index_a));
  const Tensor fb = normalize_rows(index_select(rows, 0, index_b));
  const Tensor logits = matmul(fa, fb.transpose(0, 1)) * (1.0 / o.temperature) + mask;
  std::vector<int64_t> target(M);
  std::iota(target.begin(), target.end(), 0);
  return (cross_entropy(logits, target) + cross_entropy(logits.transpose(0, 1).contiguous(), target)) * 0.5;
}

VitPretrainingReport pretrain_vit(nn::VisionTransformer& vit, ObjectViewRenderer& views, const VitPretrainingOptions& o,
                                  const VitPretrainingFiles& files, bool resume, double max_seconds,
                                  const std::function<void(int64_t, double)>& progress) {
  vit.train();
  vit.set_requires_grad(true);
  std::vector<Tensor> params;
  for (const Tensor& p : vit.parameters())
    if (p.requires_grad()) params.push_back(p);
  nn::Adam adam({nn::ParamGroup{params, o.lr}});
  VitPretrainingReport report;
  if (resume) {
    const CheckpointInfo info = load_checkpoint(files.checkpoint, vit, &adam);
    if (info.config_json != resume_signature(o))
      throw std::runtime_error(files.checkpoint + ": was trained with other pretraining options (" + info.config_json +
                               "); resume with the same ones or start afresh");
    report.first_step = info.step;
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  double loss_sum = 0;
  int64_t loss_count = 0, step = report.first_step;
  auto save = [&] {
    report.loss = loss_count ? loss_sum / loss_count : report.loss;
    CheckpointInfo info;
    info.step = step;
    info.config_json = resume_signature(o);
    info.loss = report.loss;
    save_checkpoint(files.checkpoint, vit, &adam, info);
    nn::save_state_dict(vit, files.weights);
    loss_sum = 0;
    loss_count = 0;
  };
  while (step < o.steps && !(max_seconds > 0 && elapsed() >= max_seconds)) {
    nn::apply_lr_schedule(adam, step, {o.warmup_steps, o.steps, 0});
    const Tensor loss = dense_contrastive_loss(vit, step_pairs(views, o, step), o);
    adam.zero_grad();
    loss.backward();
    if (o.max_grad_norm > 0) nn::clip_grad_norm(params, o.max_grad_norm);
    adam.step();
    loss_sum += loss.item();
    ++loss_count;
    ++step;
    if (progress) progress(step, loss.item());
    if (step % o.checkpoint_every == 0) save();
  }
  if (loss_count || step == report.first_step) save();
  report.last_step = step;
  report.finished = step >= o.steps;
  vit.eval();
  vit.freeze();
  return report;
}

}  // namespace rag6d
