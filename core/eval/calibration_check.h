#pragma once
// A check of the rig's calibration from one frame's depth: every RealSense camera should see
// the table as the same plane, and two cameras' clouds should lie on each other where they
// overlap. A camera that was bumped after calibration stands out in both; everything fitted
// later (objects, hands) inherits its error, so this is the first thing to rule out.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/depth_points.h"
#include "io/sequence.h"

namespace hocap::eval {

struct CameraPlane {
  std::string serial;
  bool found = false;
  double angle_deg = 0;   // between this camera's table plane and the consensus plane
  double offset_mm = 0;   // distance of this camera's plane from the consensus at the table centre
  std::size_t inliers = 0;
};

struct CameraPair {
  std::string a, b;
  double median_mm = 0;  // a's points to the local plane of b's nearby points, where they overlap
  double overlap = 0;    // share of a's points with enough of b's within 1 cm
};

struct CalibrationCheck {
  std::vector<CameraPlane> planes;
  std::vector<CameraPair> pairs;
  std::vector<std::string> suspects;  // serials whose plane or pairs are off
  nlohmann::json toJson() const;
};

inline constexpr double kPlaneAngleLimitDeg = 1.0, kPlaneOffsetLimitMm = 4.0, kPairLimitMm = 5.0;

// views[i] with serials[i]; depth only (masks unused), cropped to HO-Cap's work volume.
CalibrationCheck checkCalibration(const std::vector<geometry::DepthView>& views, const std::vector<std::string>& serials);
// The check on one frame of a recording: every RealSense camera with extrinsics and a depth
// file there. Throws io::FormatError for a depth file that cannot be read.
CalibrationCheck checkCalibration(const io::Sequence& seq, int frame = 0);

}  // namespace hocap::eval
