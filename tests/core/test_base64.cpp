#include <catch2/catch.hpp>

#include <string>

#include "core/base64.h"

namespace {
std::string encode(const std::string& s) { return rag6d::base64_encode({s.begin(), s.end()}); }
}  // namespace

TEST_CASE("base64_encode follows RFC 4648's test vectors") {
  CHECK(encode("") == "");
  CHECK(encode("f") == "Zg==");
  CHECK(encode("fo") == "Zm8=");
  CHECK(encode("foo") == "Zm9v");
  CHECK(encode("foob") == "Zm9vYg==");
  CHECK(encode("fooba") == "Zm9vYmE=");
  CHECK(encode("foobar") == "Zm9vYmFy");
  CHECK(rag6d::base64_encode({0xff, 0xfe}) == "//4=");
}
