#include "bop/bop_detections.h"

#include <stdexcept>

#include "bop/json_file.h"

namespace rag6d::bop {

namespace {

Rle read_rle(const JsonAt& j) {
  Rle rle;
  const std::vector<int> size = j.at("size").as_ints(2);
  rle.height = size[0];
  rle.width = size[1];
  const JsonAt counts = j.at("counts");
  if (counts.value().is_string()) {
    try {
      rle.counts = rle_counts_from_string(counts.as_string());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(counts.where() + ": " + e.what());
    }
  } else {
    counts.expect_array();
    for (size_t i = 0; i < counts.size(); ++i) {
      const int c = counts.at(i).as_int();
      if (c < 0) counts.at(i).fail("a non-negative run length");
      rle.counts.push_back(static_cast<uint32_t>(c));
    }
  }
  uint64_t total = 0;
  for (uint32_t c : rle.counts) total += c;
  if (rle.height < 0 || rle.width < 0 || total != static_cast<uint64_t>(rle.height) * rle.width)
    counts.fail(
        "run lengths summing to height * width = " + std::to_string(static_cast<long long>(rle.height) * rle.width) +
        " (they sum to " + std::to_string(total) + ")");
  return rle;
}

}  // namespace

std::vector<Detection> read_detections(const std::string& path) {
  const nlohmann::json root = read_json_file(path);
  const JsonAt list(root, path);
  list.expect_array();
  std::vector<Detection> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const JsonAt j = list.at(i);
    Detection d;
    d.scene_id = j.at("scene_id").as_int();
    d.image_id = j.at("image_id").as_int();
    d.category_id = j.at("category_id").as_int();
    d.score = j.at("score").as_double();
    const std::vector<double> b = j.at("bbox").as_doubles(4);
    d.bbox = {b[0], b[1], b[2], b[3]};
    if (j.has("segmentation") && !j.at("segmentation").value().is_null())
      d.segmentation = read_rle(j.at("segmentation"));
    if (j.has("time")) d.time = j.at("time").as_double();
    out.push_back(std::move(d));
  }
  return out;
}

void write_detections(const std::string& path, const std::vector<Detection>& detections) {
  std::vector<nlohmann::json> lines;
  for (const Detection& d : detections) {
    nlohmann::json j = {{"scene_id", d.scene_id}, {"image_id", d.image_id}, {"category_id", d.category_id},
                        {"score", d.score},       {"bbox", d.bbox},         {"time", d.time}};
    if (d.segmentation)
      j["segmentation"] = {{"counts", rle_counts_to_string(d.segmentation->counts)},
                           {"size", {d.segmentation->height, d.segmentation->width}}};
    lines.push_back(j);
  }
  write_text_file_atomic(path, format_bop_json_list(lines));
}

}  // namespace rag6d::bop
