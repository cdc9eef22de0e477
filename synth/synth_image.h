#pragma once
// One synthetic training image: sample a layout of objects and distractors over a textured floor
// (with walls around it, sometimes), light it randomly, render it with occlusions, put a textured
// backdrop behind, and compute every annotated instance's GT info and masks from the depth the image
// is stored with.
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "bop/bop_scene.h"
#include "bop/gt_info.h"
#include "core/random.h"
#include "render/renderer.h"
#include "synth/camera_model.h"
#include "synth/synth_assets.h"
#include "synth/synth_lighting.h"

namespace rag6d {

struct SynthImageOptions {
  int objects_per_image = 5;  // annotated instances (fewer when no free spot is found)
  int max_distractors = 4;    // 0..max per image
  double depth_scale = 0.1;   // of the stored depth png (mm per unit), as BOP's PBR data
  double visibility_delta = kVisibilityDeltaSynthetic;
  double ground_probability = 0.65;  // images with a visible ground plane; in the others everything floats
                                     // in front of a textured backdrop
  double walls_probability = 0;      // images (with a ground plane) with four walls around it
  double same_texture_probability = 0.5;  // walls with the floor's texture (else another one)
  LayoutOptions layout;
  LightingOptions lighting;
  CameraModelOptions camera_model;
};

struct SynthImage {
  cv::Mat rgb;                        // CV_8UC3 BGR
  int jpeg_quality = 95;              // to store rgb with (the camera model's)
  cv::Mat depth_mm;                   // CV_32F, exactly the values the depth png stores (0 = none)
  Pose world_to_camera;               // world = the ground plane's frame
  std::vector<bop::GtPose> gt;        // annotated instances, in gt_id order
  std::vector<GtInstance> instances;  // their GT info and masks
};

// Owns one renderer (one OSMesa context: use one SynthImageRenderer per thread) with the assets
// uploaded once.
class SynthImageRenderer {
 public:
  explicit SynthImageRenderer(const SynthAssets& assets);

  // Everything random comes from `rng`: the same generator state gives the same image.
  SynthImage render(const Intrinsics& camera, const SynthImageOptions& options, Generator& rng);

 private:
  const SynthAssets& assets_;
  std::unique_ptr<Renderer> renderer_;
  std::vector<MeshHandle> objects_, distractors_, floors_;
  MeshHandle walls_;
  std::vector<TextureHandle> surfaces_;
};

}  // namespace rag6d
