#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <map>

#include "render/mesh_geometry.h"
#include "render/renderer.h"
#include "render/view_sampling.h"
#include "shapes.h"
#include "test_data.h"

using namespace rag6d;

namespace {

// An off-centre principal point and unequal focal lengths, so a wrong term in the projection shows.
const Intrinsics kCamera{572.4, 573.6, 325.3, 242.0, 640, 480};

Pose pose_of(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  return {Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(), t};
}

Renderer& shared_renderer() {
  static Renderer renderer;  // one context for all tests, as applications use it
  return renderer;
}

// The pose of one scene_gt.json entry (cam_R_m2c row-major, cam_t_m2c in mm).
Pose gt_pose(const nlohmann::json& entry) {
  Pose pose;
  for (int j = 0; j < 9; ++j) pose.R(j / 3, j % 3) = entry["cam_R_m2c"][j];
  for (int j = 0; j < 3; ++j) pose.t[j] = entry["cam_t_m2c"][j];
  return pose;
}

std::string lmo_model(int obj_id) {
  char name[32];
  std::snprintf(name, sizeof name, "/models/obj_%06d.ply", obj_id);
  return test::lmo_dir() + name;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

Eigen::Vector3d back_project(const Intrinsics& k, int u, int v, double depth) {
  return {(u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth};
}

}  // namespace

TEST_CASE("a square covers exactly the pixel centres inside its projection", "[renderer]") {
  // Corners at non-integer pixel positions: a half-pixel slip of the projection would change the coverage.
  Mesh quad;
  quad.vertices = {{-41.3f, -27.9f, 0}, {38.2f, -30.7f, 0}, {44.6f, 33.1f, 0}, {-36.4f, 29.5f, 0}};
  quad.normals.assign(4, Eigen::Vector3f(0, 0, -1));
  quad.faces = {{0, 1, 2}, {0, 2, 3}};
  Renderer& r = shared_renderer();
  const MeshHandle h = r.upload(quad);
  const Pose pose = pose_of({0.2, 1, 0.1}, 0.4, {13.7, -8.2, 420.0});
  const RenderOutput out = r.render(kCamera, h, pose);
  std::vector<Eigen::Vector2d> corners;
  for (const Eigen::Vector3f& x : quad.vertices) corners.push_back(kCamera.project(pose.apply(x.cast<double>())));
  // Signed distance (px) of a point to the convex projected quad: positive inside.
  auto inside_by = [&](const Eigen::Vector2d& p) {
    double d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = corners[i], e = corners[(i + 1) % 4] - a;
      const Eigen::Vector2d inward = Eigen::Vector2d(-e.y(), e.x()).normalized();
      d = std::min(d, inward.dot(p - a));
    }
    return d;
  };
  const double orientation = (corners[1] - corners[0]).x() * (corners[2] - corners[0]).y() -
                             (corners[1] - corners[0]).y() * (corners[2] - corners[0]).x();
  REQUIRE(orientation > 0);  // image y points down: clockwise on screen means a positive cross product here
  int checked = 0, inside = 0;
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      const double d = inside_by({u, v});
      if (std::abs(d) < 1e-3) continue;  // on an edge: either answer is right
      ++checked;
      inside += d > 0;
      REQUIRE((out.labels.at<int>(v, u) == 1) == (d > 0));
    }
  CHECK(inside > 5000);
  CHECK(checked > 300000);
}

TEST_CASE("the rendered surface seen at each pixel projects back onto that pixel centre", "[renderer]") {
  REQUIRE_SHARED_DATA();
  const Mesh mesh = load_mesh(test::lmo_dir() + "/models/obj_000005.ply");
  Renderer& r = shared_renderer();
  const MeshHandle h = r.upload(mesh);
  const Pose pose = pose_of({1, -0.4, 0.3}, 2.1, {-35.0, 22.0, 650.0});
  RenderOptions options;
  options.coords = true;
  options.object_coords = ObjectCoords::Millimetres;
  const RenderOutput out = r.render(kCamera, h, pose, options);
  double worst_px = 0, worst_mm = 0;
  int pixels = 0;
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      if (!out.labels.at<int>(v, u)) {
        REQUIRE(out.depth.at<float>(v, u) == 0);
        continue;
      }
      ++pixels;
      const cv::Vec3f c = out.coords.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d model(c[0], c[1], c[2]);
      // The projection of K (R X + t) lands on the pixel centre ...
      worst_px = std::max(worst_px, (kCamera.project(pose.apply(model)) - Eigen::Vector2d(u, v)).norm());
      // ... and the point back-projected from the depth is that same model point.
      const Eigen::Vector3d seen = pose.inverse().apply(back_project(kCamera, u, v, out.depth.at<float>(v, u)));
      worst_mm = std::max(worst_mm, (seen - model).norm());
    }
  INFO("pixels " << pixels << ", worst reprojection " << worst_px << " px, worst back-projection " << worst_mm
                 << " mm");
  CHECK(pixels > 10000);
  CHECK(worst_px < 0.02);  // far inside the 0.5 px requirement, so a half-pixel convention slip fails
  CHECK(worst_mm < 0.05);

  options.object_coords = ObjectCoords::Normalized;
  const RenderOutput normalized = r.render(kCamera, h, pose, options);
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  const cv::Point at(static_cast<int>(kCamera.project(pose.t).x()), static_cast<int>(kCamera.project(pose.t).y()));
  REQUIRE(normalized.labels.at<int>(at) == 1);
  const cv::Vec3f mm = out.coords.at<cv::Vec3f>(at), unit = normalized.coords.at<cv::Vec3f>(at);
  for (int k = 0; k < 3; ++k) CHECK(unit[k] == Approx((mm[k] - sphere.center[k]) / sphere.radius).margin(1e-5));
  double lo, hi;
  cv::minMaxLoc(normalized.coords.reshape(1), &lo, &hi);
  CHECK((lo >= -1.0001 && hi <= 1.0001));
}

TEST_CASE("the depth of a rendered box face is the analytic plane depth", "[renderer]") {
  Renderer& r = shared_renderer();
  const MeshHandle h = r.upload(test::box_mesh({120, 80, 60}));
  const Pose pose = pose_of({0.3, 1, 0.2}, 0.7, {20.0, -10.0, 500.0});
  RenderOptions options;
  options.normals = true;
  const RenderOutput out = r.render(kCamera, h, pose, options);
  // The face z = -30 (normal -z in the model) as a camera plane n . x = d.
  const Eigen::Vector3d n = pose.R * Eigen::Vector3d(0, 0, -1);
  const double d = n.dot(pose.apply({0, 0, -30}));
  double worst = 0;
  int pixels = 0;
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      const cv::Vec3f normal = out.normals.at<cv::Vec3f>(v, u);
      if (Eigen::Vector3d(normal[0], normal[1], normal[2]).dot(n) < 0.999) continue;
      const Eigen::Vector3d ray = back_project(kCamera, u, v, 1.0);
      worst = std::max(worst, std::abs(out.depth.at<float>(v, u) - d / n.dot(ray)));
      ++pixels;
    }
  INFO("face pixels " << pixels << ", worst depth error " << worst << " mm");
  CHECK(pixels > 3000);
  CHECK(worst < 0.5);
  CHECK(worst < 0.01);  // float interpolation of camera z: far better than required
}

TEST_CASE("overlapping objects give masks consistent with their depths", "[renderer]") {
  Renderer& r = shared_renderer();
  const MeshHandle big = r.upload(test::box_mesh({100, 100, 100}, {1, 0, 0}));
  const MeshHandle small = r.upload(test::box_mesh({60, 60, 60}, {0, 0, 1}));
  const std::vector<RenderInstance> scene = {{big, pose_of({1, 1, 0}, 0.5, {0, 0, 600}), 7},
                                             {small, pose_of({0, 1, 1}, 0.3, {40, 30, 480}), 9}};
  const RenderOutput both = r.render(kCamera, scene);
  const RenderOutput alone0 = r.render(kCamera, {scene[0]}), alone1 = r.render(kCamera, {scene[1]});
  int overlap = 0;
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      const float z0 = alone0.depth.at<float>(v, u), z1 = alone1.depth.at<float>(v, u);
      int expected = 0;
      if (z0 > 0 && z1 > 0)
        ++overlap, expected = z0 < z1 ? 1 : 2;
      else if (z0 > 0)
        expected = 1;
      else if (z1 > 0)
        expected = 2;
      REQUIRE(both.labels.at<int>(v, u) == expected);
      REQUIRE(both.object_ids.at<int>(v, u) == (expected == 0 ? 0 : expected == 1 ? 7 : 9));
      REQUIRE(both.depth.at<float>(v, u) == (expected == 0 ? 0.f : expected == 1 ? z0 : z1));
    }
  CHECK(overlap > 1000);
  CHECK(cv::countNonZero(both.mask(1)) == cv::countNonZero(alone1.mask(0)));  // the near box is unoccluded
  CHECK(cv::countNonZero(both.mask(0)) < cv::countNonZero(alone0.mask(0)));
}

TEST_CASE("unlit colours are the vertex colours, textures follow the v-up convention", "[renderer]") {
  Renderer& r = shared_renderer();
  RenderOptions unlit;
  unlit.lighting.phong = false;
  const Pose front = pose_of({0, 1, 0}, 0.0, {0, 0, 400});
  const RenderOutput box =
      r.render(kCamera, r.upload(test::box_mesh({100, 100, 100}, {1.f, 0.5f, 0.25f})), front, unlit);
  const cv::Vec3b centre = box.rgb.at<cv::Vec3b>(242, 325);
  CHECK(centre == cv::Vec3b(64, 128, 255));  // BGR

  // A square facing the camera (model y points down the image) whose texture is red on the top half of
  // the image file and blue on the bottom half; v = 1 at the square's top edge.
  Mesh quad;
  quad.vertices = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
  quad.normals.assign(4, Eigen::Vector3f(0, 0, -1));
  quad.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  quad.faces = {{0, 1, 2}, {0, 2, 3}};
  quad.texture = cv::Mat(64, 64, CV_8UC3, cv::Scalar(255, 0, 0));
  quad.texture.rowRange(0, 32).setTo(cv::Scalar(0, 0, 255));
  const RenderOutput textured = r.render(kCamera, r.upload(quad), front, unlit);
  CHECK(textured.rgb.at<cv::Vec3b>(242 - 40, 325) == cv::Vec3b(0, 0, 255));  // red above the centre
  CHECK(textured.rgb.at<cv::Vec3b>(242 + 40, 325) == cv::Vec3b(255, 0, 0));  // blue below
  // an instance's texture replaces the mesh's own
  const TextureHandle green = r.upload_texture(cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 255, 0)));
  const MeshHandle quad_mesh = r.upload(quad);
  const RenderOutput retextured = r.render(kCamera, {RenderInstance(quad_mesh, front, 0, green)}, unlit);
  CHECK(retextured.rgb.at<cv::Vec3b>(242 - 40, 325) == cv::Vec3b(0, 255, 0));
  CHECK(retextured.rgb.at<cv::Vec3b>(242 + 40, 325) == cv::Vec3b(0, 255, 0));
  CHECK_THROWS_WITH(r.render(kCamera, {RenderInstance(quad_mesh, front, 0, TextureHandle{99})}, unlit),
                    Catch::Contains("invalid texture handle 99"));

  // Phong with the head light: a face looking straight at the light gets ambient + diffuse + specular.
  const RenderOutput lit = r.render(kCamera, r.upload(test::box_mesh({100, 100, 100}, {0.5f, 0.5f, 0.5f})), front);
  const Lighting l;
  CHECK(lit.rgb.at<cv::Vec3b>(242, 325)[0] == Approx(255 * ((l.ambient + l.diffuse) * 0.5 + l.specular)).margin(2));
}

TEST_CASE("LM-O ground-truth silhouettes match the BOP toolkit's px_count_all and bbox_obj", "[renderer]") {
  REQUIRE_SHARED_DATA();
  const std::string scene = test::lmo_dir() + "/test/000002/";
  const nlohmann::json gt = read_json(scene + "scene_gt.json"), info = read_json(scene + "scene_gt_info.json"),
                       cameras = read_json(scene + "scene_camera.json");
  Renderer& r = shared_renderer();
  std::map<int, MeshHandle> meshes;
  std::map<int, BoundingSphere> spheres;
  int rendered = 0, exact_boxes = 0;
  for (const char* image : {"3", "438"}) {
    const std::vector<double> k = cameras[image]["cam_K"];
    const Intrinsics camera{k[0], k[4], k[2], k[5], 640, 480};
    for (size_t i = 0; i < gt[image].size(); ++i) {
      const nlohmann::json& object = gt[image][i];
      const int id = object["obj_id"];
      INFO("image " << image << ", object " << id);
      if (!meshes.count(id)) {
        const Mesh mesh = load_mesh(lmo_model(id));
        meshes[id] = r.upload(mesh);
        spheres[id] = bounding_sphere(mesh.vertices);
      }
      const Pose pose = gt_pose(object);
      const RenderOutput out = r.render(camera, meshes[id], pose);
      const cv::Mat mask = out.mask(0);
      const int expected = info[image][i]["px_count_all"];
      CHECK(cv::countNonZero(mask) == Approx(expected).epsilon(0.01));
      // The toolkit's renderer puts pixel corners, not centres, at integer coordinates: with the
      // principal point moved by -0.5 px our silhouette is its silhouette, and its bbox_obj is
      // [x_min, y_min, x_max - x_min, y_max - y_min].
      Intrinsics bop_camera = camera;
      bop_camera.cx -= 0.5;
      bop_camera.cy -= 0.5;
      const cv::Rect box = cv::boundingRect(r.render(bop_camera, meshes[id], pose).mask(0));
      const std::vector<int> bop_box = info[image][i]["bbox_obj"];
      const std::vector<int> ours = {box.x, box.y, box.width - 1, box.height - 1};
      for (int c = 0; c < 4; ++c) CHECK(std::abs(ours[c] - bop_box[c]) <= 1);
      exact_boxes += ours == bop_box;
      double lo, hi;
      cv::minMaxLoc(out.depth, &lo, &hi, nullptr, nullptr, mask);
      const double centre_z = pose.apply(spheres[id].center).z();
      CHECK(lo > centre_z - spheres[id].radius);
      CHECK(hi < centre_z + spheres[id].radius);
      CHECK(cv::mean(out.rgb, mask)[2] > 20);  // shaded vertex colours, not black
      ++rendered;
    }
  }
  CHECK(meshes.size() == 8);  // every LM-O model rendered
  CHECK(rendered == 16);
  CHECK(exact_boxes >= 14);  // measured 16 of 16 (43 of 46 over six images); off by one pixel at most
}

TEST_CASE("rendered depth agrees with the real Kinect depth of LM-O image 3", "[renderer]") {
  REQUIRE_SHARED_DATA();
  const std::string scene = test::lmo_dir() + "/test/000002/";
  const nlohmann::json gt = read_json(scene + "scene_gt.json")["3"],
                       camera_json = read_json(scene + "scene_camera.json")["3"];
  REQUIRE(camera_json["depth_scale"].get<double>() == 1.0);  // png values are mm
  cv::Mat real;
  cv::imread(scene + "depth/000003.png", cv::IMREAD_ANYDEPTH).convertTo(real, CV_32F);
  REQUIRE(real.size() == cv::Size(640, 480));
  const std::vector<double> k = camera_json["cam_K"];
  Renderer& r = shared_renderer();
  std::vector<RenderInstance> objects;
  for (const nlohmann::json& object : gt)
    objects.push_back({r.upload(load_mesh(lmo_model(object["obj_id"]))), gt_pose(object), object["obj_id"]});
  const RenderOutput out = r.render({k[0], k[4], k[2], k[5], 640, 480}, objects);
  for (size_t i = 0; i < objects.size(); ++i) {
    INFO("object " << objects[i].object_id);
    std::vector<float> difference;  // sensor minus rendered, where both exist
    const cv::Mat mask = out.mask(static_cast<int>(i));
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u)
        if (mask.at<uchar>(v, u) && real.at<float>(v, u) > 0)
          difference.push_back(real.at<float>(v, u) - out.depth.at<float>(v, u));
    REQUIRE(difference.size() > 200);
    std::nth_element(difference.begin(), difference.begin() + difference.size() / 2, difference.end());
    // Measured medians -13 .. +7 mm (Kinect noise, calibration, and occluders that are not annotated).
    CHECK(std::abs(difference[difference.size() / 2]) < 20);
  }
}

TEST_CASE("icosphere views show the object centred and framed as distance_to_fit promises", "[renderer][views]") {
  REQUIRE_SHARED_DATA();
  const Mesh mesh = load_mesh(lmo_model(8));  // the drill: elongated, so a wrong view direction shows
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  Renderer& r = shared_renderer();
  const MeshHandle h = r.upload(mesh);
  const Intrinsics small{150, 150, 79.5, 59.5, 160, 120};
  const double distance = distance_to_fit(2 * sphere.radius, small, 0.9);
  RenderOptions options;
  options.rgb = false;
  for (const Pose& pose : sample_view_poses(sphere.center, distance, 1)) {
    const RenderOutput out = r.render(small, h, pose, options);
    const cv::Mat mask = out.mask(0);
    REQUIRE(cv::countNonZero(mask) > 500);
    const cv::Rect box = cv::boundingRect(mask);
    // The bounding sphere's silhouette is a disc of diameter 0.9 * 120 = 108 px around the centre.
    REQUIRE(box.x >= 80 - 55);
    REQUIRE(box.br().x <= 80 + 55);
    REQUIRE(box.y >= 60 - 55);
    REQUIRE(box.br().y <= 60 + 55);
    double near_mm, far_mm;
    cv::minMaxLoc(out.depth, &near_mm, &far_mm, nullptr, nullptr, mask);
    REQUIRE(near_mm >= distance - sphere.radius - 1e-3);
    REQUIRE(far_mm <= distance + sphere.radius + 1e-3);
  }
}
