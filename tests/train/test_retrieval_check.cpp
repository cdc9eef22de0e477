#include <catch2/catch.hpp>

#include "colour_fixtures.h"
#include "test_datasets.h"
#include "train/knowledge_base_builder.h"
#include "train/retrieval_check.h"

using namespace rag6d;

TEST_CASE("retrieval check: colour features find the right one of a red and a blue cube") {
  const Eigen::Vector3f red(1, 0, 0), blue(0, 0, 1);
  const std::vector<Mesh> cubes = {test::coloured_cube({red, red, red, red, red, red}),
                                   test::coloured_cube({blue, blue, blue, blue, blue, blue})};
  auto vit = test::colour_vit(16);
  KbConfig config;
  config.points = 200;
  config.render_size = 64;
  Renderer renderer;
  std::vector<KnowledgeBase> kbs;
  for (int i = 0; i < 2; ++i)
    kbs.push_back(build_knowledge_base(cubes[i], i + 1, *vit, "colour", "per_crop", config, renderer));
  ObjectViewOptions o;
  o.augment = false;
  o.black_background_probability = 1;
  ObjectViewRenderer views(cubes, renderer, ViewBackgrounds(), o);
  Generator rng(2);
  std::vector<ObjectView> queries;
  for (int k = 0; k < 4; ++k)
    for (int object = 0; object < 2; ++object) queries.push_back(views.render(object, rng));
  RetrievalCheckOptions check;
  check.pixels_per_view = 32;
  const RetrievalScores s = retrieval_scores(*vit, kbs, queries, check);
  CHECK(s.views == 8);
  CHECK(s.pixels == 8 * 32);
  CHECK(s.chance_object == Approx(0.5));
  CHECK(s.object_accuracy > 0.95);
  CHECK(s.point_accuracy <= s.object_accuracy);
  check.near = 10;  // every point of the right object is near enough
  CHECK(retrieval_scores(*vit, kbs, queries, check).point_accuracy == Approx(s.object_accuracy));
  // The queries are normalised as the KBs' renders were, so the KBs must agree on it.
  kbs[1].input_normalization = "imagenet";
  CHECK_THROWS_WITH(retrieval_scores(*vit, kbs, queries, check),
                    Catch::Contains("object 2") && Catch::Contains("\"imagenet\"") && Catch::Contains("\"per_crop\""));
}

TEST_CASE("retrieval check: scene views crop each annotated instance with its object coordinates") {
  const test::TinyTrainingSet& set = test::tiny_training_set();
  std::vector<Mesh> meshes;
  std::vector<int> ids;
  for (const auto& [id, model] : set.models) {
    ids.push_back(id);
    meshes.push_back(model.mesh);
  }
  Renderer renderer;
  const std::vector<ObjectView> views = scene_views(set.data.scene_dir("train", 0), meshes, ids, renderer, 64, 1.2);
  REQUIRE(views.size() >= 2);
  for (const ObjectView& v : views) {
    CHECK(v.rgb.size() == cv::Size(64, 64));
    CHECK(cv::countNonZero(v.mask) >= 64);
    double worst = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        if (v.mask.at<uchar>(y, x)) worst = std::max(worst, cv::norm(v.coords.at<cv::Vec3f>(y, x)));
    CHECK(worst > 0.3);   // coordinates of the surface, not zeros
    CHECK(worst <= 1.01);  // normalised by the bounding sphere
  }
}
