#include <catch2/catch.hpp>

#include "bop/coco_rle.h"

using namespace rag6d::bop;

TEST_CASE("RLE of a 3x3 mask, by hand") {
  // 0 1 0      read column by column: 0 0 0 | 1 1 0 | 0 1 1
  // 0 1 1  ->  runs: three 0s, two 1s, two 0s, two 1s = [3, 2, 2, 2]
  // 0 0 1      string: '3' '2' '2', then the 4th count as the delta to the 2nd: 2 - 2 = 0 -> '0'
  cv::Mat mask = (cv::Mat_<uint8_t>(3, 3) << 0, 1, 0, 0, 1, 1, 0, 0, 1);
  const Rle rle = rle_encode(mask);
  CHECK(rle.height == 3);
  CHECK(rle.width == 3);
  CHECK(rle.counts == std::vector<uint32_t>{3, 2, 2, 2});
  CHECK(rle_counts_to_string(rle.counts) == "3220");
  CHECK(cv::countNonZero(rle_decode(rle) != (mask * 255)) == 0);
}

TEST_CASE("RLE strings: multi-character and negative deltas, as pycocotools encodes them") {
  // counts [40, 3, 5, 1]:
  //   40 = 0b01000: low 5 bits 8, more follows -> 8 | 0x20 = 40 -> '0' + 40 = 'X'; then 1 -> '1'
  //   3 -> '3', 5 -> '5'
  //   4th count as delta 1 - 3 = -2: low 5 bits 30 (0x1e, sign bit 0x10 set), rest -1 -> done:
  //   '0' + 30 = 'N'
  const std::vector<uint32_t> counts = {40, 3, 5, 1};
  CHECK(rle_counts_to_string(counts) == "X135N");
  CHECK(rle_counts_from_string("X135N") == counts);
  const Rle rle{7, 7, counts};
  CHECK(rle_encode(rle_decode(rle)).counts == counts);
}

TEST_CASE("RLE: a mask starting with foreground begins with a zero count, and random masks round trip") {
  cv::Mat mask(5, 4, CV_8U, cv::Scalar(0));
  mask.at<uint8_t>(0, 0) = 255;
  CHECK(rle_encode(mask).counts == std::vector<uint32_t>{0, 1, 19});

  cv::Mat random(37, 53, CV_8U);
  cv::randu(random, 0, 2);
  const Rle rle = rle_encode(random);
  const Rle back{rle.height, rle.width, rle_counts_from_string(rle_counts_to_string(rle.counts))};
  CHECK(back.counts == rle.counts);
  CHECK(cv::countNonZero(rle_decode(back) != (random * 255)) == 0);
}

TEST_CASE("RLE: bad input is rejected") {
  CHECK_THROWS_WITH(rle_decode(Rle{2, 2, {1, 2}}), Catch::Contains("cover 3 pixels"));
  CHECK_THROWS_WITH(rle_counts_from_string("3 2"), Catch::Contains("unexpected character ' '"));
  CHECK_THROWS_WITH(rle_counts_from_string("X"), Catch::Contains("ends inside a number"));
}
