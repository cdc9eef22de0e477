#include "synth/synth_textures.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace rag6d {

cv::Scalar random_colour(Generator& rng) {
  const cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(rng.uniform(0, 180), rng.uniform(0, 255), rng.uniform(40, 255)));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

namespace {

// Blends `a` and `b` by the weights in `t` (CV_32F in [0, 1]).
cv::Mat blend(const cv::Scalar& a, const cv::Scalar& b, const cv::Mat& t) {
  cv::Mat out(t.size(), CV_8UC3);
  for (int y = 0; y < t.rows; ++y) {
    const float* w = t.ptr<float>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < t.cols; ++x)
      for (int c = 0; c < 3; ++c) o[x][c] = cv::saturate_cast<uint8_t>(a[c] + (b[c] - a[c]) * w[x]);
  }
  return out;
}

// Value noise in [0, 1]: random lattices of growing resolution, smoothly upsampled and summed with
// halving weights.
cv::Mat value_noise(int width, int height, Generator& rng) {
  cv::Mat sum = cv::Mat::zeros(height, width, CV_32F);
  const int octaves = static_cast<int>(rng.randint(2, 6));
  double cells = rng.uniform(2, 8), weight = 1, total = 0;
  for (int o = 0; o < octaves; ++o, cells *= 2, weight *= 0.5) {
    const int gw = std::max(2, static_cast<int>(cells)), gh = std::max(2, static_cast<int>(cells * height / width));
    cv::Mat lattice(gh, gw, CV_32F);
    for (int i = 0; i < lattice.rows; ++i)
      for (int j = 0; j < lattice.cols; ++j) lattice.at<float>(i, j) = static_cast<float>(rng.uniform());
    cv::Mat up;
    cv::resize(lattice, up, sum.size(), 0, 0, cv::INTER_CUBIC);
    sum += weight * up;
    total += weight;
  }
  sum /= total;
  cv::normalize(sum, sum, 0, 1, cv::NORM_MINMAX);
  return sum;
}

cv::Mat noise_texture(int width, int height, Generator& rng) {
  const cv::Mat t = value_noise(width, height, rng);
  // a three-colour ramp: first half a -> b, second half b -> c
  const cv::Scalar a = random_colour(rng), b = random_colour(rng), c = random_colour(rng);
  cv::Mat low, high, out;
  cv::Mat t_low = cv::min(t * 2, 1.0), t_high = cv::max(t * 2 - 1, 0.0);
  low = blend(a, b, t_low);
  high = blend(b, c, t_high);
  high.copyTo(low, t > 0.5);
  return low;
}

// Fills each pixel with f(x', y') where (x', y') are the pixel coordinates rotated by `angle`.
template <class F>
cv::Mat rotated_pattern(int width, int height, double angle, F f) {
  cv::Mat t(height, width, CV_32F);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < height; ++y) {
    float* row = t.ptr<float>(y);
    for (int x = 0; x < width; ++x) row[x] = static_cast<float>(f(c * x + s * y, -s * x + c * y));
  }
  return t;
}

cv::Mat stripes_texture(int width, int height, Generator& rng) {
  const double period = rng.uniform(6, 0.25 * std::max(width, height)), duty = rng.uniform(0.2, 0.8);
  const bool smooth = rng.uniform() < 0.4;
  const cv::Mat t = rotated_pattern(width, height, rng.uniform(0, M_PI), [&](double u, double) {
    const double phase = u / period - std::floor(u / period);
    return smooth ? 0.5 + 0.5 * std::sin(2 * M_PI * phase) : (phase < duty ? 1.0 : 0.0);
  });
  return blend(random_colour(rng), random_colour(rng), t);
}

cv::Mat checkers_texture(int width, int height, Generator& rng) {
  const double cell = rng.uniform(6, 0.2 * std::max(width, height));
  const cv::Mat t = rotated_pattern(width, height, rng.uniform(0, M_PI / 2), [&](double u, double v) {
    return (static_cast<long>(std::floor(u / cell)) + static_cast<long>(std::floor(v / cell))) & 1 ? 1.0 : 0.0;
  });
  return blend(random_colour(rng), random_colour(rng), t);
}

cv::Mat gradient_texture(int width, int height, Generator& rng) {
  cv::Mat t;
  if (rng.uniform() < 0.5) {
    const double extent = std::hypot(width, height);
    t = rotated_pattern(width, height, rng.uniform(0, 2 * M_PI), [&](double u, double) { return u / extent + 0.5; });
  } else {
    const double cx = rng.uniform(0, width), cy = rng.uniform(0, height), radius = rng.uniform(0.3, 1.2) * width;
    t = rotated_pattern(width, height, 0, [&](double x, double y) { return std::hypot(x - cx, y - cy) / radius; });
  }
  t = cv::min(cv::max(t, 0.0), 1.0);
  return blend(random_colour(rng), random_colour(rng), t);
}

cv::Point random_point(int width, int height, Generator& rng) {
  return {static_cast<int>(rng.uniform(-0.1, 1.1) * width), static_cast<int>(rng.uniform(-0.1, 1.1) * height)};
}

cv::Mat shapes_texture(int width, int height, Generator& rng) {
  cv::Mat out =
      rng.uniform() < 0.5 ? noise_texture(width, height, rng) : cv::Mat(height, width, CV_8UC3, random_colour(rng));
  const int count = static_cast<int>(rng.randint(10, 60));
  const int size = std::max(width, height);
  for (int i = 0; i < count; ++i) {
    const cv::Scalar colour = random_colour(rng);
    const int thickness = rng.uniform() < 0.6 ? cv::FILLED : static_cast<int>(rng.randint(1, 8));
    const cv::Point p = random_point(width, height, rng);
    switch (rng.randint(0, 4)) {
      case 0:
        cv::circle(out, p, static_cast<int>(rng.uniform(0.01, 0.15) * size), colour, thickness, cv::LINE_AA);
        break;
      case 1: {
        const cv::Size2f extent(rng.uniform(0.02, 0.3) * size, rng.uniform(0.02, 0.3) * size);
        cv::Point2f corners[4];
        cv::RotatedRect(p, extent, static_cast<float>(rng.uniform(0, 180))).points(corners);
        std::vector<cv::Point> polygon(corners, corners + 4);
        if (thickness == cv::FILLED)
          cv::fillConvexPoly(out, polygon, colour, cv::LINE_AA);
        else
          cv::polylines(out, polygon, true, colour, thickness, cv::LINE_AA);
        break;
      }
      case 2: {
        std::vector<cv::Point> polygon;
        for (int k = 0, n = static_cast<int>(rng.randint(3, 7)); k < n; ++k)
          polygon.push_back(p + cv::Point(static_cast<int>(rng.uniform(-0.15, 0.15) * size),
                                          static_cast<int>(rng.uniform(-0.15, 0.15) * size)));
        cv::fillPoly(out, std::vector<std::vector<cv::Point>>{polygon}, colour, cv::LINE_AA);
        break;
      }
      default:
        cv::line(out, p, random_point(width, height, rng), colour, static_cast<int>(rng.randint(1, 10)), cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace

cv::Mat procedural_texture(TextureKind kind, int width, int height, Generator& rng) {
  switch (kind) {
    case TextureKind::Noise:
      return noise_texture(width, height, rng);
    case TextureKind::Stripes:
      return stripes_texture(width, height, rng);
    case TextureKind::Checkers:
      return checkers_texture(width, height, rng);
    case TextureKind::Gradient:
      return gradient_texture(width, height, rng);
    case TextureKind::Shapes:
      return shapes_texture(width, height, rng);
  }
  return {};
}

cv::Mat random_texture(int width, int height, Generator& rng) {
  cv::Mat texture = procedural_texture(static_cast<TextureKind>(rng.randint(0, kTextureKinds)), width, height, rng);
  cv::Mat grain(texture.size(), CV_16SC3);
  cv::RNG local(rng.engine()());  // seeded from ours: OpenCV's global generator is shared by all threads
  local.fill(grain, cv::RNG::NORMAL, 0, rng.uniform(0, 6));
  cv::Mat noisy;
  cv::add(texture, grain, noisy, cv::noArray(), CV_8UC3);
  return noisy;
}

}  // namespace rag6d
