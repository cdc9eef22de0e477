#pragma once
// Random rendered views of CAD models, for the ViT's self-supervised pretraining and the retrieval
// check: the object at a uniformly random rotation, scale and offset, lit from a random side, over a
// photograph, a procedural texture or black (as the knowledge base's views), then photometrically
// augmented (train/augment.h). Each view comes with its object-coordinate image and visible mask:
// they say which surface point every pixel shows, so two views of an object give pixel matches.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/random.h"
#include "render/mesh.h"
#include "render/renderer.h"
#include "train/augment.h"

namespace rag6d {

// Backgrounds: photographs of a folder (every .jpg, .jpeg, .png, scaled so their shorter side is
// 256 px) or, without a folder, procedural textures (synth/synth_textures.h).
class ViewBackgrounds {
 public:
  ViewBackgrounds() = default;
  // Throws naming the folder when it does not exist or holds no readable image.
  explicit ViewBackgrounds(const std::string& photo_dir);
  // A size x size BGR background: a random window of a random photograph, or a procedural texture.
  cv::Mat sample(int size, Generator& rng) const;
  size_t photo_count() const { return photos_.size(); }

 private:
  std::vector<cv::Mat> photos_;
};

struct ObjectViewOptions {
  int size = 64;                               // view side, pixels
  double min_fill = 0.6, max_fill = 1.0;       // the object's diameter spans this fraction of the view
  double max_offset = 0.1;                     // object centre offset, fraction of the view side
  double black_background_probability = 0.25;  // the knowledge base renders on black
  bool augment = true;                         // colour jitter, blur, noise, dropout (AugmentConfig defaults)
};

struct ObjectView {
  int object = 0;  // index of the mesh
  cv::Mat rgb;     // CV_32FC3 RGB in [0, 1]
  cv::Mat coords;  // CV_32FC3 normalised object coordinates, (x - centre) / radius of the bounding sphere
  cv::Mat mask;    // CV_8U, 255 where the object is visible
};

class ObjectViewRenderer {
 public:
  // Uploads the meshes to `renderer`, which must outlive this.
  ObjectViewRenderer(const std::vector<Mesh>& meshes, Renderer& renderer, ViewBackgrounds backgrounds,
                     const ObjectViewOptions& options);
  ObjectView render(int object, Generator& rng);
  int objects() const { return static_cast<int>(handles_.size()); }
  const ObjectViewOptions& options() const { return options_; }

 private:
  Renderer& renderer_;
  ViewBackgrounds backgrounds_;
  ObjectViewOptions options_;
  std::vector<MeshHandle> handles_;
  std::vector<Eigen::Vector3d> centers_;
  std::vector<double> diameters_;
};

}  // namespace rag6d
