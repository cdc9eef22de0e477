#include "synth/synth_image.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "synth/camera_model.h"
#include "synth/synth_lighting.h"
#include "synth/synth_textures.h"

namespace rag6d {

namespace {

constexpr double kMaxStoredDepthUnits = 65535;

// Which objects appear: distinct ones while there are enough, then repeats.
std::vector<int> choose_objects(int available, int count, Generator& rng) {
  std::vector<int> chosen;
  while (static_cast<int>(chosen.size()) < count) {
    std::vector<int> all(available);
    std::iota(all.begin(), all.end(), 0);
    std::shuffle(all.begin(), all.end(), rng.engine());
    const int take = std::min(available, count - static_cast<int>(chosen.size()));
    chosen.insert(chosen.end(), all.begin(), all.begin() + take);
  }
  return chosen;
}

// The depth as the png stores it: quantised to depth_scale, 0 beyond the 16-bit range (as a sensor
// without a reading there), so that GT info computed from the files later gives the same result.
cv::Mat stored_depth(const cv::Mat& depth_mm, double depth_scale) {
  cv::Mat out(depth_mm.size(), CV_32F);
  for (int v = 0; v < depth_mm.rows; ++v) {
    const float* in = depth_mm.ptr<float>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < depth_mm.cols; ++u) {
      const double units = std::round(in[u] / depth_scale);
      o[u] = units > kMaxStoredDepthUnits ? 0.f : static_cast<float>(units * depth_scale);
    }
  }
  return out;
}

// A random part of `texture` stretched over the whole image (the backdrop where no surface is).
cv::Mat backdrop(const cv::Mat& texture, int width, int height, Generator& rng) {
  const double scale = rng.uniform(0.5, 1.0);
  const int w = std::max(1, static_cast<int>(scale * texture.cols)), h = std::max(1, static_cast<int>(scale * texture.rows));
  const int x = static_cast<int>(rng.randint(0, texture.cols - w + 1)), y = static_cast<int>(rng.randint(0, texture.rows - h + 1));
  cv::Mat out;
  cv::resize(texture(cv::Rect(x, y, w, h)), out, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  return out;
}

}  // namespace

SynthImageRenderer::SynthImageRenderer(const SynthAssets& assets)
    : assets_(assets), renderer_(std::make_unique<Renderer>()) {
  for (const Mesh& m : assets.objects) objects_.push_back(renderer_->upload(m));
  for (const Mesh& m : assets.distractors) distractors_.push_back(renderer_->upload(m));
  for (const Mesh& m : assets.floors) floors_.push_back(renderer_->upload(m));
  walls_ = renderer_->upload(assets.walls);
  for (const cv::Mat& t : assets.surface_textures) surfaces_.push_back(renderer_->upload_texture(t));
}

SynthImage SynthImageRenderer::render(const Intrinsics& camera, const SynthImageOptions& options, Generator& rng) {
  const std::vector<int> objects =
      choose_objects(static_cast<int>(assets_.objects.size()), options.objects_per_image, rng);
  std::vector<int> distractors;
  const int distractor_count = static_cast<int>(rng.randint(0, options.max_distractors + 1));
  for (int i = 0; i < distractor_count && !assets_.distractors.empty(); ++i)
    distractors.push_back(static_cast<int>(rng.randint(0, static_cast<int64_t>(assets_.distractors.size()))));

  std::vector<LayoutItem> items;
  for (int o : objects) items.push_back({&assets_.object_shapes[o], true});
  for (int d : distractors) items.push_back({&assets_.distractor_shapes[d], false});
  const bool ground = rng.uniform() < options.ground_probability;
  LayoutOptions layout_options = options.layout;
  if (!ground) layout_options.resting_fraction = 0;
  const Layout layout = sample_layout(camera, items, assets_.typical_diameter, rng, layout_options);

  // The room turned about the vertical, so that its texture runs in any direction.
  const Pose room_in_world{Eigen::AngleAxisd(rng.uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                           Eigen::Vector3d::Zero()};
  const Pose room = layout.world_to_camera * room_in_world;
  auto random_surface = [&] { return surfaces_[rng.randint(0, static_cast<int64_t>(surfaces_.size()))]; };
  const MeshHandle floor = floors_[rng.randint(0, static_cast<int64_t>(floors_.size()))];
  const TextureHandle floor_texture = random_surface();
  const bool walls = ground && rng.uniform() < options.walls_probability;
  const TextureHandle wall_texture = rng.uniform() < options.same_texture_probability ? floor_texture : random_surface();
  std::vector<RenderInstance> scene;
  if (ground) scene.push_back({floor, room, 0, floor_texture});
  if (walls) scene.push_back({walls_, room, 0, wall_texture});
  SynthImage image;
  image.world_to_camera = layout.world_to_camera;
  for (size_t i = 0; i < items.size(); ++i) {
    if (!layout.placed[i]) continue;
    const bool annotated = i < objects.size();
    const int distractor = annotated ? -1 : distractors[i - objects.size()];
    const MeshHandle mesh = annotated ? objects_[objects[i]] : distractors_[distractor];
    const int obj_id = annotated ? assets_.obj_ids[objects[i]] : 0;
    // photographs on the textured shapes too (they have uvs); procedural ones keep their own texture
    const bool photo = !annotated && assets_.photographs && distractor < assets_.primitive_distractors;
    scene.push_back({mesh, layout.poses[i], obj_id, photo ? random_surface() : TextureHandle{}});
    if (annotated) image.gt.push_back({obj_id, layout.poses[i]});
  }

  RenderOptions render_options;
  render_options.labels = false;
  const SceneLighting light = random_lighting(layout.world_to_camera, layout.camera_distance, rng, options.lighting);
  render_options.lighting = light.lighting;
  render_options.far_mm = std::max(render_options.far_mm, 10 * layout.camera_distance);
  const RenderOutput out = renderer_->render(camera, scene, render_options);
  image.rgb = out.rgb;
  const cv::Mat behind = assets_.photographs ? backdrop(assets_.surface_textures[rng.randint(0, static_cast<int64_t>(assets_.surface_textures.size()))], camera.width, camera.height, rng)
                                             : random_texture(camera.width, camera.height, rng);
  behind.copyTo(image.rgb, out.depth == 0);  // where no surface is
  cv::multiply(image.rgb, light.gain, image.rgb);
  image.jpeg_quality = apply_camera_model(image.rgb, rng, options.camera_model);
  image.depth_mm = stored_depth(out.depth, options.depth_scale);

  const SceneDepth depth = scene_depth(image.depth_mm, camera);
  for (size_t i = 0, g = 0; i < objects.size(); ++i) {
    if (!layout.placed[i]) continue;
    const ObjectSilhouette silhouette = render_silhouette(
        *renderer_, objects_[objects[i]], assets_.object_shapes[objects[i]].sphere, image.gt[g++].pose, camera);
    image.instances.push_back(gt_instance(silhouette, depth, camera, options.visibility_delta));
  }
  return image;
}

}  // namespace rag6d
