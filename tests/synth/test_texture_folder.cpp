#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "synth/synth_dataset.h"
#include "synth/synth_datasets.h"
#include "synth/texture_folder.h"
#include "test_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

void write_noise_jpeg(const fs::path& path, int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, 0, 256);
  cv::imwrite(path.string(), image);
}

// generate_synthetic_dataset with a texture folder must fail naming `expected` and write nothing.
void check_refused(const fs::path& root, const fs::path& textures, const std::string& expected) {
  SynthOptions o;
  o.models_dir = test::write_builtin_models(root / "objects", 6);
  o.out_dir = (root / "out").string();
  o.scenes = o.images_per_scene = 1;
  o.camera = {71.5, 71.7, 39.5, 29.5, 80, 60};
  o.assets.textures_dir = textures.string();
  CHECK_THROWS_WITH(generate_synthetic_dataset(o), Catch::Contains(expected));
  CHECK_FALSE(fs::exists(o.out_dir));  // nothing half-written
}

}  // namespace

TEST_CASE("texture folder: images in name order, shrunk to the longest side asked for") {
  const fs::path dir = test::temp_dir("textures");
  write_noise_jpeg(dir / "b.jpg", 200, 100);
  write_noise_jpeg(dir / "a.png", 30, 40);
  std::ofstream(dir / "notes.txt") << "not an image";
  const std::vector<cv::Mat> images = load_texture_folder(dir.string(), 64);
  REQUIRE(images.size() == 2);
  CHECK(images[0].size() == cv::Size(30, 40));  // a.png, small enough as it is
  CHECK(images[1].size() == cv::Size(64, 32));  // b.jpg, halved twice and a bit
  CHECK(images[1].type() == CV_8UC3);
  fs::remove_all(dir);
}

TEST_CASE("texture folder: a missing or empty folder or an unreadable image is one error naming it, nothing written") {
  const fs::path root = test::temp_dir("bad_textures");
  SECTION("missing") { check_refused(root, root / "no_such_folder", (root / "no_such_folder").string()); }
  SECTION("empty") {
    fs::create_directories(root / "empty");
    std::ofstream(root / "empty" / "readme.txt") << "no images here";
    check_refused(root, root / "empty", "holds no .jpg, .jpeg or .png image");
  }
  SECTION("unreadable") {
    fs::create_directories(root / "broken");
    write_noise_jpeg(root / "broken" / "good.jpg", 16, 16);
    std::ofstream(root / "broken" / "bad.jpg") << "these bytes are no JPEG";
    check_refused(root, root / "broken", (root / "broken" / "bad.jpg").string());
  }
  fs::remove_all(root);
}
