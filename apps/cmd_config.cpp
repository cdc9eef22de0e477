// rag6d config: the full default run config, or a config file validated with its defaults filled in.
#include <cstdio>

#include "apps/commands.h"
#include "train/run_config.h"

namespace rag6d::cli {

namespace {

int run_config(const Args& args) {
  const std::string path = args.get("check");
  if (args.flag("defaults") == !path.empty()) throw UsageError("give either --defaults or --check CFG");
  const nlohmann::json config = path.empty() ? default_run_config() : nlohmann::json(load_run_config(path).config);
  std::printf("%s\n", config.dump(2).c_str());
  return 0;
}

}  // namespace

const Command cmd_config{"config",
                         "Print the default run config, or validate a config file and print it with every default.\n"
                         "Every key of every section with its value; docs/configuration.md says what each means.",
                         {{"defaults", "", "print the full default config", ""},
                          {"check", "CFG", "validate CFG (keys, types, relations) and print it with the defaults", ""}},
                         run_config};

}  // namespace rag6d::cli
