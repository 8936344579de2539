#pragma once
// RealSense-like sensor noise, each parameter documented and settable (`--noise realistic`
// uses these defaults; `--noise clean` skips them): depth sigma = a + b z^2, holes at depth
// edges and on grazing surfaces, millimetre quantisation, colour noise.
#include <cstdint>
#include <opencv2/core.hpp>

#include "geometry/pinhole_camera.h"

namespace hocap::synth {

struct NoiseModel {
  double depth_sigma_base_mm = 0.5;     // a: sigma at zero range
  double depth_sigma_quad_mm = 1.5;     // b: mm per m^2 of range (stereo error grows as z^2)
  double edge_hole_fraction = 0.6;      // of pixels at a depth discontinuity
  double edge_jump_m = 0.02;            // what counts as a discontinuity to a 4-neighbour
  double grazing_cos = 0.25;            // surfaces seen more obliquely than this (cos) ...
  double grazing_hole_fraction = 0.5;   // ... lose this fraction of their pixels
  double color_sigma = 4.0;             // per channel, 8-bit units
};

// depth: CV_32FC1 metres (0 = nothing) in; CV_16UC1 millimetres out (0 = invalid).
cv::Mat noisyDepth(const cv::Mat& depthM, const geometry::PinholeCamera& camera, const NoiseModel& noise, std::uint64_t seed);
cv::Mat cleanDepth(const cv::Mat& depthM);
void addColorNoise(cv::Mat& bgr, const NoiseModel& noise, std::uint64_t seed);

// A seed for one (recording, frame, view, purpose): results do not depend on thread order.
std::uint64_t streamSeed(std::uint64_t seed, int frame, int view, int purpose);

}  // namespace hocap::synth
