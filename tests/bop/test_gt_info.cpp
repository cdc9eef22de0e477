#include <catch2/catch.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bop/bop_dataset.h"
#include "bop/bop_images.h"
#include "bop/bop_scene.h"
#include "bop/gt_info.h"
#include "render/mesh.h"
#include "render/renderer.h"
#include "synth/synth_distractors.h"
#include "test_data.h"

using namespace rag6d;

namespace {

const Intrinsics kCamera{500, 500, 159.5, 119.5, 320, 240};

Pose at(double x, double y, double z) { return {Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z)}; }

Mesh cube(float side) {
  return textured_box(Eigen::Vector3f::Constant(side), cv::Mat(4, 4, CV_8UC3, cv::Scalar(90, 160, 220)));
}

struct Model {
  MeshHandle mesh;
  BoundingSphere sphere;
};
Model upload(Renderer& renderer, const Mesh& mesh) { return {renderer.upload(mesh), bounding_sphere(mesh.vertices)}; }

ObjectSilhouette silhouette(Renderer& renderer, const Model& m, const Pose& pose, const Intrinsics& camera = kCamera) {
  return render_silhouette(renderer, m.mesh, m.sphere, pose, camera);
}

GtInstance instance(const ObjectSilhouette& s, const cv::Mat& depth, double delta = kVisibilityDeltaSynthetic) {
  return gt_instance(s, scene_depth(depth, kCamera), kCamera, delta);
}

}  // namespace

TEST_CASE("distance_image converts depth to the distance from the camera centre") {
  cv::Mat depth(240, 320, CV_32F, cv::Scalar(1000));
  depth.at<float>(0, 0) = 0;
  const cv::Mat d = distance_image(depth, kCamera);
  CHECK(d.at<float>(0, 0) == 0);
  const double x = (10 - kCamera.cx) / kCamera.fx, y = (20 - kCamera.cy) / kCamera.fy;
  CHECK(d.at<float>(20, 10) == Approx(1000 * std::sqrt(x * x + y * y + 1)).epsilon(1e-6));
  CHECK(d.at<float>(119, 159) == Approx(1000.0002).epsilon(1e-6));  // ~ on the optical axis
}

TEST_CASE("visible_surface_mask follows BOP19: within delta, or no scene depth") {
  //                  object   scene
  const float cases[][3] = {{1000, 1000, 255},  // the scene surface is the object's
                            {1000, 990, 0},     // 10 mm in front of it: occluded
                            {1000, 996, 255},   // 4 mm in front: within delta 5
                            {1000, 1100, 255},  // behind the object: visible
                            {1000, 0, 255},     // no scene depth: visible in BOP19
                            {0, 1000, 0}};      // not the object
  cv::Mat object(1, 6, CV_32F), scene(1, 6, CV_32F);
  for (int i = 0; i < 6; ++i) {
    object.at<float>(0, i) = cases[i][0];
    scene.at<float>(0, i) = cases[i][1];
  }
  const cv::Mat visible = visible_surface_mask(scene, object, 5);
  for (int i = 0; i < 6; ++i) {
    INFO("case " << i);
    CHECK(visible.at<uint8_t>(0, i) == cases[i][2]);
  }
}

TEST_CASE("GT info of two boxes, the front one occluding the back one") {
  Renderer renderer;
  const Model small = upload(renderer, cube(60)), large = upload(renderer, cube(100)),
              other = upload(renderer, cube(60));
  const Pose front = at(-20, 0, 500), back = at(20, 0, 700);  // the front box hides the back one's left part
  const cv::Mat depth = renderer.render(kCamera, {{small.mesh, front, 1}, {other.mesh, back, 2}}).depth;
  const ObjectSilhouette s_front = silhouette(renderer, small, front), s_back = silhouette(renderer, other, back);
  const GtInstance g_front = instance(s_front, depth), g_back = instance(s_back, depth);
  // rendered in a window around the object, the silhouette is the one of the whole image
  CHECK(cv::countNonZero(g_back.mask != (renderer.render(kCamera, other.mesh, back).depth > 0)) == 0);

  const int front_pixels = cv::countNonZero(g_front.mask), back_pixels = cv::countNonZero(g_back.mask);
  const int overlap = cv::countNonZero(g_front.mask & g_back.mask);
  REQUIRE(overlap > 300);
  REQUIRE(overlap < back_pixels);
  CHECK(g_front.info.px_count_all == front_pixels);
  CHECK(g_front.info.px_count_valid == front_pixels);
  CHECK(g_front.info.px_count_visib == front_pixels);
  CHECK(g_front.info.visib_fract == 1.0);
  CHECK(g_front.info.bbox_visib == g_front.info.bbox_obj);
  CHECK(g_back.info.px_count_all == back_pixels);
  CHECK(g_back.info.px_count_visib == back_pixels - overlap);
  CHECK(cv::countNonZero(g_back.mask_visib != (g_back.mask & ~g_front.mask)) == 0);
  CHECK(g_back.info.visib_fract == Approx(double(back_pixels - overlap) / back_pixels));
  // the boxes: x, y, w, h with w = x_max - x_min as BOP
  const cv::Rect r = cv::boundingRect(g_back.mask);
  CHECK(g_back.info.bbox_obj == std::array<int, 4>{r.x, r.y, r.width - 1, r.height - 1});
  CHECK(g_back.info.bbox_visib[0] > g_back.info.bbox_obj[0]);  // its left part is hidden

  SECTION("missing scene depth counts as visible but not as valid") {
    cv::Mat holes = depth.clone();
    holes.setTo(0, g_front.mask & g_back.mask);
    const GtInstance g = instance(s_back, holes);
    CHECK(g.info.px_count_visib == back_pixels);
    CHECK(g.info.px_count_valid == back_pixels - overlap);
  }
  SECTION("the visibility tolerance decides for surfaces close behind") {
    const Pose touching = at(-20, 0, 524);  // the large box's front face (z 474) 4 mm behind the small one's (z 470)
    const cv::Mat close = renderer.render(kCamera, {{small.mesh, front, 1}, {large.mesh, touching, 2}}).depth;
    const ObjectSilhouette s = silhouette(renderer, large, touching);
    CHECK(instance(s, close, 5).info.visib_fract == 1.0);
    CHECK(instance(s, close, 3).info.visib_fract < 0.9);
  }
}

TEST_CASE("GT info counts the part of a truncated object outside the image") {
  Renderer renderer;
  const Model box = upload(renderer, cube(100));
  // centre at u = 9.5, half-width ~45 px: about 40% of the box is left of the image
  const ObjectSilhouette s = silhouette(renderer, box, at(-180, 0, 600));
  const int inside = cv::countNonZero(s.depth > 0);
  REQUIRE(inside > 0);
  CHECK(s.px_count_all > inside);
  CHECK(s.bbox_obj[0] < 0);
  // the same silhouette seen by a camera with a wider image to the left is entirely inside it
  const Intrinsics wide{500, 500, 159.5 + 200, 119.5, 520, 240};
  const ObjectSilhouette whole = silhouette(renderer, box, at(-180, 0, 600), wide);
  CHECK(whole.px_count_all == cv::countNonZero(whole.depth > 0));
  CHECK(std::abs(s.px_count_all - whole.px_count_all) <= 0.005 * whole.px_count_all);
  CHECK(std::abs(s.bbox_obj[0] - (whole.bbox_obj[0] - 200)) <= 1);
  CHECK(std::abs(s.bbox_obj[2] - whole.bbox_obj[2]) <= 1);
  const GtInstance g = instance(s, renderer.render(kCamera, box.mesh, at(-180, 0, 600)).depth);
  CHECK(g.info.px_count_visib == inside);
  CHECK(g.info.visib_fract == Approx(double(inside) / s.px_count_all));
  CHECK(g.info.bbox_visib[0] == 0);
}

TEST_CASE("GT info of LM-O test image 3 matches the official scene_gt_info.json") {
  REQUIRE_SHARED_DATA();
  const bop::BopDataset lmo(rag6d::test::lmo_dir());
  const int im_id = 3;
  const auto cameras = bop::read_scene_camera(lmo.scene_file("test", 2, "scene_camera.json"));
  const auto gts = bop::read_scene_gt(lmo.scene_file("test", 2, "scene_gt.json"));
  const auto infos = bop::read_scene_gt_info(lmo.scene_file("test", 2, "scene_gt_info.json"));
  const bop::ImageCamera& cam = cameras.at(im_id);
  const cv::Mat depth = bop::read_depth_mm(lmo.depth_path("test", 2, im_id), cam.depth_scale);
  const Intrinsics camera = Intrinsics::from_K(cam.K, depth.cols, depth.rows);
  Renderer renderer;
  for (size_t g = 0; g < gts.at(im_id).size(); ++g) {
    const bop::GtPose& gt = gts.at(im_id)[g];
    const Model model = upload(renderer, load_mesh(lmo.model_path(lmo.models_dir(), gt.obj_id)));
    const GtInstance ours = gt_instance(silhouette(renderer, model, gt.pose, camera), scene_depth(depth, camera),
                                        camera, kVisibilityDeltaReal);
    const bop::GtInfo& official = infos.at(im_id)[g];
    INFO("gt " << g << " obj " << gt.obj_id << ": px_count_all " << ours.info.px_count_all << " vs "
               << official.px_count_all << ", visib " << ours.info.px_count_visib << " vs " << official.px_count_visib);
    // Rasterisers differ at silhouette edges by a pixel (measured: counts within 0.3%, the visible part
    // within 4%, the official boxes often 1 px further left or up).
    CHECK(std::abs(ours.info.px_count_all - official.px_count_all) <= 0.01 * official.px_count_all + 5);
    CHECK(std::abs(ours.info.px_count_valid - official.px_count_valid) <= 0.01 * official.px_count_valid + 5);
    CHECK(std::abs(ours.info.px_count_visib - official.px_count_visib) <= 0.04 * official.px_count_visib + 10);
    CHECK(std::abs(ours.info.visib_fract - official.visib_fract) < 0.015);
    for (int k = 0; k < 4; ++k) {
      CHECK(std::abs(ours.info.bbox_obj[k] - official.bbox_obj[k]) <= 2);
      CHECK(std::abs(ours.info.bbox_visib[k] - official.bbox_visib[k]) <= 3);
    }
  }
}
