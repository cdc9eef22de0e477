#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/run_command.h"
#include "test_data.h"

using rag6d::test::run_rag6d;

TEST_CASE("render-gt draws the ground-truth contours of a real LM-O image") {
  REQUIRE_SHARED_DATA();
  const auto dir = rag6d::test::temp_dir("render_gt");
  const std::string out = (dir / "overlay.png").string();
  const auto r = run_rag6d("render-gt --dataset " + rag6d::test::lmo_dir() + " --scene 2 --image 3 --out " + out);
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("8 objects") != std::string::npos);
  const cv::Mat overlay = cv::imread(out), rgb = cv::imread(rag6d::test::lmo_dir() + "/test/000002/rgb/000003.png");
  REQUIRE(overlay.size() == rgb.size());
  cv::Mat difference, changed;
  cv::absdiff(overlay, rgb, difference);
  cv::transform(difference, changed, cv::Matx13f(1, 1, 1));  // any channel changed -> non-zero
  CHECK(cv::countNonZero(changed) > 1000);                   // contour pixels drawn
  CHECK(cv::countNonZero(changed) < 30000);                  // but only contours
  std::filesystem::remove_all(dir);
}

TEST_CASE("render-gt names the missing image") {
  REQUIRE_SHARED_DATA();
  const auto r =
      run_rag6d("render-gt --dataset " + rag6d::test::lmo_dir() + " --scene 2 --image 4 --out /tmp/never.png");
  CHECK(r.status == 1);
  CHECK(r.output.find("000004.png") != std::string::npos);
  CHECK(r.output.find('\n') == r.output.size() - 1);  // one line
}

TEST_CASE("render-gt explains when OSMesa cannot give an OpenGL 3.3 core context") {
  REQUIRE_SHARED_DATA();
  setenv("MESA_GL_VERSION_OVERRIDE", "3.0", 1);  // inherited by the child: Mesa then refuses 3.3 core
  const auto r =
      run_rag6d("render-gt --dataset " + rag6d::test::lmo_dir() + " --scene 2 --image 3 --out /tmp/never.png");
  unsetenv("MESA_GL_VERSION_OVERRIDE");
  CHECK(r.status == 1);
  CHECK(r.output.find("OSMesa cannot create an OpenGL 3.3 core context") != std::string::npos);
  CHECK(r.output.find("MESA_GL_VERSION_OVERRIDE") != std::string::npos);
}
