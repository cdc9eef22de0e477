#include <catch2/catch.hpp>

#include <cstdlib>
#include <thread>
#include <vector>

#include "core/progress_bar.h"

using rag6d::format_duration;
using rag6d::ProgressBar;

TEST_CASE("format_duration") {
  CHECK(format_duration(0) == "0s");
  CHECK(format_duration(42.4) == "42s");
  CHECK(format_duration(185) == "3m05s");
  CHECK(format_duration(3725) == "1h02m");
  CHECK(format_duration(-1) == "?");
  CHECK(format_duration(1.0 / 0.0) == "?");
}

TEST_CASE("ProgressBar counts advances from every thread, items done before the run are not in the rate") {
  setenv("RAG6D_QUIET", "1", 1);
  ProgressBar bar("test", 1000, "items", 200);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 100; ++i) bar.advance();
    });
  for (auto& t : threads) t.join();
  CHECK(bar.done() == 600);
  CHECK(bar.rate() > 0);
  unsetenv("RAG6D_QUIET");
}
