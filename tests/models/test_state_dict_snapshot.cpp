#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "core/log.h"
#include "model_fixtures.h"
#include "models/rag6d_model.h"

using namespace rag6d;

namespace {
// "name [shape]" per state-dict entry of the config's network with two objects.
std::string state_dict_listing(const std::string& config) {
  const test::ModelSections c = test::load_model_sections(config);
  std::map<int, KnowledgeBase> kbs;
  for (int id : {1, 2}) kbs[id] = test::random_knowledge_base(id, c.kb.points, c.model.vit.embed_dim, id);
  const Rag6dModel model(c.model, c.kb, kbs, "");
  std::ostringstream out;
  for (const auto& [name, t] : model.state_dict()) out << name << " " << shape_str(t.shape()) << "\n";
  return out.str();
}
}  // namespace

// The state-dict names and shapes are the checkpoint format: a change must be deliberate. Regenerate
// with RAG6D_UPDATE_SNAPSHOTS=1 build/tests/test_models "*snapshot*" and review the diff.
TEST_CASE("the state-dict keys and shapes of every shipped config match their snapshot") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  for (const char* name : {"tiny", "cpu", "paper"}) {
    INFO(name);
    const std::string path = std::string(RAG6D_SOURCE_DIR) + "/tests/models/snapshots/" + name + ".txt";
    const std::string listing = state_dict_listing(std::string(name) + ".json");
    if (std::getenv("RAG6D_UPDATE_SNAPSHOTS")) std::ofstream(path) << listing;
    std::ifstream in(path);
    REQUIRE(in.good());
    std::stringstream expected;
    expected << in.rdbuf();
    CHECK(listing == expected.str());
  }
}
