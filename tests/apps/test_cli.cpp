#include <catch2/catch.hpp>

#include "apps/run_command.h"

using rag6d::test::run_rag6d;

TEST_CASE("rag6d --help lists the program and exits 0") {
  auto r = run_rag6d("--help");
  CHECK(r.status == 0);
  CHECK(r.output.find("usage: rag6d") != std::string::npos);
}

TEST_CASE("rag6d --version prints the version") {
  auto r = run_rag6d("--version");
  CHECK(r.status == 0);
  CHECK(r.output.rfind("rag6d ", 0) == 0);
}

TEST_CASE("an unknown command is one error line and exit status 2") {
  auto r = run_rag6d("frobnicate");
  CHECK(r.status == 2);
  CHECK(r.output == "rag6d: error: unknown command 'frobnicate' (see rag6d --help)\n");
}

TEST_CASE("a bad --threads value is rejected") {
  auto r = run_rag6d("--threads zero --help");
  CHECK(r.status == 2);
  CHECK(r.output.find("--threads expects a positive integer") != std::string::npos);
}
