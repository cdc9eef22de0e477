#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "models/encoders.h"
#include "nn/optim.h"
#include "test_data.h"
#include "test_datasets.h"
#include "train/vit_pretraining.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

VitConfig small_vit() {
  VitConfig c;
  c.embed_dim = 16;
  c.depth = 1;
  c.heads = 2;
  c.patch = 16;
  return c;
}

std::vector<Mesh> builtin_meshes() {
  std::vector<Mesh> meshes;
  for (const auto& entry : test::tiny_training_set().models) meshes.push_back(entry.second.mesh);
  return meshes;
}

VitPretrainingOptions few_pairs() {
  VitPretrainingOptions o;
  o.pairs = 2;
  o.pixels_per_pair = 8;
  o.checkpoint_every = 2;
  return o;
}

std::map<std::string, std::vector<float>> weights_of(const nn::Module& m) {
  std::map<std::string, std::vector<float>> out;
  for (const auto& [name, t] : m.state_dict()) out[name] = t.to_floats();
  return out;
}

}  // namespace

TEST_CASE("view backgrounds: a missing or imageless photo folder is an error naming it, and photos give the view size") {
  const fs::path root = test::temp_dir("backgrounds");
  CHECK_THROWS_WITH(ViewBackgrounds((root / "missing").string()), Catch::Contains((root / "missing").string()));
  fs::create_directories(root / "empty");
  std::ofstream(root / "empty" / "notes.txt") << "not a photograph\n";
  CHECK_THROWS_WITH(ViewBackgrounds((root / "empty").string()), Catch::Contains("no readable"));
  fs::create_directories(root / "photos");
  cv::imwrite((root / "photos" / "a.png").string(), cv::Mat(300, 500, CV_8UC3, cv::Scalar(10, 200, 30)));
  const ViewBackgrounds photos((root / "photos").string());
  CHECK(photos.photo_count() == 1);
  Generator rng(1);
  const cv::Mat view = photos.sample(64, rng);
  CHECK(view.size() == cv::Size(64, 64));
  CHECK(view.at<cv::Vec3b>(10, 10) == cv::Vec3b(10, 200, 30));
  CHECK(ViewBackgrounds().sample(32, rng).size() == cv::Size(32, 32));  // procedural
  fs::remove_all(root);
}

TEST_CASE("pixel matches of two views show the same surface point") {
  Renderer renderer;
  ObjectViewOptions o;
  o.size = 64;
  ObjectViewRenderer views(builtin_meshes(), renderer, ViewBackgrounds(), o);
  Generator same1(5), same2(5), rng(9);
  const ObjectView a = views.render(0, same1), a_again = views.render(0, same2);
  REQUIRE(cv::countNonZero(a.mask) > 100);
  for (const PixelMatch& m : match_pixels(a, a_again, 20, 0.05, rng)) CHECK(m.a == m.b);  // deterministic views

  const ObjectView b = views.render(0, rng);
  const std::vector<PixelMatch> matches = match_pixels(a, b, 30, 0.05, rng);
  CHECK(matches.size() >= 5);
  for (const PixelMatch& m : matches) {
    CHECK(b.mask.at<uchar>(m.b) == 255);
    CHECK(cv::norm(b.coords.at<cv::Vec3f>(m.b) - m.point) <= 0.05 + 1e-6);
    CHECK(cv::norm(a.coords.at<cv::Vec3f>(m.a) - m.point) == 0);
  }
}

TEST_CASE("the dense contrastive loss trains the ViT: it falls over steps on one batch") {
  auto vit = make_vit(small_vit(), ".");
  vit->train();
  vit->set_requires_grad(true);
  Renderer renderer;
  ObjectViewRenderer views(builtin_meshes(), renderer, ViewBackgrounds(), ObjectViewOptions{});
  Generator rng(3);
  std::vector<ViewPair> pairs(3);
  for (size_t i = 0; i < pairs.size(); ++i) {
    pairs[i].a = views.render(static_cast<int>(i), rng);
    pairs[i].b = views.render(static_cast<int>(i), rng);
    pairs[i].matches = match_pixels(pairs[i].a, pairs[i].b, 16, 0.05, rng);
  }
  VitPretrainingOptions o;
  nn::Adam adam({nn::ParamGroup{vit->parameters(), 3e-3}});
  double first = 0, last = 0;
  for (int step = 0; step < 15; ++step) {
    const Tensor loss = dense_contrastive_loss(*vit, pairs, o);
    REQUIRE(std::isfinite(loss.item()));
    if (step == 0) first = loss.item();
    last = loss.item();
    adam.zero_grad();
    loss.backward();
    if (step == 0) CHECK(vit->patch_embed->proj->weight.grad().defined());
    adam.step();
  }
  CHECK(last < first - 0.3);
}

TEST_CASE("the dense contrastive loss sees the views under the run's input normalisation") {
  auto vit = make_vit(small_vit(), ".");
  Renderer renderer;
  ObjectViewRenderer views(builtin_meshes(), renderer, ViewBackgrounds(), ObjectViewOptions{});
  Generator rng(4);
  std::vector<ViewPair> pairs(2);
  for (size_t i = 0; i < pairs.size(); ++i) {
    pairs[i].a = views.render(static_cast<int>(i), rng);
    pairs[i].b = views.render(static_cast<int>(i), rng);
    pairs[i].matches = match_pixels(pairs[i].a, pairs[i].b, 8, 0.05, rng);
  }
  VitPretrainingOptions per_crop, imagenet;
  imagenet.input_normalization = "imagenet";
  CHECK(per_crop.input_normalization == "per_crop");  // ModelConfig's default
  const double a = dense_contrastive_loss(*vit, pairs, per_crop).item(),
               b = dense_contrastive_loss(*vit, pairs, imagenet).item();
  CHECK(std::abs(a - b) > 1e-4);
  imagenet.input_normalization = "none";
  CHECK_THROWS_WITH(dense_contrastive_loss(*vit, pairs, imagenet), Catch::Contains("'none'"));
}

TEST_CASE("pretrain_vit is deterministic per seed, resumes exactly, and refuses other options on resume") {
  const fs::path root = test::temp_dir("pretrain_vit");
  Renderer renderer;
  ObjectViewRenderer views(builtin_meshes(), renderer, ViewBackgrounds(), ObjectViewOptions{});
  auto files = [&](const std::string& tag) {
    return VitPretrainingFiles{(root / (tag + ".safetensors")).string(), (root / (tag + ".ckpt")).string()};
  };
  VitPretrainingOptions o = few_pairs();
  o.steps = 4;
  auto straight = make_vit(small_vit(), ".");
  const VitPretrainingReport r = pretrain_vit(*straight, views, o, files("straight"), false, 0);
  CHECK(r.first_step == 0);
  CHECK(r.last_step == 4);
  CHECK(r.finished);
  CHECK(fs::exists(files("straight").weights));

  VitPretrainingOptions half = o;
  half.steps = 2;
  auto resumed = make_vit(small_vit(), ".");
  pretrain_vit(*resumed, views, half, files("resumed"), false, 0);
  auto fresh = make_vit(small_vit(), ".");  // a new process: weights come from the checkpoint
  const VitPretrainingReport second = pretrain_vit(*fresh, views, o, files("resumed"), true, 0);
  CHECK(second.first_step == 2);
  CHECK(weights_of(*fresh) == weights_of(*straight));

  // The written weights load into the config's ViT like a converted checkpoint.
  VitConfig with_weights = small_vit();
  with_weights.weights = files("straight").weights;
  CHECK(weights_of(*make_vit(with_weights, ".")) == weights_of(*straight));

  VitPretrainingOptions other = o;
  other.temperature = 0.2;
  auto again = make_vit(small_vit(), ".");
  CHECK_THROWS_WITH(pretrain_vit(*again, views, other, files("straight"), true, 0),
                    Catch::Contains(files("straight").checkpoint) && Catch::Contains("other pretraining options"));
  other = o;
  other.input_normalization = "imagenet";  // the views would reach the ViT differently
  CHECK_THROWS_WITH(
      pretrain_vit(*again, views, other, files("straight"), true, 0),
      Catch::Contains("other pretraining options") && Catch::Contains("\"input_normalization\":\"per_crop\""));
  fs::remove_all(root);
}
