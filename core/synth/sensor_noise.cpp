#include "synth/sensor_noise.h"

#include <cmath>
#include <random>

namespace hocap::synth {

std::uint64_t streamSeed(std::uint64_t seed, int frame, int view, int purpose) {
  // splitmix64 over the packed key: well-mixed seeds for neighbouring keys.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + (static_cast<std::uint64_t>(frame) << 20) +
                    (static_cast<std::uint64_t>(view) << 8) + static_cast<std::uint64_t>(purpose);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

cv::Mat cleanDepth(const cv::Mat& depthM) {
  cv::Mat mm;
  depthM.convertTo(mm, CV_16UC1, 1000.0);
  return mm;
}

cv::Mat noisyDepth(const cv::Mat& d, const geometry::PinholeCamera& cam, const NoiseModel& n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::uniform_real_distribution<double> uni(0, 1);
  cv::Mat out(d.size(), CV_16UC1, cv::Scalar(0));
  const double fx = cam.K(0, 0), fy = cam.K(1, 1);
  for (int v = 0; v < d.rows; ++v) {
    const float* row = d.ptr<float>(v);
    auto* o = out.ptr<std::uint16_t>(v);
    for (int u = 0; u < d.cols; ++u) {
      const float z = row[u];
      if (z <= 0) continue;
      // Edges: a neighbour much nearer or farther, or missing.
      bool edge = false;
      float zx = 0, zy = 0;
      if (u > 0 && u + 1 < d.cols && v > 0 && v + 1 < d.rows) {
        const float l = row[u - 1], r = row[u + 1], t = d.ptr<float>(v - 1)[u], b = d.ptr<float>(v + 1)[u];
        for (float q : {l, r, t, b}) edge |= q <= 0 || std::abs(q - z) > n.edge_jump_m;
        zx = (r - l) / 2;
        zy = (b - t) / 2;
      } else {
        edge = true;
      }
      if (edge && uni(rng) < n.edge_hole_fraction) continue;
      if (!edge) {
        // Surface normal from the depth gradient; cos of the angle to the viewing ray.
        const double dzdx = zx * fx / z, dzdy = zy * fy / z;  // per unit of lateral distance
        const double cosView = 1.0 / std::sqrt(1 + dzdx * dzdx + dzdy * dzdy);
        if (cosView < n.grazing_cos && uni(rng) < n.grazing_hole_fraction) continue;
      }
      const double sigmaMm = n.depth_sigma_base_mm + n.depth_sigma_quad_mm * z * z;
      const double mm = z * 1000.0 + sigmaMm * gauss(rng);
      o[u] = static_cast<std::uint16_t>(std::clamp(std::lround(mm), 0L, 65535L));
    }
  }
  return out;
}

void addColorNoise(cv::Mat& bgr, const NoiseModel& n, std::uint64_t seed) {
  if (n.color_sigma <= 0) return;
  cv::Mat noise(bgr.size(), CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, n.color_sigma);
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  f += noise;
  f.convertTo(bgr, CV_8UC3);
}

}  // namespace hocap::synth
