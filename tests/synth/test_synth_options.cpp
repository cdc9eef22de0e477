#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "synth/synth_assets.h"
#include "synth/synth_datasets.h"
#include "synth/synth_image.h"
#include "test_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

const Intrinsics kTinyCamera{71.5, 71.7, 39.5, 29.5, 80, 60};

// Built-in objects as models and as distractor models, and a folder of three photograph stand-ins.
struct Fixture {
  fs::path root = test::temp_dir("synth_options");
  std::string models = test::write_builtin_models(root / "objects", 6);
  std::string distractors = test::write_builtin_models(root / "distractors", 6);
  fs::path textures = root / "textures";
  Fixture() {
    fs::create_directories(textures);
    for (int i = 0; i < 3; ++i) {
      cv::Mat photo(48, 64, CV_8UC3);
      cv::randu(photo, 0, 256);
      cv::imwrite((textures / ("photo" + std::to_string(i) + ".jpg")).string(), photo);
    }
  }
  ~Fixture() { fs::remove_all(root); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

SynthImage render(SynthImageRenderer& renderer, const SynthImageOptions& options, uint64_t seed) {
  Generator rng(seed);
  return renderer.render(kTinyCamera, options, rng);
}

bool same_image(const SynthImage& a, const SynthImage& b) {
  return cv::norm(a.rgb, b.rgb, cv::NORM_INF) == 0 && cv::norm(a.depth_mm, b.depth_mm, cv::NORM_INF) == 0;
}

using Change = std::function<void(SynthImageOptions&)>;

// Over a few seeds: the images repeat for a seed, and `change` (or other assets) makes them differ from
// those of `base`.
void check_option(
    const SynthAssets& assets, const Change& change, const SynthAssets* changed_assets = nullptr,
    const Change& base_change = [](SynthImageOptions&) {}) {
  SynthImageOptions base;
  base.objects_per_image = 3;
  base_change(base);
  SynthImageOptions other = base;
  change(other);
  SynthImageRenderer base_renderer(assets), other_renderer(changed_assets ? *changed_assets : assets);
  int differing = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SynthImage a = render(other_renderer, other, seed);
    CHECK(same_image(a, render(other_renderer, other, seed)));
    differing += !same_image(a, render(base_renderer, base, seed));
  }
  CHECK(differing >= 2);
}

}  // namespace

TEST_CASE("synth options: each changes the images and each is deterministic for a seed") {
  const Fixture& f = fixture();
  const SynthAssets assets = load_synth_assets(f.models, 1);
  SECTION("walls") {
    // seen from low above the floor, where walls are in view
    check_option(
        assets, [](SynthImageOptions& o) { o.walls_probability = 1; }, nullptr,
        [](SynthImageOptions& o) {
          o.walls_probability = 0, o.ground_probability = 1, o.layout.elevation_min_deg = 5,
          o.layout.elevation_max_deg = 10;
        });
  }
  SECTION("camera distance") {
    check_option(assets,
                 [](SynthImageOptions& o) { o.layout.camera_distance_min_mm = o.layout.camera_distance_max_mm = 900; });
  }
  SECTION("elevation and roll") {
    check_option(assets, [](SynthImageOptions& o) { o.layout.elevation_min_deg = 85, o.layout.roll_max_deg = 90; });
  }
  SECTION("resting and cluster") {
    check_option(assets, [](SynthImageOptions& o) { o.layout.resting_fraction = 1, o.layout.cluster_radius = 1; });
  }
  SECTION("lighting") {
    check_option(assets, [](SynthImageOptions& o) {
      o.lighting.temperature_min_k = o.lighting.temperature_max_k = 12000;
      o.lighting.exposure_min = o.lighting.exposure_max = 0.4;
    });
  }
  SECTION("camera model") {
    check_option(assets, [](SynthImageOptions& o) { o.camera_model.read_noise_max = 20; });
  }
  SECTION("textures") {
    SynthAssetOptions photos;
    photos.textures_dir = f.textures.string();
    const SynthAssets with_photos = load_synth_assets(f.models, 1, photos);
    CHECK(with_photos.photographs);
    CHECK(with_photos.surface_textures.size() == 3);
    check_option(
        assets, [](SynthImageOptions&) {}, &with_photos);
  }
  SECTION("distractor models") {
    SynthAssetOptions more;
    more.distractor_models_dir = f.distractors;
    const SynthAssets with_models = load_synth_assets(f.models, 1, more);
    CHECK(with_models.distractors.size() == assets.distractors.size() + with_models.objects.size());
    check_option(
        assets, [](SynthImageOptions& o) { o.max_distractors = 12; }, &with_models);
  }
}
