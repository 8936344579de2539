#pragma once
// The stages' names as on the command line, in run.json and in the parameters' keys: one
// spelling for every file that names a stage (the order and the rest are in stage_table.h).
namespace hocap::pipeline::stage {

inline constexpr const char* kSegment = "segment";
inline constexpr const char* kHandDetect = "hand-detect";
inline constexpr const char* kHandTriangulate = "hand-triangulate";
inline constexpr const char* kObjectInit = "object-init";
inline constexpr const char* kObjectTrack = "object-track";
inline constexpr const char* kHandCalibrate = "hand-calibrate";
inline constexpr const char* kHandFit = "hand-fit";
inline constexpr const char* kJoint = "joint";
inline constexpr const char* kHololens = "hololens";
inline constexpr const char* kLabels = "labels";

}  // namespace hocap::pipeline::stage
