#include "train/retrieval_check.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "bop/bop_dataset.h"
#include "bop/bop_scene.h"
#include "train/crop.h"
#include "train/crop_window.h"
#include "train/pixel_features.h"

namespace rag6d {

namespace {

// Unit-length copies of the rows of a (n, D) float buffer.
void normalize_rows(std::vector<float>& rows, int64_t D) {
  for (size_t r = 0; r < rows.size() / D; ++r) {
    double norm = 0;
    for (int64_t d = 0; d < D; ++d) norm += static_cast<double>(rows[r * D + d]) * rows[r * D + d];
    const float inv = norm > 0 ? static_cast<float>(1 / std::sqrt(norm)) : 0.0f;
    for (int64_t d = 0; d < D; ++d) rows[r * D + d] *= inv;
  }
}

std::string rgb_file(const std::string& scene_dir, int im_id) {
  for (const char* ext : {".png", ".jpg"}) {
    const std::string path = scene_dir + "/rgb/" + bop::six_digits(im_id) + ext;
    if (std::filesystem::exists(path)) return path;
  }
  return "";
}

}  // namespace

RetrievalScores retrieval_scores(nn::VisionTransformer& vit, const std::vector<KnowledgeBase>& kbs,
                                 const std::vector<ObjectView>& queries, const RetrievalCheckOptions& o) {
  if (kbs.empty()) throw std::invalid_argument("retrieval_scores: no knowledge bases");
  for (const KnowledgeBase& kb : kbs)
    if (kb.features.size(1) != vit.options.embed_dim)
      throw std::invalid_argument("retrieval_scores: the KB of object " + std::to_string(kb.obj_id) + " has " +
                                  std::to_string(kb.features.size(1)) + "-wide features, the ViT gives " +
                                  std::to_string(vit.options.embed_dim));
  const std::string normalization = kbs.front().input_normalization;
  return retrieval_scores(
      [&](const cv::Mat& rgb, const std::vector<cv::Point>& pixels) {
        return pixel_features(vit, rgb, pixels, normalization);
      },
      kbs, queries, o);
}

RetrievalScores retrieval_scores(const PixelFeatureFunction& features_of, const std::vector<KnowledgeBase>& kbs,
                                 const std::vector<ObjectView>& queries, const RetrievalCheckOptions& o) {
  if (kbs.empty()) throw std::invalid_argument("retrieval_scores: no knowledge bases");
  const int64_t D = kbs.front().features.size(1);
  const std::string& normalization = kbs.front().input_normalization;
  // Every KB point of every object, unit-length, with its object and coordinates.
  std::vector<float> bank;
  std::vector<int> bank_object;
  std::vector<cv::Vec3f> bank_point;
  for (size_t k = 0; k < kbs.size(); ++k) {
    const KnowledgeBase& kb = kbs[k];
    if (kb.features.size(1) != D)
      throw std::invalid_argument("retrieval_scores: the KB of object " + std::to_string(kb.obj_id) + " has " +
                                  std::to_string(kb.features.size(1)) + "-wide features, that of object " +
                                  std::to_string(kbs.front().obj_id) + " " + std::to_string(D) + "-wide ones");
    if (kb.input_normalization != normalization)
      throw std::invalid_argument("retrieval_scores: the KB of object " + std::to_string(kb.obj_id) +
                                  " was rendered under input normalisation \"" + kb.input_normalization +
                                  "\", that of object " + std::to_string(kbs.front().obj_id) + " under \"" +
                                  normalization + "\"");
    const Tensor f = kb.features.contiguous(), p = kb.points.contiguous();
    bank.insert(bank.end(), f.data<float>(), f.data<float>() + f.numel());
    for (int64_t i = 0; i < kb.size(); ++i) {
      bank_object.push_back(static_cast<int>(k));
      bank_point.emplace_back(p.data<float>()[3 * i], p.data<float>()[3 * i + 1], p.data<float>()[3 * i + 2]);
    }
  }
  normalize_rows(bank, D);
  const size_t n_bank = bank_object.size();

  RetrievalScores s;
  int64_t right_object = 0, right_point = 0;
  double chance = 0;
  std::vector<double> errors;
  Generator rng(o.seed);
  for (const ObjectView& view : queries) {
    std::vector<cv::Point> pixels;
    cv::findNonZero(view.mask, pixels);
    if (pixels.empty()) continue;
    for (size_t i = pixels.size(); i > 1; --i)
      std::swap(pixels[i - 1], pixels[rng.randint(0, static_cast<int64_t>(i))]);
    pixels.resize(std::min<size_t>(pixels.size(), o.pixels_per_view));
    std::vector<float> features = features_of(view.rgb, pixels);
    if (static_cast<int64_t>(features.size()) != static_cast<int64_t>(pixels.size()) * D)
      throw std::invalid_argument("retrieval_scores: the pixel features are not " + std::to_string(D) + " wide");
    normalize_rows(features, D);
    ++s.views;
    for (size_t q = 0; q < pixels.size(); ++q) {
      const float* f = &features[q * D];
      size_t best = 0;
      float best_similarity = -std::numeric_limits<float>::max();
      for (size_t b = 0; b < n_bank; ++b) {
        float similarity = 0;
        for (int64_t d = 0; d < D; ++d) similarity += f[d] * bank[b * D + d];
        if (similarity > best_similarity) {
          best_similarity = similarity;
          best = b;
        }
      }
      ++s.pixels;
      if (bank_object[best] != view.object) continue;
      ++right_object;
      const double error = cv::norm(bank_point[best] - view.coords.at<cv::Vec3f>(pixels[q]));
      errors.push_back(error);
      if (error < o.near) ++right_point;
    }
    chance += static_cast<double>(pixels.size()) * kbs[view.object].size() / n_bank;
  }
  if (s.pixels > 0) {
    s.object_accuracy = static_cast<double>(right_object) / s.pixels;
    s.point_accuracy = static_cast<double>(right_point) / s.pixels;
    s.chance_object = chance / s.pixels;
  }
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    s.median_point_error = errors[errors.size() / 2];
  }
  return s;
}

std::vector<ObjectView> scene_views(const std::string& scene_dir, const std::vector<Mesh>& meshes,
                                    const std::vector<int>& obj_ids, Renderer& renderer, int size, double crop_scale,
                                    int min_pixels) {
  const bop::SceneCamera cameras = bop::read_scene_camera(scene_dir + "/scene_camera.json");
  const bop::SceneGt gts = bop::read_scene_gt(scene_dir + "/scene_gt.json");
  const bop::SceneGtInfo infos = bop::read_scene_gt_info(scene_dir + "/scene_gt_info.json");
  std::vector<MeshHandle> handles;
  for (const Mesh& mesh : meshes) handles.push_back(renderer.upload(mesh));
  auto index_of = [&](int obj_id) {
    const auto it = std::find(obj_ids.begin(), obj_ids.end(), obj_id);
    return it == obj_ids.end() ? -1 : static_cast<int>(it - obj_ids.begin());
  };
  std::vector<ObjectView> views;
  for (const auto& [im_id, gt] : gts) {
    const std::string path = rgb_file(scene_dir, im_id);
    if (path.empty() || !cameras.count(im_id) || !infos.count(im_id)) continue;  // LM-O ships RGB for a few images
    const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error(path + ": not a readable image");
    const Intrinsics camera = Intrinsics::from_K(cameras.at(im_id).K, bgr.cols, bgr.rows);
    for (size_t g = 0; g < gt.size(); ++g) {
      const int object = index_of(gt[g].obj_id);
      const bop::GtInfo& info = infos.at(im_id).at(g);
      if (object < 0 || info.bbox_visib[2] <= 0) continue;
      // The window inference crops (train/inference_crop.h); retrieval_scores normalises the RGB.
      const CropCamera crop =
          crop_camera(camera, box_crop_window(box_from_bop_bbox(info.bbox_visib), crop_scale), size);
      std::vector<RenderInstance> instances;
      int self = -1;
      for (size_t h = 0; h < gt.size(); ++h) {
        const int other = index_of(gt[h].obj_id);
        if (other < 0) continue;
        if (h == g) self = static_cast<int>(instances.size());
        instances.push_back({handles[other], crop.to_crop(gt[h].pose), gt[h].obj_id});
      }
      RenderOptions options;
      options.rgb = options.depth = false;
      options.coords = options.labels = true;
      const RenderOutput out = renderer.render(crop.intrinsics, instances, options);
      ObjectView view;
      view.object = object;
      view.rgb = crop_rgb(bgr, crop);
      view.coords = out.coords;
      view.mask = out.mask(self);
      if (cv::countNonZero(view.mask) >= min_pixels) views.push_back(view);
    }
  }
  return views;
}

}  // namespace rag6d
