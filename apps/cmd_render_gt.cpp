// rag6d render-gt: draws the ground-truth objects' visible contours over a real BOP image, the
// direct check that models, poses, intrinsics and the renderer agree.
//
// scene_gt.json and scene_camera.json are read by a small private parser here until the shared BOP
// reader (train/) is available to this command.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "apps/commands.h"
#include "render/renderer.h"

namespace rag6d::cli {
namespace {

namespace fs = std::filesystem;

struct GtObject {
  int obj_id = 0;
  Pose pose;
};

std::string padded(int n) {
  char s[16];
  std::snprintf(s, sizeof s, "%06d", n);
  return s;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

// The entry of `image` in a per-image BOP file, e.g. scene_gt.json["3"].
const nlohmann::json& image_entry(const nlohmann::json& file, int image, const fs::path& path) {
  const auto it = file.find(std::to_string(image));
  if (it == file.end()) throw std::runtime_error(path.string() + ": no entry for image " + std::to_string(image));
  return *it;
}

std::vector<double> numbers(const nlohmann::json& entry, const char* key, size_t count, const fs::path& path) {
  const auto it = entry.find(key);
  if (it == entry.end() || !it->is_array() || it->size() != count)
    throw std::runtime_error(path.string() + ": '" + key + "' must be a list of " + std::to_string(count) + " numbers");
  std::vector<double> values;
  for (const auto& v : *it) {
    if (!v.is_number()) throw std::runtime_error(path.string() + ": '" + key + "' holds a non-number");
    values.push_back(v.get<double>());
  }
  return values;
}

Intrinsics read_camera(const fs::path& path, int image, const cv::Size& size) {
  const std::vector<double> k = numbers(image_entry(read_json(path), image, path), "cam_K", 9, path);
  return Intrinsics{k[0], k[4], k[2], k[5], size.width, size.height};
}

std::vector<GtObject> read_gt(const fs::path& path, int image) {
  std::vector<GtObject> objects;
  const nlohmann::json file = read_json(path);  // kept alive: the loop iterates over a part of it
  for (const nlohmann::json& entry : image_entry(file, image, path)) {
    GtObject o;
    if (!entry.contains("obj_id") || !entry["obj_id"].is_number_integer())
      throw std::runtime_error(path.string() + ": an object of image " + std::to_string(image) + " has no integer 'obj_id'");
    o.obj_id = entry["obj_id"].get<int>();
    const std::vector<double> r = numbers(entry, "cam_R_m2c", 9, path), t = numbers(entry, "cam_t_m2c", 3, path);
    for (int i = 0; i < 9; ++i) o.pose.R(i / 3, i % 3) = r[i];  // row-major in BOP files
    o.pose.t = Eigen::Vector3d(t[0], t[1], t[2]);
    objects.push_back(o);
  }
  return objects;
}

cv::Mat read_rgb(const fs::path& folder, int image) {
  for (const char* ext : {".png", ".jpg"}) {
    const fs::path path = folder / (padded(image) + ext);
    if (fs::exists(path)) {
      cv::Mat rgb = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (rgb.empty()) throw std::runtime_error(path.string() + ": cannot decode the image");
      return rgb;
    }
  }
  throw std::runtime_error((folder / padded(image)).string() + ".png (or .jpg): no such image");
}

// A bright colour per instance, hues spread by the golden ratio so neighbours in the list differ (BGR).
cv::Scalar colour_of(size_t index) {
  const double hue = std::fmod(index * 0.6180339887, 1.0) * 180;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 255, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

void write_image_atomically(const fs::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  const std::string ext = path.extension().string();
  if (!cv::imencode(ext.empty() ? ".png" : ext, image, bytes))
    throw std::runtime_error(path.string() + ": cannot encode an image with this extension");
  const fs::path temp = path.string() + ".tmp";
  std::ofstream(temp, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (!fs::exists(temp) || fs::file_size(temp) != bytes.size()) throw std::runtime_error(path.string() + ": cannot write");
  fs::rename(temp, path);
}

int run(const Args& args) {
  const fs::path dataset = args.get("dataset");
  const int scene = args.get_int("scene"), image = args.get_int("image");
  const fs::path scene_dir = dataset / args.get("split") / padded(scene);
  const cv::Mat rgb = read_rgb(scene_dir / "rgb", image);
  const Intrinsics camera = read_camera(scene_dir / "scene_camera.json", image, rgb.size());
  const std::vector<GtObject> objects = read_gt(scene_dir / "scene_gt.json", image);

  Renderer renderer;
  std::map<int, MeshHandle> meshes;
  std::vector<RenderInstance> instances;
  for (const GtObject& o : objects) {
    if (!meshes.count(o.obj_id))
      meshes[o.obj_id] = renderer.upload(load_mesh((dataset / args.get("models") / ("obj_" + padded(o.obj_id) + ".ply")).string()));
    instances.push_back({meshes[o.obj_id], o.pose, o.obj_id});
  }
  RenderOptions options;
  options.rgb = false;
  options.depth = false;
  const RenderOutput out = renderer.render(camera, instances, options);

  cv::Mat overlay = rgb.clone();
  const int thickness = args.get_int("thickness");
  std::string listed;
  for (size_t i = 0; i < objects.size(); ++i) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(out.mask(static_cast<int>(i)), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    const cv::Scalar colour = colour_of(i);
    cv::drawContours(overlay, contours, -1, colour, thickness, cv::LINE_AA);
    const Eigen::Vector2d centre = camera.project(objects[i].pose.t);
    cv::putText(overlay, std::to_string(objects[i].obj_id), cv::Point(int(centre.x()) - 6, int(centre.y()) + 6),
                cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2, cv::LINE_AA);
    listed += (listed.empty() ? "" : " ") + std::to_string(objects[i].obj_id) + "(" +
              std::to_string(cv::countNonZero(out.mask(static_cast<int>(i)))) + " px)";
  }
  write_image_atomically(args.get("out"), overlay);
  if (!std::getenv("RAG6D_QUIET"))
    std::cout << "wrote " << args.get("out") << ": " << objects.size() << " objects, visible pixels: " << listed << "\n";
  return 0;
}

}  // namespace

extern const Command cmd_render_gt{
    "render-gt",
    "draw the ground-truth objects' visible contours over a BOP image",
    {{"dataset", "DIR", "BOP dataset folder (with models/ and the split folders)", "", true},
     {"split", "NAME", "split folder", "test"},
     {"scene", "N", "scene id", "", true},
     {"image", "N", "image id", "", true},
     {"out", "FILE", "output image (.png or .jpg)", "", true},
     {"models", "NAME", "models folder inside the dataset", "models"},
     {"thickness", "PX", "contour line width", "2"}},
    run};

}  // namespace rag6d::cli
