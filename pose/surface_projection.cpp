#include "pose/surface_projection.h"

#include <algorithm>
#include <limits>

namespace rag6d {

void project_surface_points(const ObjectKeys& object, const Pose& pose, const Intrinsics& camera,
                            PointZBuffer& buffer) {
  buffer.width = camera.width;
  buffer.height = camera.height;
  const size_t pixels = size_t(camera.width) * camera.height;
  // One pixel more, where the points that land nowhere go, so that the splat has no branches
  // (whether a point is kept is a coin flip a branch predictor loses half the time).
  buffer.point.assign(pixels + 1, -1);
  buffer.depth.assign(pixels + 1, std::numeric_limits<float>::infinity());
  const int spare = int(pixels);
  const Eigen::Matrix3f R = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  // n . (p + R^T t) has the sign of the camera-frame normal . view ray (positive = facing away).
  const Eigen::Vector3f o = R.transpose() * t;
  const float fx = float(camera.fx), fy = float(camera.fy), cx = float(camera.cx) + 0.5f, cy = float(camera.cy) + 0.5f,
              width = float(camera.width), height = float(camera.height);
  const float r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2), r20 = R(2, 0),
              r21 = R(2, 1), r22 = R(2, 2), t0 = t[0], t1 = t[1], t2 = t[2], o0 = o[0], o1 = o[1], o2 = o[2];
  int* point = buffer.point.data();
  float* depth = buffer.depth.data();
  const float* points = object.points.data();
  const float* normals = object.normals.data();
  // In blocks of local arrays: the points' coordinates side by side, then branch-free arithmetic
  // on them (both loops vectorise; no heap memory per pose), then the z-buffer splat.
  constexpr int kBlock = 256;
  float px[kBlock], py[kBlock], pz[kBlock], nx[kBlock], ny[kBlock], nz[kBlock], zs[kBlock];
  int target[kBlock];
  const int64_t count = object.points.cols();
  for (int64_t first = 0; first < count; first += kBlock) {
    const int len = int(std::min<int64_t>(kBlock, count - first));
    const float* p = points + 3 * first;
    const float* n = normals + 3 * first;
    for (int i = 0; i < len; ++i) {
      px[i] = p[3 * i];
      py[i] = p[3 * i + 1];
      pz[i] = p[3 * i + 2];
      nx[i] = n[3 * i];
      ny[i] = n[3 * i + 1];
      nz[i] = n[3 * i + 2];
    }
    for (int i = 0; i < len; ++i) {
      const float x = r00 * px[i] + r01 * py[i] + r02 * pz[i] + t0;
      const float y = r10 * px[i] + r11 * py[i] + r12 * pz[i] + t1;
      const float z = r20 * px[i] + r21 * py[i] + r22 * pz[i] + t2;
      const float facing = nx[i] * (px[i] + o0) + ny[i] * (py[i] + o1) + nz[i] * (pz[i] + o2);
      const float inverse_z = 1.0f / z;
      // The pixel is floor(a) for a = f x / z + c + 0.5; floor(a) >= 0 and floor(a) < width are
      // a >= 0 and a < width, and floor is the truncation there (std::floor would not vectorise).
      const float a = fx * x * inverse_z + cx, b = fy * y * inverse_z + cy;
      // Behind the camera, facing away or outside the image (NaN compares false): not kept.
      const int keep = int(z > 0) & int(facing <= 0) & int(a >= 0) & int(b >= 0) & int(a < width) & int(b < height);
      // Clamped so that the conversion is defined for every point, kept or not.
      const int pixel =
          int(std::min(std::max(0.0f, b), height - 1)) * camera.width + int(std::min(std::max(0.0f, a), width - 1));
      target[i] = keep ? pixel : spare;
      zs[i] = z;
    }
    for (int i = 0; i < len; ++i) {  // the nearest point wins
      const int q = target[i];
      const bool nearer = zs[i] < depth[q];
      depth[q] = nearer ? zs[i] : depth[q];
      point[q] = nearer ? int(first + i) : point[q];
    }
  }
  buffer.point.pop_back();
  buffer.depth.pop_back();
  buffer.covered = int(std::count_if(buffer.point.begin(), buffer.point.end(), [](int j) { return j >= 0; }));
}

void fill_single_pixel_holes(PointZBuffer& buffer) {
  const int w = buffer.width, h = buffer.height;
  std::vector<int>& point = buffer.point;
  std::vector<float>& depth = buffer.depth;
  // Filled in place: a filled pixel's neighbours are all covered, so it never takes part in
  // another pixel's decision, and the result is that of the splat as it was.
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const int p = v * w + u;
      if (point[p] >= 0) continue;
      const int around[4] = {p - 1, p + 1, p - w, p + w};
      int nearest = -1;
      bool closed = true;
      for (int q : around) {
        closed = closed && point[q] >= 0;
        if (nearest < 0 || depth[q] < depth[nearest]) nearest = q;
      }
      if (!closed) continue;
      point[p] = point[nearest];
      depth[p] = depth[nearest];
      ++buffer.covered;
    }
}

}  // namespace rag6d
