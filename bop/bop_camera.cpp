#include "bop/bop_camera.h"

#include "bop/json_file.h"

namespace rag6d::bop {

DatasetCamera read_camera(const std::string& path) {
  const nlohmann::json root = read_json_file(path);
  const JsonAt j(root, path);
  DatasetCamera cam;
  cam.intrinsics.fx = j.at("fx").as_double();
  cam.intrinsics.fy = j.at("fy").as_double();
  cam.intrinsics.cx = j.at("cx").as_double();
  cam.intrinsics.cy = j.at("cy").as_double();
  cam.intrinsics.width = j.at("width").as_int();
  cam.intrinsics.height = j.at("height").as_int();
  if (cam.intrinsics.width <= 0) j.at("width").fail("a positive image width");
  if (cam.intrinsics.height <= 0) j.at("height").fail("a positive image height");
  if (j.has("depth_scale")) cam.depth_scale = j.at("depth_scale").as_double();
  return cam;
}

void write_camera(const std::string& path, const DatasetCamera& camera) {
  const Intrinsics& k = camera.intrinsics;
  const nlohmann::json j = {{"cx", k.cx},      {"cy", k.cy}, {"depth_scale", camera.depth_scale},
                            {"fx", k.fx},      {"fy", k.fy}, {"height", k.height},
                            {"width", k.width}};
  // One key per line, as the toolkit writes it.
  std::string text = "{\n";
  size_t i = 0;
  for (const auto& item : j.items())
    text += "  \"" + item.key() + "\": " + item.value().dump() + (++i < j.size() ? ",\n" : "\n");
  write_text_file_atomic(path, text + "}\n");
}

}  // namespace rag6d::bop
