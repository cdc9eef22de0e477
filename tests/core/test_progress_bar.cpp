#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "core/log.h"
#include "core/progress_bar.h"

using rag6d::format_duration;
using rag6d::ProgressBar;
using rag6d::Verbosity;

namespace {

// What a bar wrote into a temporary file.
std::string contents(std::FILE* f) {
  std::string s;
  std::rewind(f);
  for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
  return s;
}

}  // namespace

TEST_CASE("format_duration") {
  CHECK(format_duration(0) == "0s");
  CHECK(format_duration(42.4) == "42s");
  CHECK(format_duration(185) == "3m05s");
  CHECK(format_duration(3725) == "1h02m");
  CHECK(format_duration(-1) == "?");
  CHECK(format_duration(1.0 / 0.0) == "?");
}

TEST_CASE("ProgressBar counts advances from every thread, items done before the run are not in the rate") {
  ProgressBar bar("test", 1000, "items", 200, Verbosity::quiet);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 100; ++i) bar.advance();
    });
  for (auto& t : threads) t.join();
  CHECK(bar.done() == 600);
  CHECK(bar.rate() > 0);
}

TEST_CASE("ProgressBar in a log writes plain lines, without carriage returns or escape codes") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  {
    ProgressBar bar("synth", 50, "images", 0, Verbosity::lines, f);
    for (int i = 0; i < 50; ++i) bar.advance();  // faster than kLineSeconds: the final line only
  }
  const std::string log = contents(f);
  std::fclose(f);
  CHECK(log.find('\r') == std::string::npos);
  CHECK(log.find('\033') == std::string::npos);
  CHECK(log.rfind("synth 50/50 images", 0) == 0);
  CHECK(std::count(log.begin(), log.end(), '\n') == 1);
}

TEST_CASE("ProgressBar on a terminal redraws one line in place") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  { ProgressBar bar("infer", 4, "images", 0, Verbosity::bar, f); }
  const std::string out = contents(f);
  std::fclose(f);
  CHECK(out.find("\r[") != std::string::npos);
  CHECK(out.back() == '\n');
}

TEST_CASE("ProgressBar of a time-boxed run takes its ETA from the time limit, not the step count") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  {
    // A step count the run could never reach within the limit, however fast the steps here are.
    ProgressBar bar("train", 1000000000000000L, "steps", 0, Verbosity::lines, f);
    bar.set_time_limit(120);
    bar.advance(10);
  }
  const std::string line = contents(f);
  std::fclose(f);
  INFO(line);
  CHECK(line.find("10 steps (time limit 2m00s)") != std::string::npos);
  CHECK(line.find("/1000000000000000") == std::string::npos);
}
