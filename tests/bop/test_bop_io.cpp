// Write/read round trips of the BOP files, and the errors for malformed input.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "bop/bop_camera.h"
#include "bop/bop_dataset.h"
#include "bop/bop_detections.h"
#include "bop/bop_images.h"
#include "bop/bop_models_info.h"
#include "bop/bop_scene.h"
#include "bop/bop_targets.h"
#include "test_data.h"

using namespace rag6d;
using namespace rag6d::bop;

namespace {

void write_file(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

Pose example_pose() {
  Pose p;
  p.R << 0.87547542, 0.47867615, -0.06858282, 0.3746311, -0.76110463, -0.52974822, -0.30574968, 0.43803819, -0.84552592;
  p.t = Eigen::Vector3d(161.68945982, -113.74032768, 1112.83112737);
  return p;
}

}  // namespace

TEST_CASE("models_info.json round trip keeps the box, diameter and both kinds of symmetry") {
  const auto dir = test::temp_dir("models_info");
  ModelsInfo info;
  info[1].diameter = 102.099;
  info[1].min = Eigen::Vector3d(-37.9343, -38.7996, -45.8845);
  info[1].size = Eigen::Vector3d(75.8686, 77.5992, 91.769);
  info[10] = info[1];
  info[10].symmetries.discrete = {example_pose()};
  info[10].symmetries.continuous = {{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 2.5)}};
  write_models_info((dir / "models_info.json").string(), info);
  const ModelsInfo back = read_models_info((dir / "models_info.json").string());
  REQUIRE(back.size() == 2);
  CHECK(back.at(1).diameter == 102.099);
  CHECK(back.at(1).min == info[1].min);
  CHECK(back.at(1).size == info[1].size);
  CHECK(back.at(1).symmetries.discrete.empty());
  REQUIRE(back.at(10).symmetries.discrete.size() == 1);
  CHECK(back.at(10).symmetries.discrete[0].R == example_pose().R);
  CHECK(back.at(10).symmetries.discrete[0].t == example_pose().t);
  REQUIRE(back.at(10).symmetries.continuous.size() == 1);
  CHECK(back.at(10).symmetries.continuous[0].offset == Eigen::Vector3d(0, 0, 2.5));
  std::filesystem::remove_all(dir);
}

TEST_CASE("camera.json round trip") {
  const auto dir = test::temp_dir("camera");
  DatasetCamera cam{{572.4114, 573.57043, 325.2611, 242.04899, 640, 480}, 0.1};
  write_camera((dir / "camera.json").string(), cam);
  const DatasetCamera back = read_camera((dir / "camera.json").string());
  CHECK(back.intrinsics.K() == cam.intrinsics.K());
  CHECK(back.intrinsics.width == 640);
  CHECK(back.intrinsics.height == 480);
  CHECK(back.depth_scale == 0.1);
  std::filesystem::remove_all(dir);
}

TEST_CASE("scene_camera, scene_gt and scene_gt_info round trips") {
  const auto dir = test::temp_dir("scene");
  SceneCamera cams;
  cams[3].K << 572.4114, 0, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  cams[3].depth_scale = 0.1;
  cams[8] = cams[3];
  cams[8].world_to_camera = example_pose();
  SceneGt gts;
  gts[3] = {{1, example_pose()}, {5, Pose{}}};
  SceneGtInfo infos;
  infos[3] = {GtInfo{{388, 164, 34, 45}, {401, 164, 20, 33}, 1127, 1105, 225, 0.19964507542147295}, GtInfo{}};

  write_scene_camera((dir / "scene_camera.json").string(), cams);
  write_scene_gt((dir / "scene_gt.json").string(), gts);
  write_scene_gt_info((dir / "scene_gt_info.json").string(), infos);
  const SceneCamera cams2 = read_scene_camera((dir / "scene_camera.json").string());
  const SceneGt gts2 = read_scene_gt((dir / "scene_gt.json").string());
  const SceneGtInfo infos2 = read_scene_gt_info((dir / "scene_gt_info.json").string());

  CHECK(cams2.at(3).K == cams[3].K);
  CHECK(cams2.at(3).depth_scale == 0.1);
  CHECK_FALSE(cams2.at(3).world_to_camera);
  REQUIRE(cams2.at(8).world_to_camera);
  CHECK(cams2.at(8).world_to_camera->R == example_pose().R);
  REQUIRE(gts2.at(3).size() == 2);
  CHECK(gts2.at(3)[0].obj_id == 1);
  CHECK(gts2.at(3)[0].pose.R == example_pose().R);  // exact: doubles are written in full
  CHECK(gts2.at(3)[0].pose.t == example_pose().t);
  CHECK(infos2.at(3)[0].bbox_visib == std::array<int, 4>{401, 164, 20, 33});
  CHECK(infos2.at(3)[0].px_count_visib == 225);
  CHECK(infos2.at(3)[0].visib_fract == 0.19964507542147295);
  CHECK(infos2.at(3)[1].bbox_obj == std::array<int, 4>{-1, -1, -1, -1});
  std::filesystem::remove_all(dir);
}

TEST_CASE("scene files: errors name the file and the key path") {
  const auto dir = test::temp_dir("scene_bad");
  const std::string path = (dir / "scene_gt.json").string();
  write_file(path, R"({"3": [{"cam_R_m2c": [1, 0, 0], "cam_t_m2c": [0, 0, 0], "obj_id": 1}]})");
  CHECK_THROWS_WITH(read_scene_gt(path), path + ": 3[0].cam_R_m2c: expected an array of 9 numbers, got array");
  write_file(path, R"({"3": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 0]}]})");
  CHECK_THROWS_WITH(read_scene_gt(path), path + ": 3[0]: missing key \"obj_id\"");
  write_file(path, R"({"x3": []})");
  CHECK_THROWS_WITH(read_scene_gt(path), Catch::Contains("expected an integer id as key, got \"x3\""));
  write_file(path, R"({"3": [)");
  CHECK_THROWS_WITH(read_scene_gt(path), Catch::StartsWith(path + ":") && Catch::Contains("invalid JSON"));
  CHECK_THROWS_WITH(read_scene_gt((dir / "missing.json").string()), Catch::Contains("no such file"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("test targets: BOP19 and BOP24 styles round trip, mixing them is an error") {
  const auto dir = test::temp_dir("targets");
  const std::string path = (dir / "targets.json").string();
  const std::vector<TestTarget> bop19 = {{2, 3, 1, 1}, {2, 3, 5, 2}};
  write_targets(path, bop19);
  auto back = read_targets(path);
  REQUIRE(back.size() == 2);
  CHECK(back[1].obj_id == 5);
  CHECK(back[1].inst_count == 2);
  const std::vector<TestTarget> bop24 = {{48, 1}, {48, 2}};
  write_targets(path, bop24);
  back = read_targets(path);
  REQUIRE(back.size() == 2);
  CHECK(back[0].image_level());
  CHECK(back[1].im_id == 2);
  write_file(path, R"([{"scene_id": 2, "im_id": 3, "obj_id": 1, "inst_count": 1}, {"scene_id": 2, "im_id": 4}])");
  CHECK_THROWS_WITH(read_targets(path), Catch::Contains("[1]: mixes image-level targets"));
  write_file(path, R"([{"scene_id": 2, "im_id": 3, "obj_id": 1, "inst_count": 0}])");
  CHECK_THROWS_WITH(read_targets(path), path + ": [0].inst_count: expected a positive instance count, got number 0");
  std::filesystem::remove_all(dir);
}

TEST_CASE("detections round trip with RLE segmentation, and list-form counts are read") {
  const auto dir = test::temp_dir("detections");
  const std::string path = (dir / "dets.json").string();
  cv::Mat mask(4, 5, CV_8U, cv::Scalar(0));
  mask(cv::Rect(1, 1, 3, 2)).setTo(255);
  Detection d;
  d.scene_id = 2;
  d.image_id = 3;
  d.category_id = 5;
  d.score = 0.75;
  d.bbox = {1, 1, 3, 2};
  d.segmentation = rle_encode(mask);
  d.time = 0.5;
  Detection no_mask = d;
  no_mask.segmentation.reset();
  write_detections(path, {d, no_mask});
  const auto back = read_detections(path);
  REQUIRE(back.size() == 2);
  CHECK(back[0].bbox == d.bbox);
  CHECK(back[0].time == 0.5);
  REQUIRE(back[0].segmentation);
  CHECK(cv::countNonZero(rle_decode(*back[0].segmentation) != mask) == 0);
  CHECK_FALSE(back[1].segmentation);

  write_file(path, R"([{"scene_id": 2, "image_id": 3, "category_id": 5, "score": 1, "bbox": [0, 0, 1, 1],
                        "segmentation": {"counts": [1, 2, 1], "size": [2, 2]}}])");
  const auto listed = read_detections(path);
  REQUIRE(listed[0].segmentation);
  CHECK(listed[0].segmentation->counts == std::vector<uint32_t>{1, 2, 1});
  CHECK(listed[0].time == -1);
  write_file(path, R"([{"scene_id": 2, "image_id": 3, "category_id": 5, "score": 1, "bbox": [0, 0, 1, 1],
                        "segmentation": {"counts": [1, 2], "size": [2, 2]}}])");
  CHECK_THROWS_WITH(read_detections(path), Catch::Contains("[0].segmentation.counts: expected run lengths summing to"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("images: rgb png and jpg, 16-bit depth with depth_scale, masks") {
  const auto dir = test::temp_dir("images");
  cv::Mat rgb(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  write_rgb((dir / "a.png").string(), rgb);
  CHECK(cv::norm(read_rgb((dir / "a.png").string()), rgb, cv::NORM_INF) == 0);
  write_rgb((dir / "a.jpg").string(), rgb);
  CHECK(cv::norm(read_rgb((dir / "a.jpg").string()), rgb, cv::NORM_INF) <= 3);  // lossy

  cv::Mat depth(6, 8, CV_32F, cv::Scalar(0));
  depth.at<float>(2, 3) = 1234.5f;
  depth.at<float>(4, 7) = 6000.0f;
  write_depth_mm((dir / "d.png").string(), depth, 0.1);
  const cv::Mat raw = cv::imread((dir / "d.png").string(), cv::IMREAD_ANYDEPTH);
  CHECK(raw.type() == CV_16U);
  CHECK(raw.at<uint16_t>(2, 3) == 12345);
  const cv::Mat back = read_depth_mm((dir / "d.png").string(), 0.1);
  CHECK(back.at<float>(2, 3) == Approx(1234.5));
  CHECK(back.at<float>(0, 0) == 0);
  CHECK_THROWS_WITH(write_depth_mm((dir / "e.png").string(), depth, 0.01), Catch::Contains("does not fit 16 bits"));
  CHECK_FALSE(std::filesystem::exists(dir / "e.png"));

  cv::Mat mask(6, 8, CV_8U, cv::Scalar(0));
  mask.at<uint8_t>(1, 1) = 1;
  write_mask((dir / "m.png").string(), mask);
  CHECK(read_mask((dir / "m.png").string()).at<uint8_t>(1, 1) == 255);
  CHECK(cv::countNonZero(read_mask((dir / "m.png").string())) == 1);

  write_file(dir / "broken.png", "not a png");
  CHECK_THROWS_WITH(read_depth_mm((dir / "broken.png").string(), 1), Catch::Contains("cannot decode the depth image"));
  CHECK_THROWS_WITH(read_rgb((dir / "none.png").string()), Catch::Contains("rgb image not found"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("dataset layout: paths and scene ids") {
  const auto dir = test::temp_dir("layout");
  std::filesystem::create_directories(dir / "test" / "000002" / "rgb");
  std::filesystem::create_directories(dir / "test" / "000010");
  std::filesystem::create_directories(dir / "test" / "notes");
  write_file(dir / "test" / "000002" / "rgb" / "000007.jpg", "");
  const BopDataset ds(dir.string());
  CHECK(ds.scene_ids("test") == std::vector<int>{2, 10});
  CHECK(ds.rgb_path("test", 2, 7) == dir.string() + "/test/000002/rgb/000007.jpg");
  CHECK(ds.rgb_path("test", 2, 8) == dir.string() + "/test/000002/rgb/000008.png");
  CHECK(ds.mask_path("test", 2, 7, 3, true) == dir.string() + "/test/000002/mask_visib/000007_000003.png");
  CHECK(ds.eval_models_dir() == dir.string() + "/models");
  CHECK_THROWS_WITH(ds.scene_ids("train"), Catch::Contains("the split folder does not exist"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("LM-O: the shared files parse") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const ModelsInfo info = read_models_info(ds.eval_models_dir() + "/models_info.json");
  CHECK(info.size() == 8);
  CHECK(info.at(10).symmetries.discrete.size() == 1);
  CHECK(read_targets(ds.targets_path()).size() == 1445);
  const SceneGt gt = read_scene_gt(ds.scene_file("test", 2, "scene_gt.json"));
  CHECK(gt.size() == 200);
  CHECK(gt.at(3).size() == 8);
  CHECK(read_scene_gt_info(ds.scene_file("test", 2, "scene_gt_info.json")).at(3)[0].px_count_visib == 225);
  CHECK(read_camera(ds.camera_path()).intrinsics.width == 640);
  const cv::Mat depth = read_depth_mm(ds.depth_path("test", 2, 3), 1.0);
  CHECK(depth.size() == cv::Size(640, 480));
}
