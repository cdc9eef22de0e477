// rag6d render-gt: draws the ground-truth objects' visible contours over a real BOP image, the
// direct check that models, poses, intrinsics and the renderer agree.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <ostream>

#include "apps/commands.h"
#include "core/log.h"
#include "bop/bop_dataset.h"
#include "bop/bop_images.h"
#include "bop/bop_scene.h"
#include "core/atomic_file.h"
#include "render/pose_overlay.h"
#include "render/renderer.h"

namespace rag6d::cli {
namespace {

// A bright colour per instance, hues spread by the golden ratio so neighbours in the list differ (BGR).
cv::Scalar colour_of(size_t index) {
  const double hue = std::fmod(index * 0.6180339887, 1.0) * 180;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 255, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

template <typename Map>
const typename Map::mapped_type& entry_of_image(const Map& scene, int image, const std::string& path) {
  const auto it = scene.find(image);
  if (it == scene.end()) throw std::runtime_error(path + ": no entry for image " + std::to_string(image));
  return it->second;
}

int run(const Args& args) {
  const std::string ext = std::filesystem::path(args.get("out")).extension().string();
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw UsageError("--out must name a .png or .jpg file, got '" + args.get("out") + "'");
  check_output_file(args.get("out"));
  const bop::BopDataset dataset(args.get("dataset"));
  const std::string split = args.get("split");
  const int scene = args.get_int("scene"), image = args.get_int("image");
  const cv::Mat rgb = bop::read_rgb(dataset.rgb_path(split, scene, image));
  const std::string camera_file = dataset.scene_file(split, scene, "scene_camera.json");
  const std::string gt_file = dataset.scene_file(split, scene, "scene_gt.json");
  const Intrinsics camera =
      Intrinsics::from_K(entry_of_image(bop::read_scene_camera(camera_file), image, camera_file).K, rgb.cols, rgb.rows);
  const std::vector<bop::GtPose> objects = entry_of_image(bop::read_scene_gt(gt_file), image, gt_file);

  Renderer renderer;
  std::map<int, MeshHandle> meshes;
  std::vector<RenderInstance> instances;
  for (const bop::GtPose& o : objects) {
    if (!meshes.count(o.obj_id))
      meshes[o.obj_id] =
          renderer.upload(load_mesh(dataset.model_path(dataset.root() + "/" + args.get("models"), o.obj_id)));
    instances.push_back({meshes[o.obj_id], o.pose, o.obj_id});
  }
  cv::Mat overlay = rgb.clone();
  std::vector<cv::Scalar> colours;
  for (size_t i = 0; i < objects.size(); ++i) colours.push_back(colour_of(i));
  const std::vector<int> visible =
      draw_pose_contours(overlay, renderer, camera, instances, colours, args.get_int("thickness"));
  std::string listed;
  for (size_t i = 0; i < objects.size(); ++i)
    listed +=
        (listed.empty() ? "" : " ") + std::to_string(objects[i].obj_id) + "(" + std::to_string(visible[i]) + " px)";
  bop::write_rgb(args.get("out"), overlay);
  if (!quiet())
    std::cout << "wrote " << args.get("out") << ": " << objects.size() << " objects, visible pixels: " << listed
              << "\n";
  return 0;
}

}  // namespace

extern const Command cmd_render_gt{
    "render-gt",
    "Draw the ground-truth objects' visible contours over a BOP image",
    {{"dataset", "DIR", "BOP dataset folder (with models/ and the split folders)", "", true},
     {"split", "NAME", "split folder", "test"},
     {"scene", "N", "scene id", "", true},
     {"image", "N", "image id", "", true},
     {"out", "FILE", "output image (.png or .jpg)", "", true},
     {"models", "NAME", "models folder inside the dataset", "models"},
     {"thickness", "PX", "contour line width", "2"}},
    run};

}  // namespace rag6d::cli
