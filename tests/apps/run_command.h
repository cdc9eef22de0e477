#pragma once
// Runs the real rag6d program and captures its exit status and combined output.
#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <csignal>
#include <cstdio>
#include <string>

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

inline CommandResult run_rag6d(const std::string& arguments) {
  return run_command(std::string(RAG6D_EXE) + " " + arguments);
}

// Starts the program in the background (output discarded) and returns its pid, for tests that kill it.
inline pid_t spawn_rag6d(const std::string& arguments) {
  const std::string line = "exec " + std::string(RAG6D_EXE) + " " + arguments + " >/dev/null 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// SIGKILL, as the OOM killer or a pulled plug would end it; waits for it to be gone.
inline void kill_rag6d(pid_t pid) {
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace rag6d::test
