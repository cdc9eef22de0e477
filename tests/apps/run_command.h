#pragma once
// Runs the real rag6d program and captures its exit status and combined output.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace rag6d::test {

struct CommandResult {
  int status = -1;
  std::string output;
};

// A shell command line (e.g. mpirun ... RAG6D_EXE ...).
inline CommandResult run_command(const std::string& command_line) {
  CommandResult result;
  const std::string line = command_line + " 2>&1";
  FILE* pipe = popen(line.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int raw = pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

inline CommandResult run_rag6d(const std::string& arguments) { return run_command(std::string(RAG6D_EXE) + " " + arguments); }

}  // namespace rag6d::test
