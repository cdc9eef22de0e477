#pragma once
// Every subcommand of the rag6d program, each defined in its own cmd_*.cpp.
#include "apps/cli.h"
#include "apps/program_environment.h"

namespace rag6d::cli {

extern const Command cmd_objects;
extern const Command cmd_synth;
extern const Command cmd_gt_info;
extern const Command cmd_kb;
extern const Command cmd_kb_check;
extern const Command cmd_pretrain;
extern const Command cmd_train;
extern const Command cmd_infer;
extern const Command cmd_eval;
extern const Command cmd_report;
extern const Command cmd_render_gt;
extern const Command cmd_model_info;
extern const Command cmd_forward;
extern const Command cmd_demo;
extern const Command cmd_config;
extern const Command cmd_models_info;
extern const Command cmd_check;

// The registry, in the order --help lists them.
const std::vector<const Command*>& all_commands();

// What main() read from the environment and the global options (--quiet, --threads).
const ProgramSettings& program_settings();

}  // namespace rag6d::cli
