#include <catch2/catch.hpp>
#include <random>

#include "pose/correspondence_distribution.h"
#include "pose/correspondence_sampling.h"

using namespace rag6d;

namespace {

QueryImage random_query(int height, int width, int dim, float scale, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, scale);
  QueryImage q;
  q.height = height;
  q.width = width;
  q.embeddings.resize(height * width, dim);
  for (Eigen::Index i = 0; i < q.embeddings.size(); ++i) q.embeddings.data()[i] = normal(rng);
  q.mask_logits = cv::Mat(height, width, CV_32F, cv::Scalar(2.0f));
  return q;
}

RowMatrixXf random_keys(int count, int dim, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  RowMatrixXf keys(count, dim);
  for (Eigen::Index i = 0; i < keys.size(); ++i) keys.data()[i] = normal(rng);
  return keys;
}

// logsumexp in double, one pixel at a time.
double reference_log_normaliser(const QueryImage& q, const RowMatrixXf& keys, int pixel) {
  const Eigen::VectorXd logits = (keys.cast<double>() * q.embeddings.row(pixel).transpose().cast<double>());
  const double max = logits.maxCoeff();
  return max + std::log((logits.array() - max).exp().sum());
}

}  // namespace

TEST_CASE("log-normalisers are exact and independent of the key chunk, even for huge logits", "[distribution]") {
  // Logits of order 1000 overflow a naive float exp; the running max keeps them exact.
  const QueryImage q = random_query(9, 7, 16, 40.0f, 1);
  const RowMatrixXf keys = random_keys(1000, 16, 2);
  std::vector<int> pixels(q.pixel_count());
  for (int p = 0; p < q.pixel_count(); ++p) pixels[p] = p;
  const Eigen::VectorXf chunked = log_sum_exp_over_keys(q, pixels, keys, 1.0f, 7);
  const Eigen::VectorXf whole = log_sum_exp_over_keys(q, pixels, keys, 1.0f, 4096);
  for (int p = 0; p < q.pixel_count(); ++p) {
    const double reference = reference_log_normaliser(q, keys, p);
    REQUIRE(reference > 100);  // exp overflows float above 88
    CHECK(chunked[p] == Approx(reference).epsilon(1e-5));
    CHECK(whole[p] == Approx(reference).epsilon(1e-5));
  }
}

TEST_CASE("log P(k|x) sums to one over the keys and non-finite pixels are unusable", "[distribution]") {
  QueryImage q = random_query(4, 5, 8, 1.0f, 3);
  q.embeddings(7, 2) = NAN;
  q.mask_logits.at<float>(1, 3) = NAN;  // pixel 8
  const RowMatrixXf keys = random_keys(300, 8, 4);
  const CorrespondenceDistribution distribution(q, keys, 64);
  for (int p = 0; p < q.pixel_count(); ++p) {
    INFO("pixel " << p);
    if (p == 7 || p == 8) {
      CHECK_FALSE(distribution.usable(p));
      continue;
    }
    REQUIRE(distribution.usable(p));
    double total = 0;
    for (int k = 0; k < distribution.key_count(); ++k) total += std::exp(distribution.log_prob(p, k));
    CHECK(total == Approx(1.0).epsilon(1e-5));
  }
  CHECK(distribution.mask_pixels(0.5f).size() == size_t(q.pixel_count() - 2));
}

TEST_CASE("the most likely key of a pixel is the arg-max of its logits", "[distribution]") {
  const QueryImage q = random_query(6, 6, 8, 1.0f, 5);
  const RowMatrixXf keys = random_keys(500, 8, 6);
  const CorrespondenceDistribution distribution(q, keys, 33);
  const std::vector<Correspondence> best = distribution.most_likely_keys({0, 5, 17, 35});
  for (const Correspondence& c : best) {
    Eigen::Index expected;
    (keys * q.embeddings.row(c.pixel).transpose()).maxCoeff(&expected);
    CHECK(c.key == expected);
  }
}

TEST_CASE("mask log-probabilities are stable for large logits", "[distribution]") {
  CHECK(log_sigmoid(0.0f) == Approx(std::log(0.5)));
  CHECK(log_sigmoid(-200.0f) == Approx(-200.0));
  CHECK(log_sigmoid(200.0f) == Approx(0.0).margin(1e-30));
}

TEST_CASE("sampled correspondences follow (P(k|x) p_mask(x))^alpha", "[distribution]") {
  // Two pixels, three keys, known probabilities.
  QueryImage q;
  q.height = 1;
  q.width = 2;
  q.embeddings.resize(2, 1);
  q.embeddings << 1.0f, -0.5f;
  q.mask_logits = cv::Mat(1, 2, CV_32F);
  q.mask_logits.at<float>(0, 0) = 1.0f;
  q.mask_logits.at<float>(0, 1) = -0.3f;
  RowMatrixXf keys(3, 1);
  keys << 0.0f, 1.0f, 2.0f;
  const CorrespondenceDistribution distribution(q, keys, 2);
  const double alpha = 1.5;
  Eigen::Matrix<double, 2, 3> expected;
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < 3; ++k)
      expected(p, k) =
          std::pow(std::exp(distribution.log_prob(p, k)) * std::exp(distribution.mask_log_prob(p, true)), alpha);
  expected /= expected.sum();
  const int n = 200000;
  const std::vector<Correspondence> drawn = sample_correspondences(distribution, {0, 1}, n, alpha, 11);
  Eigen::Matrix<double, 2, 3> frequency = Eigen::Matrix<double, 2, 3>::Zero();
  for (const Correspondence& c : drawn) frequency(c.pixel, c.key) += 1.0 / n;
  INFO("expected\n" << expected << "\nsampled\n" << frequency);
  CHECK((frequency - expected).cwiseAbs().maxCoeff() < 0.005);
  // Deterministic for a seed.
  const std::vector<Correspondence> again = sample_correspondences(distribution, {0, 1}, 1000, alpha, 11);
  CHECK(std::equal(again.begin(), again.end(), drawn.begin(), [](const Correspondence& a, const Correspondence& b) {
    return a.pixel == b.pixel && a.key == b.key;
  }));
}

TEST_CASE("sampled keys follow P(k|x)^alpha across key chunks and partial blocks of keys", "[distribution]") {
  // 300 keys in chunks of 100: each chunk is one full block of 64 keys and one partial block of 36.
  const QueryImage q = random_query(1, 2, 3, 0.7f, 5);
  const RowMatrixXf keys = random_keys(300, 3, 6);
  const CorrespondenceDistribution distribution(q, keys, 100);
  const double alpha = 1.5;
  const int pixel = 1, n = 400000;
  Eigen::VectorXd expected(keys.rows());
  for (int k = 0; k < keys.rows(); ++k) expected[k] = std::exp(alpha * distribution.log_prob(pixel, k));
  expected /= expected.sum();
  const std::vector<Correspondence> drawn = sample_correspondences(distribution, {pixel}, n, alpha, 3);
  Eigen::VectorXd frequency = Eigen::VectorXd::Zero(keys.rows());
  int other_pixels = 0;
  for (const Correspondence& c : drawn) {
    other_pixels += c.pixel != pixel;
    frequency[c.key] += 1.0 / n;
  }
  CHECK(other_pixels == 0);
  // Per key within 5 standard errors; no key without probability is drawn.
  for (int k = 0; k < keys.rows(); ++k) {
    INFO("key " << k << " expected " << expected[k] << " sampled " << frequency[k]);
    CHECK(std::abs(frequency[k] - expected[k]) <= 5 * std::sqrt(expected[k] / n) + 1e-9);
  }
}

TEST_CASE("down-sampling keeps every n-th pixel and divides the intrinsics to match", "[distribution]") {
  QueryImage q = random_query(7, 8, 4, 1.0f, 9);
  q.mask_logits.at<float>(6, 3) = -5.0f;
  const QueryImage small = down_sample(q, 3);
  REQUIRE(small.width == 3);
  REQUIRE(small.height == 3);
  CHECK(small.embeddings.row(2 * 3 + 1) == q.embeddings.row(6 * 8 + 3));
  CHECK(small.mask_logits.at<float>(2, 1) == -5.0f);
  const Intrinsics full{100, 120, 3.5, 4.0, 8, 7};
  const Intrinsics reduced = down_sample(full, 3);
  CHECK(reduced.width == 3);
  CHECK(reduced.height == 3);
  const Eigen::Vector3d point(12, -7, 300);
  CHECK((reduced.project(point) - full.project(point) / 3.0).norm() < 1e-12);
  CHECK_THROWS_WITH(down_sample(q, 0), Catch::Contains("factor must be >= 1"));
}
