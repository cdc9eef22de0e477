// bop/bop_results: a BOP19 results CSV, read with and without checks against a dataset.
#include "bop/bop_results.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return rag6d::fuzz::parse_input(data, size, "method_lmo-test.csv", [](const std::string& path) {
    rag6d::bop::average_time_per_image(rag6d::bop::read_results(path));
    rag6d::bop::ResultsCheck check;
    check.obj_ids = {1, 5};
    check.has_image = [](int scene_id, int im_id) { return scene_id == 2 && im_id < 10; };
    rag6d::bop::read_results(path, check);
  });
}
