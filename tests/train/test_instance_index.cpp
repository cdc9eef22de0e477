#include <catch2/catch.hpp>

#include <filesystem>

#include "bop/bop_dataset.h"
#include "bop/bop_scene.h"
#include "test_data.h"
#include "train/instance_index.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

bop::GtInfo info_of(std::array<int, 4> bbox_visib, int px_count_visib, double visib_fract) {
  bop::GtInfo i;
  i.bbox_obj = i.bbox_visib = bbox_visib;
  i.px_count_all = i.px_count_valid = 4000;
  i.px_count_visib = px_count_visib;
  i.visib_fract = visib_fract;
  return i;
}

// Writes the annotation files of one scene: per image a list of (obj_id, gt info).
void write_scene(const bop::BopDataset& data, int scene_id,
                 const std::map<int, std::vector<std::pair<int, bop::GtInfo>>>& images) {
  fs::create_directories(data.scene_dir("train", scene_id));
  bop::SceneGt gt;
  bop::SceneGtInfo info;
  bop::SceneCamera camera;
  for (const auto& [im_id, entries] : images) {
    camera[im_id].K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
    for (const auto& [obj_id, gt_info] : entries) {
      gt[im_id].push_back({obj_id, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 500 + im_id)}});
      info[im_id].push_back(gt_info);
    }
  }
  bop::write_scene_gt(data.scene_file("train", scene_id, "scene_gt.json"), gt);
  bop::write_scene_gt_info(data.scene_file("train", scene_id, "scene_gt_info.json"), info);
  bop::write_scene_camera(data.scene_file("train", scene_id, "scene_camera.json"), camera);
}

struct Split {
  fs::path root = test::temp_dir("instance_index");
  bop::BopDataset data{root.string()};
  Split() {
    const bop::GtInfo good = info_of({10, 10, 50, 50}, 2000, 0.8);
    write_scene(data, 0,
                {{0,
                  {{1, good},
                   {2, good},                                   // not selected
                   {3, info_of({10, 10, 50, 50}, 2000, 0.05)},  // low visibility
                   {1, info_of({10, 10, 20, 20}, 500, 0.9)},    // too few pixels
                   {1, info_of({-1, -1, -1, -1}, 0, 0)},        // nothing visible
                   {3, info_of({700, 10, 50, 50}, 2000, 0.8)},  // box right of a 640 wide image
                   {9, good}}},                                 // not selected / no model
                 {1, {{3, good}}},
                 {2, {{2, good}}}});
    write_scene(data, 1, {{0, {{1, good}, {3, good}}}});
  }
  ~Split() { fs::remove_all(root); }
};

InstanceFilter filter(std::set<int> selected) {
  InstanceFilter f;
  f.selected_objects = std::move(selected);
  f.known_objects = {1, 2, 3};
  f.image_size = std::array<int, 2>{640, 480};
  return f;
}

}  // namespace

TEST_CASE("the instance index keeps visible, selected instances and counts every skip under its reason") {
  const Split split;
  const InstanceIndex index = build_instance_index(split.data, "train", filter({1, 3}));
  REQUIRE(index.instances.size() == 4);
  CHECK(index.images == 3);  // scene 0 image 2 has only an unselected object
  const TrainingInstance& first = index.instances[0];
  CHECK(first.scene_id == 0);
  CHECK(first.im_id == 0);
  CHECK(first.gt_id == 0);
  CHECK(first.obj_id == 1);
  CHECK(first.K(0, 0) == 500);
  CHECK(first.pose.t.z() == 500);
  CHECK(index.instances[1].im_id == 1);
  CHECK(index.instances[1].pose.t.z() == 501);
  CHECK(index.instances[3].scene_id == 1);
  CHECK(index.instances[3].gt_id == 1);
  CHECK(index.skipped.not_selected == 3);
  CHECK(index.skipped.unknown_object == 0);
  CHECK(index.skipped.empty_mask == 2);
  CHECK(index.skipped.low_visibility == 1);
  CHECK(index.skipped.too_few_pixels == 1);
  CHECK(describe(index) ==
        "4 instances in 3 images; skipped 7: 3 other objects, 0 objects without a model, 2 empty "
        "or out-of-frame masks, 1 below min_visib_fract, 1 below min_px_count_visib");

  SECTION("without a selection, objects without a model are counted as such") {
    const InstanceIndex all = build_instance_index(split.data, "train", filter({}));
    CHECK(all.instances.size() == 6);
    CHECK(all.skipped.not_selected == 0);
    CHECK(all.skipped.unknown_object == 1);
  }
  SECTION("the thresholds come from the filter") {
    InstanceFilter loose = filter({1, 3});
    loose.min_visib_fract = 0;
    loose.min_px_count_visib = 0;
    CHECK(build_instance_index(split.data, "train", loose).instances.size() == 6);
  }
}

TEST_CASE("the instance index rejects gt and gt_info that disagree, naming the file") {
  const Split split;
  bop::SceneGtInfo info = bop::read_scene_gt_info(split.data.scene_file("train", 1, "scene_gt_info.json"));
  info[0].pop_back();
  bop::write_scene_gt_info(split.data.scene_file("train", 1, "scene_gt_info.json"), info);
  CHECK_THROWS_WITH(build_instance_index(split.data, "train", filter({})),
                    Catch::Contains("000001/scene_gt_info.json") && Catch::Contains("needs 2 entries"));
}

TEST_CASE("validation images are held out whole, the same for a seed") {
  const Split split;
  const std::vector<TrainingInstance> all = build_instance_index(split.data, "train", filter({})).instances;
  const InstanceSplit a = split_validation_images(all, 1, 4), b = split_validation_images(all, 1, 4);
  REQUIRE(!a.validation.empty());
  CHECK(a.train.size() + a.validation.size() == all.size());
  for (const TrainingInstance& v : a.validation) {
    CHECK(v.scene_id == a.validation[0].scene_id);
    CHECK(v.im_id == a.validation[0].im_id);
    for (const TrainingInstance& t : a.train) CHECK((t.scene_id != v.scene_id || t.im_id != v.im_id));
  }
  CHECK(b.validation.size() == a.validation.size());
  CHECK(b.validation[0].im_id == a.validation[0].im_id);
  CHECK(split_validation_images(all, 0, 4).train.size() == all.size());
  CHECK_THROWS_WITH(split_validation_images(all, 4, 4), Catch::Contains("at least one must stay"));
}
