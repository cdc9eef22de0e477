#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bop/bop_camera.h"
#include "bop/bop_dataset.h"
#include "bop/bop_images.h"
#include "bop/bop_scene.h"
#include "bop/bop_targets.h"
#include "bop/split_gt_info.h"
#include "render/renderer.h"
#include "synth/builtin_models_folder.h"
#include "synth/synth_dataset.h"
#include "synth/synth_datasets.h"
#include "test_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

SynthOptions tiny_options(const std::string& models, const fs::path& out, int threads) {
  SynthOptions o;
  o.models_dir = models;
  o.out_dir = out.string();
  o.split = "test";
  o.scenes = 2;
  o.images_per_scene = 3;
  o.seed = 7;
  o.threads = threads;
  o.camera = {286.2, 286.8, 162.4, 120.8, 320, 240};
  o.image.objects_per_image = 4;
  return o;
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file below the split (relative path -> content).
std::map<std::string, std::string> split_files(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root / "test"))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = file_bytes(e.path());
  files["test_targets_bop19.json"] = file_bytes(root / "test_targets_bop19.json");
  return files;
}

struct Fixture {
  fs::path root = test::temp_dir("synth");
  std::string models = test::write_builtin_models(root / "objects");
  fs::path out = root / "data";
  Fixture() { generate_synthetic_dataset(tiny_options(models, out, 2)); }
  ~Fixture() { fs::remove_all(root); }
};

Fixture& fixture() {
  static Fixture f;  // generated once for the tests below (a second or two)
  return f;
}

}  // namespace

TEST_CASE("synth writes valid BOP scenes: masks, GT info and depth agree with the GT poses") {
  const Fixture& f = fixture();
  const bop::BopDataset data(f.out.string());
  REQUIRE(data.scene_ids("test") == std::vector<int>{0, 1});
  const bop::DatasetCamera camera = bop::read_camera(data.camera_path());
  CHECK(camera.intrinsics.width == 320);
  CHECK(fs::exists(data.models_dir() + "/models_info.json"));
  Renderer renderer;
  std::map<int, MeshHandle> meshes;
  int instances = 0, inside_frame = 0, fully_visible = 0, occluded = 0;
  for (int scene : {0, 1}) {
    const auto cams = bop::read_scene_camera(data.scene_file("test", scene, "scene_camera.json"));
    const auto gts = bop::read_scene_gt(data.scene_file("test", scene, "scene_gt.json"));
    const auto infos = bop::read_scene_gt_info(data.scene_file("test", scene, "scene_gt_info.json"));
    REQUIRE(gts.size() == 3);
    for (const auto& [im, poses] : gts) {
      const bop::ImageCamera& cam = cams.at(im);
      CHECK(cam.world_to_camera.has_value());
      const Intrinsics k = Intrinsics::from_K(cam.K, 320, 240);
      const cv::Mat rgb = bop::read_rgb(data.rgb_path("test", scene, im));
      CHECK(rgb.size() == cv::Size(320, 240));
      CHECK(data.rgb_path("test", scene, im).substr(data.rgb_path("test", scene, im).size() - 4) == ".jpg");
      const cv::Mat depth = bop::read_depth_mm(data.depth_path("test", scene, im), cam.depth_scale);
      REQUIRE(infos.at(im).size() == poses.size());
      for (size_t g = 0; g < poses.size(); ++g) {
        const bop::GtInfo& info = infos.at(im)[g];
        const cv::Mat mask = bop::read_mask(data.mask_path("test", scene, im, static_cast<int>(g), false));
        const cv::Mat visib = bop::read_mask(data.mask_path("test", scene, im, static_cast<int>(g), true));
        INFO("scene " << scene << " im " << im << " gt " << g);
        CHECK(cv::countNonZero(visib) == info.px_count_visib);
        CHECK(cv::countNonZero(visib & ~mask) == 0);
        CHECK(info.visib_fract >= 0);
        CHECK(info.visib_fract <= 1);
        CHECK(info.px_count_visib <= info.px_count_all);
        ++instances;
        const auto& b = info.bbox_obj;
        inside_frame += b[0] >= 0 && b[1] >= 0 && b[0] + b[2] < 320 && b[1] + b[3] < 240 && info.px_count_visib > 0;
        fully_visible += info.visib_fract == 1.0;
        occluded += info.visib_fract > 0 && info.visib_fract < 0.95;
        // the GT pose rendered alone has the stored depth wherever the instance is visible
        if (!meshes.count(poses[g].obj_id))
          meshes[poses[g].obj_id] = renderer.upload(load_mesh(data.model_path(data.models_dir(), poses[g].obj_id)));
        const cv::Mat rendered = renderer.render(k, meshes[poses[g].obj_id], poses[g].pose).depth;
        CHECK(cv::countNonZero(mask != (rendered > 0)) <=
              2 + 0.01 * info.px_count_all);  // truncated: from the large canvas
        cv::Mat diff = cv::abs(depth - rendered);
        diff.setTo(0, visib == 0);
        double worst = 0;
        cv::minMaxLoc(diff, nullptr, &worst);
        CHECK(worst <= kVisibilityDeltaSynthetic * 1.1);
        CHECK(cv::countNonZero(diff > 2 * cam.depth_scale) <= 0.01 * info.px_count_visib);
      }
    }
  }
  CHECK(instances >= 18);                  // 6 images x 4 objects, a few may find no free spot
  CHECK(inside_frame >= 0.6 * instances);  // most instances are entirely in the image
  CHECK(fully_visible >= 3);
  CHECK(occluded >= 2);
  const auto targets = bop::read_targets(data.targets_path());
  CHECK(!targets.empty());
  CHECK(targets.size() <= static_cast<size_t>(instances));
}

TEST_CASE("synth is deterministic for a seed, whatever the thread count") {
  const Fixture& f = fixture();
  const fs::path again = f.root / "again";
  generate_synthetic_dataset(tiny_options(f.models, again, 1));
  CHECK(split_files(again) == split_files(f.out));
  SynthOptions other = tiny_options(f.models, f.root / "other_seed", 1);
  other.seed = 8;
  other.scenes = 1;
  generate_synthetic_dataset(other);
  CHECK(file_bytes(f.root / "other_seed/test/000000/scene_gt.json") != file_bytes(f.out / "test/000000/scene_gt.json"));
}

TEST_CASE("synth resumes an interrupted run: finished scenes are kept, a half-written one is redone") {
  const Fixture& f = fixture();
  const fs::path resumed = f.root / "resumed";
  fs::create_directories(resumed);
  fs::copy(f.out, resumed, fs::copy_options::recursive);
  // the interruption: scene 1 was being written when the process died
  fs::remove_all(resumed / "test/000001");
  fs::create_directories(partial_scene_dir((resumed / "test").string(), 1) + "/rgb");
  std::ofstream(partial_scene_dir((resumed / "test").string(), 1) + "/rgb/000000.jpg") << "half a jpg";
  CHECK(bop::BopDataset(resumed.string()).scene_ids("test") == std::vector<int>{0});  // nothing half-written listed
  const SynthReport r = generate_synthetic_dataset(tiny_options(f.models, resumed, 2));
  CHECK(r.scenes_kept == 1);
  CHECK(r.scenes_rendered == 1);
  CHECK(!fs::exists(partial_scene_dir((resumed / "test").string(), 1)));
  CHECK(split_files(resumed) == split_files(f.out));

  SECTION("other options cannot resume the split") {
    SynthOptions other = tiny_options(f.models, resumed, 1);
    other.images_per_scene = 5;
    CHECK_THROWS_WITH(generate_synthetic_dataset(other), Catch::Contains("made with other options"));
  }
}

TEST_CASE("gt-info recomputed from the written files reproduces synth's GT info and masks") {
  const Fixture& f = fixture();
  const fs::path copy = f.root / "recomputed";
  fs::create_directories(copy);
  fs::copy(f.out, copy, fs::copy_options::recursive);
  std::vector<fs::path> derived;  // what gt-info computes
  for (const auto& e : fs::recursive_directory_iterator(copy / "test"))
    if (e.path().filename() == "scene_gt_info.json" || e.path().parent_path().filename() == "mask_visib")
      derived.push_back(e.path());
  for (const fs::path& p : derived) fs::remove(p);
  const SplitGtInfoReport r =
      compute_split_gt_info(bop::BopDataset(copy.string()), "test", kVisibilityDeltaSynthetic, true);
  CHECK(r.scenes == 2);
  CHECK(r.images == 6);
  CHECK(split_files(copy) == split_files(f.out));
}
