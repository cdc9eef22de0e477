// rag6d: the command-line program. Global options come before the command:
//   rag6d [--threads N] [--quiet] <command> [options]      rag6d <command> --help
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/program_environment.h"

namespace rag6d::cli {

const std::vector<const Command*>& all_commands() {
  static const std::vector<const Command*> commands = {
      &cmd_objects, &cmd_models_info, &cmd_synth, &cmd_gt_info, &cmd_pretrain, &cmd_kb, &cmd_kb_check, &cmd_train,
      &cmd_infer, &cmd_eval, &cmd_report, &cmd_demo, &cmd_config, &cmd_check, &cmd_forward, &cmd_model_info,
      &cmd_render_gt};
  return commands;
}

namespace {
rag6d::ProgramSettings g_settings;
}  // namespace

const rag6d::ProgramSettings& program_settings() { return g_settings; }

}  // namespace rag6d::cli

namespace {

using rag6d::cli::Command;

void print_help() {
  std::cout << "rag6d " << RAG6D_VERSION
            << " - retrieval-augmented 6D object pose estimation (RAG-6DPose) in C++\n\n"
               "usage: rag6d [--threads N] [--quiet] <command> [options]\n"
               "       rag6d <command> --help\n\ncommands:\n";
  for (const Command* c : rag6d::cli::all_commands()) {
    std::string name = "  " + c->name;
    const std::string first_line = c->summary.substr(0, c->summary.find('\n'));  // the rest is in <command> --help
    std::cout << name << std::string(name.size() < 16 ? 16 - name.size() : 1, ' ') << first_line << "\n";
  }
  std::cout
      << "\nglobal options:\n  --threads N     worker threads (default: RAG6D_THREADS, OMP_NUM_THREADS, or all cores)\n"
         "  --quiet         no progress output\n  --version       print the version\n";
}

const Command* find_command(const std::string& name) {
  for (const Command* c : rag6d::cli::all_commands())
    if (c->name == name) return c;
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  rag6d::ProgramSettings& settings = rag6d::cli::g_settings;
  settings = rag6d::read_program_environment();  // the only place rag6d reads its environment
  size_t i = 0;
  for (; i < args.size() && args[i].rfind("--", 0) == 0; ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      print_help();
      return 0;
    } else if (a == "--version") {
      std::cout << "rag6d " << RAG6D_VERSION << "\n";
      return 0;
    } else if (a == "--quiet") {
      settings.quiet = true;
    } else if (a == "--threads" && i + 1 < args.size()) {
      const std::string n = args[++i];
      if (n.empty() || n.size() > 6 || n.find_first_not_of("0123456789") != std::string::npos || std::stoi(n) < 1) {
        std::cerr << "rag6d: error: --threads expects a positive integer, got '" << n << "'\n";
        return 2;
      }
      settings.threads = std::stoi(n);
    } else {
      std::cerr << "rag6d: error: unknown global option " << a << " (see rag6d --help)\n";
      return 2;
    }
  }
  rag6d::apply_program_settings(settings);
  if (i == args.size()) {
    print_help();
    return 2;
  }
  const Command* command = find_command(args[i]);
  if (!command) {
    std::cerr << "rag6d: error: unknown command '" << args[i] << "' (see rag6d --help)\n";
    return 2;
  }
  std::vector<std::string> rest(args.begin() + i + 1, args.end());
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      std::cout << rag6d::cli::usage(*command);
      return 0;
    }
  try {
    return command->run(rag6d::cli::parse(*command, rest));
  } catch (const rag6d::cli::UsageError& e) {
    std::cerr << "rag6d " << command->name << ": error: " << e.what() << " (see rag6d " << command->name
              << " --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rag6d " << command->name << ": error: " << e.what() << "\n";
    return 1;
  }
}
