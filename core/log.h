#pragma once
// What the libraries print for a person, on stderr: progress (core/progress_bar.h) and warnings.
// The program decides how once, at start-up (apps/main.cpp: --quiet or RAG6D_QUIET, and whether
// stderr is a terminal); library code asks here and never reads the environment.
#include <string>

namespace rag6d {

enum class Verbosity {
  quiet,  // errors only
  lines,  // progress as a plain line now and then, for logs and pipes (no carriage returns or escapes)
  bar,    // progress as a bar redrawn in place, for a terminal
};

void set_verbosity(Verbosity verbosity);
Verbosity verbosity();  // Verbosity::lines until set
bool quiet();           // verbosity() == Verbosity::quiet

// Prints "warning: MESSAGE" on stderr unless quiet or empty; a message printed before is not repeated.
void warn_once(const std::string& message);

}  // namespace rag6d
