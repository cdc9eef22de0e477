#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/ops.h"
#include "models/model_fixtures.h"
#include "models/rag6d_model.h"
#include "test_data.h"
#include "train/colour_fixtures.h"
#include "train/knowledge_base_builder.h"

using namespace rag6d;
using test::coloured_cube;
using test::colour_vit;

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
  const KnowledgeBase kb = build_knowledge_base(cube, 5, *vit, "test-encoder", config, renderer, options);
  REQUIRE(kb.size() == 300);
  CHECK(kb.views_seen_min >= 1);  // a convex object: every point is seen
  CHECK(kb.encoder == "test-encoder");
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
