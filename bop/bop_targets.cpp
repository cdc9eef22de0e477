#include "bop/bop_targets.h"

#include <stdexcept>

#include "bop/json_file.h"

namespace rag6d::bop {

std::vector<TestTarget> read_targets(const std::string& path) {
  const nlohmann::json root = read_json_file(path);
  const JsonAt list(root, path);
  list.expect_array();
  std::vector<TestTarget> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const JsonAt j = list.at(i);
    TestTarget t;
    t.scene_id = j.at("scene_id").as_int();
    t.im_id = j.at("im_id").as_int();
    if (j.has("obj_id")) {
      t.obj_id = j.at("obj_id").as_int();
      t.inst_count = j.at("inst_count").as_int();
      if (t.obj_id <= 0) j.at("obj_id").fail("a positive object id");
      if (t.inst_count <= 0) j.at("inst_count").fail("a positive instance count");
    }
    if (!out.empty() && out.front().image_level() != t.image_level())
      throw std::runtime_error(j.where() + ": mixes image-level targets (no obj_id) with per-object targets");
    out.push_back(t);
  }
  return out;
}

void write_targets(const std::string& path, const std::vector<TestTarget>& targets) {
  std::vector<nlohmann::json> lines;
  for (const TestTarget& t : targets) {
    nlohmann::json j = {{"im_id", t.im_id}, {"scene_id", t.scene_id}};
    if (!t.image_level()) {
      j["obj_id"] = t.obj_id;
      j["inst_count"] = t.inst_count;
    }
    lines.push_back(j);
  }
  write_text_file_atomic(path, format_bop_json_list(lines));
}

}  // namespace rag6d::bop
