#include "train/object_views.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "render/mesh_geometry.h"
#include "render/view_sampling.h"
#include "synth/synth_layout.h"
#include "synth/synth_textures.h"

namespace rag6d {

namespace fs = std::filesystem;

namespace {
constexpr int kPhotoSide = 256;  // shorter side kept in memory: views are 64-224 px

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}
}  // namespace

ViewBackgrounds::ViewBackgrounds(const std::string& photo_dir) {
  if (!fs::is_directory(photo_dir)) throw std::runtime_error(photo_dir + ": no such photo folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(photo_dir))
    if (entry.is_regular_file() && is_image_file(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());  // a fixed order: the same seed picks the same photographs
  for (const fs::path& file : files) {
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (image.empty()) continue;
    const double scale = static_cast<double>(kPhotoSide) / std::min(image.rows, image.cols);
    if (scale < 1) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
    photos_.push_back(image);
  }
  if (photos_.empty()) throw std::runtime_error(photo_dir + ": no readable .jpg, .jpeg or .png photograph");
}

cv::Mat ViewBackgrounds::sample(int size, Generator& rng) const {
  if (photos_.empty()) return random_texture(size, size, rng);
  const cv::Mat& photo = photos_[rng.randint(0, static_cast<int64_t>(photos_.size()))];
  // A square window of 1/4 to all of the shorter side, scaled to the view.
  const int shorter = std::min(photo.rows, photo.cols);
  const int side = std::max(1, static_cast<int>(shorter * rng.uniform(0.25, 1.0)));
  const int x = static_cast<int>(rng.randint(0, photo.cols - side + 1));
  const int y = static_cast<int>(rng.randint(0, photo.rows - side + 1));
  cv::Mat view;
  cv::resize(photo(cv::Rect(x, y, side, side)), view, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  if (rng.uniform() < 0.5) cv::flip(view, view, 1);
  return view;
}

ObjectViewRenderer::ObjectViewRenderer(const std::vector<Mesh>& meshes, Renderer& renderer,
                                       ViewBackgrounds backgrounds, const ObjectViewOptions& options)
    : renderer_(renderer), backgrounds_(std::move(backgrounds)), options_(options) {
  for (const Mesh& mesh : meshes) {
    handles_.push_back(renderer_.upload(mesh));
    centers_.push_back(bounding_sphere(mesh.vertices).center);
    diameters_.push_back(diameter(mesh.vertices));
  }
}

ObjectView ObjectViewRenderer::render(int object, Generator& rng) {
  const int S = options_.size;
  const Intrinsics camera{static_cast<double>(S), static_cast<double>(S), (S - 1) / 2.0, (S - 1) / 2.0, S, S};
  const double distance =
      distance_to_fit(diameters_[object], camera, rng.uniform(options_.min_fill, options_.max_fill));
  // The centre lands at a random offset from the optical axis, at depth `distance`.
  const double reach = options_.max_offset * S * distance / camera.fx;
  const Eigen::Vector3d where(rng.uniform(-reach, reach), rng.uniform(-reach, reach), distance);
  Pose pose;
  pose.R = random_rotation(rng);
  pose.t = where - pose.R * centers_[object];

  RenderOptions render_options;
  render_options.rgb = render_options.coords = render_options.labels = true;
  render_options.depth = false;
  Light light;
  light.position = distance * Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5));
  render_options.lighting.lights = {light};
  render_options.lighting.ambient = rng.uniform(0.2, 0.5);
  render_options.lighting.diffuse = 1 - render_options.lighting.ambient;
  render_options.lighting.specular = rng.uniform(0, 0.3);
  const RenderOutput out = renderer_.render(camera, handles_[object], pose, render_options);

  ObjectView view;
  view.object = object;
  view.coords = out.coords;
  view.mask = out.mask(0);
  cv::Mat bgr = rng.uniform() < options_.black_background_probability ? cv::Mat(S, S, CV_8UC3, cv::Scalar::all(0))
                                                                       : backgrounds_.sample(S, rng);
  out.rgb.copyTo(bgr, view.mask);
  cv::Mat rgb8;
  cv::cvtColor(bgr, rgb8, cv::COLOR_BGR2RGB);
  rgb8.convertTo(view.rgb, CV_32FC3, 1.0 / 255);
  if (options_.augment) augment_crop(view.rgb, AugmentConfig{}, rng);
  return view;
}

}  // namespace rag6d
