#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/ops.h"
#include "models/model_fixtures.h"
#include "models/rag6d_model.h"
#include "test_data.h"
#include "train/colour_fixtures.h"
#include "train/input_normalization.h"
#include "render/mesh_geometry.h"
#include "train/knowledge_base_builder.h"
#include "train/network_knowledge_base.h"
#include "train/pixel_features.h"
#include "train/training_batch.h"

using namespace rag6d;
using test::colour_vit;
using test::coloured_cube;

TEST_CASE("a knowledge base gives each cube point the feature of its own face") {
  const Mesh cube = coloured_cube();
  auto vit = colour_vit(4);  // a fine patch grid, so patches inside a face are pure
  KbConfig config;
  config.points = 300;
  config.view_level = 1;
  config.render_size = 128;
  KnowledgeBaseBuildOptions options;
  options.shaded = false;
  Renderer renderer;
  const KnowledgeBase kb = build_knowledge_base(cube, 5, *vit, "test-encoder", "imagenet", config, renderer, options);
  REQUIRE(kb.size() == 300);
  CHECK(kb.views_seen_min >= 1);  // a convex object: every point is seen
  CHECK(kb.encoder == "test-encoder");
  CHECK(kb.input_normalization == "imagenet");
  CHECK(kb.radius == Approx(30 * std::sqrt(3.0)).epsilon(1e-3));

  const auto points = kb.points.to_floats(), colors = kb.colors.to_floats(), features = kb.features.to_floats();
  int checked = 0;
  for (int64_t i = 0; i < kb.size(); ++i) {
    // Points well inside a face (|other coordinates| < 0.7 of the half side) see only that face.
    Eigen::Vector3f p(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    p *= static_cast<float>(kb.radius) / 30.0f;  // back to the cube's [-1, 1] units
    int axis;
    p.cwiseAbs().maxCoeff(&axis);
    if (p.cwiseAbs()[(axis + 1) % 3] > 0.7f || p.cwiseAbs()[(axis + 2) % 3] > 0.7f) continue;
    const Tensor colour = from_vector({colors[3 * i], colors[3 * i + 1], colors[3 * i + 2]}, {1, 3, 1, 1});
    const Tensor expected = layer_norm(normalize_imagenet(colour).reshape({1, 3}), Tensor(), Tensor(), 1e-6);
    // Views at grazing angles blend in a little of the neighbouring faces; another face's feature
    // would be off by 1.3 or more in some channel.
    for (int d = 0; d < 3; ++d) CHECK(features[3 * i + d] == Approx(expected.at({0, d})).margin(0.08));
    ++checked;
  }
  CHECK(checked > 60);
}

namespace {
double max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(double(a[i]) - b[i]));
  return m;
}
}  // namespace

TEST_CASE("the knowledge base's renders reach the ViT under the run's input normalisation") {
  auto vit = colour_vit(4);
  KbConfig config;
  config.points = 200;
  config.view_level = 1;
  config.render_size = 64;
  KnowledgeBaseBuildOptions options;
  options.shaded = false;
  Renderer renderer;
  // The same cube seen by a dimmer, tinted camera: a gain per channel (the background stays black).
  const Eigen::Vector3f gain(0.5f, 0.7f, 0.9f);
  std::array<Eigen::Vector3f, 6> dim_colours = {
      Eigen::Vector3f(1, 0, 0), {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};
  for (Eigen::Vector3f& c : dim_colours) c = c.cwiseProduct(gain);
  auto build = [&](const Mesh& mesh, const std::string& normalization) {
    return build_knowledge_base(mesh, 1, *vit, "colour", normalization, config, renderer, options);
  };
  const KnowledgeBase crop = build(coloured_cube(), "per_crop"), imagenet = build(coloured_cube(), "imagenet");
  const KnowledgeBase dim_crop = build(coloured_cube(dim_colours), "per_crop"),
                      dim_imagenet = build(coloured_cube(dim_colours), "imagenet");
  CHECK(crop.input_normalization == "per_crop");
  CHECK(crop.points.to_floats() == imagenet.points.to_floats());  // the same points, other features
  CHECK(max_difference(crop.features.to_floats(), imagenet.features.to_floats()) > 0.5);
  // per_crop undoes the gain (up to the renders' 8-bit rounding); ImageNet's fixed statistics do not.
  CHECK(max_difference(crop.features.to_floats(), dim_crop.features.to_floats()) < 0.05);
  CHECK(max_difference(imagenet.features.to_floats(), dim_imagenet.features.to_floats()) > 0.5);
}

TEST_CASE("pixel features are the upsampled patch tokens of the view normalised by hand") {
  auto vit = colour_vit(4);
  cv::Mat rgb(32, 32, CV_32FC3);
  cv::RNG(3).fill(rgb, cv::RNG::UNIFORM, 0.1, 0.9);
  const std::vector<cv::Point> pixels = {{0, 0}, {5, 17}, {31, 31}, {12, 3}};
  for (const std::string mode : {"imagenet", "per_crop"}) {
    Tensor planes = Tensor::empty({1, 3, 32, 32});
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) planes.data<float>()[(c * 32 + y) * 32 + x] = rgb.at<cv::Vec3f>(y, x)[c];
    const Tensor tokens = vit->forward(normalize_input(planes, mode)).patch_tokens.contiguous();
    std::vector<float> expected(pixels.size() * 3, 0.0f);
    for (size_t i = 0; i < pixels.size(); ++i)
      add_upsampled_feature(tokens.data<float>(), 8, 3, 32, pixels[i].x, pixels[i].y, &expected[i * 3]);
    CHECK(max_difference(pixel_features(*vit, rgb, pixels, mode), expected) < 1e-6);
  }
}

TEST_CASE("network KB features are the model's F_i, upsampled bilinearly, read at the points' pixels, averaged over views") {
  const Mesh cube = coloured_cube();
  test::ModelSections c = test::load_model_sections("tiny.json");
  c.kb.features = "network";
  c.kb.points = 50;
  const SurfaceSamples dense = sample_surface(cube, 2000, 1);
  std::vector<Eigen::Vector3f> points;
  for (int j : farthest_point_subsample(dense.points, c.kb.points)) points.push_back(dense.points[j]);
  Renderer renderer;
  const int S = c.model.crop;
  const KnowledgeBaseViews views = render_knowledge_base_views(cube, points, S, 0, renderer);
  REQUIRE(views.images.size() == 12);
  CHECK(views.views_seen_min >= 1);
  const std::map<int, KnowledgeBase> kbs{{1, random_knowledge_base(1, c.kb.points, c.model.vit.embed_dim, 1)}};
  Rag6dModel model(c.model, c.kb, kbs, "");
  model.train();
  const Tensor features = network_knowledge_features(model, views, "per_crop");
  CHECK(model.is_training());  // restored after the eval-mode forward
  const int64_t C = model.image_feature_width();
  REQUIRE(features.shape() == Shape{c.kb.points, C});

  // The reference: one view at a time in eval mode, the whole map upsampled by the engine's op.
  model.eval();
  std::vector<double> sum(static_cast<size_t>(c.kb.points) * C, 0.0);
  std::vector<int> count(c.kb.points, 0);
  for (size_t v = 0; v < views.images.size(); ++v) {
    const Tensor up = interpolate_bilinear(model.image_features(image_tensor({views.images[v]}, "per_crop")), S, S, false);
    for (size_t k = 0; k < views.points[v].size(); ++k) {
      const int i = views.points[v][k];
      for (int64_t d = 0; d < C; ++d) sum[i * C + d] += up.at({0, d, views.pixels[v][k].y, views.pixels[v][k].x});
      ++count[i];
    }
  }
  const std::vector<float> got = features.to_floats();
  double worst = 0;
  for (int i = 0; i < c.kb.points; ++i)
    for (int64_t d = 0; d < C; ++d) worst = std::max(worst, std::abs(got[i * C + d] - sum[i * C + d] / count[i]));
  CHECK(worst < 1e-4);
  CHECK(max_difference(got, std::vector<float>(got.size(), 0.0f)) > 0.01);  // not all zero
}
