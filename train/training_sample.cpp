#include "train/training_sample.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "bop/bop_images.h"
#include "render/mesh_simplification.h"
#include "train/crop_window.h"

namespace rag6d {

namespace {

// n indices into `count` items: without replacement when there are enough, with replacement otherwise.
std::vector<int> draw_indices(int count, int n, Generator& rng) {
  std::vector<int> drawn(n);
  if (count >= n) {
    std::vector<int> all(count);
    std::iota(all.begin(), all.end(), 0);
    for (int i = 0; i < n; ++i) std::swap(all[i], all[rng.randint(i, count)]);  // partial Fisher-Yates
    std::copy(all.begin(), all.begin() + n, drawn.begin());
  } else {
    for (int& d : drawn) d = static_cast<int>(rng.randint(0, count));
  }
  return drawn;
}

Tensor coords_tensor(const std::vector<Eigen::Vector3f>& points) {
  Tensor t = Tensor::empty({static_cast<int64_t>(points.size()), 3});
  float* p = t.data<float>();
  for (const Eigen::Vector3f& x : points) p = std::copy(x.data(), x.data() + 3, p);
  return t;
}

// Positive pixels from the visible mask with the rendered coordinates there.
void sample_positives(const cv::Mat& mask, const cv::Mat& coords, int n_pos, Generator& rng, ContrastiveSamples& out) {
  std::vector<cv::Point> visible;
  cv::findNonZero(mask, visible);
  std::vector<Eigen::Vector3f> positives;
  for (int i : draw_indices(static_cast<int>(visible.size()), n_pos, rng)) {
    const cv::Point& p = visible[i];
    out.pixels.push_back(static_cast<int64_t>(p.y) * mask.cols + p.x);
    const cv::Vec3f& c = coords.at<cv::Vec3f>(p);
    positives.emplace_back(c[0], c[1], c[2]);
  }
  out.positive_coords = coords_tensor(positives);
}

Tensor sample_negatives(const ObjectModel& model, int n_neg, uint64_t seed) {
  std::vector<Eigen::Vector3f> points = sample_surface(model.mesh, n_neg, seed).points;
  for (Eigen::Vector3f& p : points) p = model.normalize(p);
  return coords_tensor(points);
}

}  // namespace

TrainingSampleBuilder::TrainingSampleBuilder(bop::BopDataset dataset, std::string split,
                                             const std::map<int, ObjectModel>& models, SampleOptions options)
    : dataset_(std::move(dataset)),
      split_(std::move(split)),
      models_(models),
      options_(std::move(options)),
      renderer_(std::make_unique<Renderer>()) {
  // The ground truth of a crop comes from the mesh simplified to a twentieth of a crop pixel by the
  // simplifier's estimate (the crop spans about crop_scale object diameters; the surface moves up
  // to twice the estimate): nearly the same surface at a fraction of the triangles, which dominate
  // the render's cost at this size (LM-O: 12k-46k triangles, about 0.2 ms per 1,000).
  for (const auto& [obj_id, model] : models_) {
    const double pixel_mm = options_.crop_scale * 2 * model.sphere.radius / options_.crop_size;
    handles_[obj_id] = renderer_->upload(simplify_mesh(model.mesh, pixel_mm / 20).mesh);
  }
}

std::optional<TrainingSample> TrainingSampleBuilder::build(const TrainingInstance& instance, uint64_t seed) {
  const auto handle = handles_.find(instance.obj_id);
  if (handle == handles_.end())
    throw std::invalid_argument("TrainingSampleBuilder: no model for object " + std::to_string(instance.obj_id));
  const std::string rgb_path = dataset_.rgb_path(split_, instance.scene_id, instance.im_id);
  const std::string mask_path = dataset_.mask_path(split_, instance.scene_id, instance.im_id, instance.gt_id, true);
  const cv::Mat image = bop::read_rgb(rgb_path);
  const cv::Mat mask_visib = bop::read_mask(mask_path);
  if (mask_visib.size() != image.size())
    throw std::runtime_error(mask_path + ": the mask is " + std::to_string(mask_visib.cols) + "x" +
                             std::to_string(mask_visib.rows) + " but " + rgb_path + " is " +
                             std::to_string(image.cols) + "x" + std::to_string(image.rows));
  if (cv::countNonZero(mask_visib) == 0) return std::nullopt;

  Generator rng(seed);
  const SampleOptions& o = options_;
  const Intrinsics camera = Intrinsics::from_K(instance.K, image.cols, image.rows);
  const CropWindow window = o.augment
                                ? random_mask_crop_window(mask_visib, camera, o.crop_scale, o.augmentation.crop, rng)
                                : mask_crop_window(mask_visib, camera, 0, o.crop_scale);
  TrainingSample s;
  s.instance = instance;
  s.crop = crop_camera(camera, window, o.crop_size);
  s.pose = s.crop.to_crop(instance.pose);

  RenderOptions render;
  render.rgb = render.labels = false;
  render.depth = render.coords = true;
  render.object_coords = ObjectCoords::Normalized;
  const RenderOutput gt = renderer_->render(s.crop.intrinsics, handle->second, s.pose, render);
  s.whole_mask = (gt.depth > 0) / 255;
  s.mask = (warp_to_crop(mask_visib, s.crop, cv::INTER_NEAREST) > 0) & s.whole_mask;
  if (cv::countNonZero(s.mask) == 0) return std::nullopt;

  s.rgb = crop_rgb(image, s.crop);
  if (o.augment) {
    s.mask.setTo(0, augment_crop(s.rgb, o.augmentation, rng));  // occluding patches hide the object
    if (cv::countNonZero(s.mask) == 0) return std::nullopt;
  }

  sample_positives(s.mask, gt.coords, o.n_pos, rng, s.samples);
  s.samples.negative_coords = sample_negatives(models_.at(instance.obj_id), o.n_neg, rng.engine()());
  return s;
}

}  // namespace rag6d
