// Encoder JSON blocks: defaults, the hub's interpolation settings, paths, and errors naming the key.
#include <catch2/catch.hpp>

#include "nn/encoder_config.h"

using namespace rag6d;
using namespace rag6d::nn;
using nlohmann::json;

TEST_CASE("encoder config: dinov2 and resnet defaults, weights relative to the JSON file") {
  EncoderConfig vit =
      parse_encoder_config(json::parse(R"({"arch": "dinov2", "weights": "w/vits14.safetensors"})"), "/cfg/run.json");
  CHECK(vit.vit.embed_dim == 384);
  CHECK(vit.vit.depth == 12);
  CHECK(vit.vit.img_size == 518);
  CHECK(vit.vit.interpolate_offset == 0.1);
  CHECK_FALSE(vit.vit.interpolate_antialias);
  CHECK(vit.weights == "/cfg/w/vits14.safetensors");

  EncoderConfig reg =
      parse_encoder_config(json::parse(R"({"arch": "dinov2", "registers": 4, "weights": null})"), "a.json");
  CHECK(reg.vit.interpolate_offset == 0.0);  // the hub's *_reg models
  CHECK(reg.vit.interpolate_antialias);
  CHECK(reg.weights.empty());

  EncoderConfig rx = parse_encoder_config(
      json::parse(
          R"({"arch": "resnet", "depth": 101, "groups": 32, "width_per_group": 8, "weights": "/abs/r.safetensors"})"),
      "b.json");
  CHECK(rx.resnet.depth == 101);
  CHECK(rx.resnet.groups == 32);
  CHECK(rx.resnet.stages == 4);
  CHECK(rx.weights == "/abs/r.safetensors");
}

TEST_CASE("encoder config: unknown keys, wrong types and impossible shapes name the key and file") {
  auto error = [](const char* text) {
    try {
      parse_encoder_config(json::parse(text), "enc.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error(R"({"arch": "dinov2", "embed_dims": 384})"),
             Catch::Contains("enc.json: encoder key \"embed_dims\": unknown key"));
  CHECK_THAT(error(R"({"arch": "dinov2", "depth": "12"})"), Catch::Contains("\"depth\": expected an integer"));
  CHECK_THAT(error(R"({"arch": "dinov2", "embed_dim": 100, "heads": 6})"), Catch::Contains("\"heads\": must divide"));
  CHECK_THAT(error(R"({"arch": "resnet", "depth": 20})"), Catch::Contains("expected 18, 34, 50, 101 or 152"));
  CHECK_THAT(error(R"({"arch": "resnet", "depth": 18, "groups": 32})"), Catch::Contains("BasicBlock"));
  CHECK_THAT(error(R"({"arch": "vgg"})"), Catch::Contains("expected \"dinov2\" or \"resnet\""));
  CHECK_THAT(error(R"({"depth": 18})"), Catch::Contains("\"arch\""));
  CHECK_THAT(error(R"({"arch": "resnet", "weights": 3})"), Catch::Contains("expected a path or null"));
}
