#include "io/sequence_check.h"

#include <algorithm>
#include <set>

#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/npy.h"
#include "io/npz.h"
#include "io/layout_paths.h"

namespace hocap::io {
namespace {

std::set<std::string> listFolder(const std::filesystem::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    names.insert(it->path().filename().string());
  return names;
}

// Missing frames come in runs (a camera that dropped out): one problem per run, not per frame.
void reportMissingRuns(const std::vector<int>& missing, const std::filesystem::path& dir, const std::string& prefix,
                       const std::string& ext, const std::string& what, Problems& problems) {
  for (std::size_t i = 0; i < missing.size();) {
    std::size_t j = i;
    while (j + 1 < missing.size() && missing[j + 1] == missing[j] + 1) ++j;
    const auto first = dir / (prefix + frameId(missing[i]) + ext);
    if (i == j) problems.push_back({first.string(), what + " of frame " + std::to_string(missing[i]) + " is missing", missing[i]});
    else
      problems.push_back({first.string(), what + " of frames " + std::to_string(missing[i]) + ".." + std::to_string(missing[j]) +
                                              " is missing (" + std::to_string(j - i + 1) + " files)", missing[i]});
    i = j + 1;
  }
}

void checkImage(const std::filesystem::path& path, int frame, const Camera& cam, bool depth, CheckDepth how, Problems& problems) {
  try {
    const ImageProbe p = probeImage(path);
    if (p.width != cam.width || p.height != cam.height) {
      problems.push_back({path.string(), "image is " + std::to_string(p.width) + "x" + std::to_string(p.height) + ", camera " +
                                             cam.serial + " is " + std::to_string(cam.width) + "x" + std::to_string(cam.height), frame});
      return;
    }
    if (depth && (p.format != ImageFormat::Png || p.bitDepth != 16 || p.channels != 1)) {
      problems.push_back({path.string(), "depth must be a single-channel 16-bit PNG", frame});
      return;
    }
    if (how == CheckDepth::Decode) {
      if (depth) readDepthImage(path);
      else readColorImage(path);
    }
  } catch (const FormatError& e) {
    problems.push_back({e.file().string(), e.detail(), frame});
  }
}

void checkView(const Sequence& seq, const Camera& cam, CheckDepth how, Problems& problems) {
  const auto dir = seq.cameraDir(cam.serial);
  if (!std::filesystem::is_directory(dir)) return;  // reported by the loader
  const auto names = listFolder(dir);
  const bool hasDepth = cam.kind == CameraKind::RealSense;
  std::vector<int> missingColor, missingDepth;
  const int n = seq.numFrames();
  for (int f = 0; f < n; ++f) {
    const std::string id = frameId(f);
    const bool color = names.count("color_" + id + ".jpg") > 0;
    const bool depth = names.count("depth_" + id + ".png") > 0;
    if (!color) missingColor.push_back(f);
    if (hasDepth && !depth) missingDepth.push_back(f);
    const bool sampled = how != CheckDepth::Quick || f == 0 || f == n - 1;
    if (!sampled) continue;
    if (color) checkImage(seq.colorPath(cam.serial, f), f, cam, false, how, problems);
    if (hasDepth && depth) checkImage(seq.depthPath(cam.serial, f), f, cam, true, how, problems);
  }
  reportMissingRuns(missingColor, dir, "color_", ".jpg", "colour image", problems);
  reportMissingRuns(missingDepth, dir, "depth_", ".png", "depth image", problems);
}

struct KnownArray {
  std::string relative;
  std::vector<DType> dtypes;
  std::vector<long> shape;
  bool posesPv = false;  // (N,7) or (N,4,4)
};

std::vector<KnownArray> knownArrays(const Sequence& seq) {
  const long n = seq.numFrames();
  const long objects = static_cast<long>(seq.meta.object_ids.size());
  const std::vector<DType> f32{DType::Float32};
  return {
      {io::paths::kPosesO, f32, {objects, n, 7}},
      {io::paths::kPosesM, f32, {2, n, kManoPoseDim}},
      {io::paths::kPosesPv, {DType::Float32, DType::Float64}, {n, 7}, true},
      {io::paths::kPvRawPoses, {DType::Float32, DType::Float64}, {n, 7}, true},
      {io::paths::kRawJointsFile, f32, {2, n, kNumHandJoints, 3}},
      {io::paths::kTriangulatedJointsFile, f32, {2, n, kNumHandJoints, 3}},
      {io::paths::kHandFitPoses, f32, {2, n, kManoPoseDim}},
      {io::paths::kHandFitKeypointPoses, f32, {2, n, kManoPoseDim}},
      {io::paths::kHandFitJoints, f32, {2, n, kNumHandJoints, 3}},
      {io::paths::kHandFitKeypointJoints, f32, {2, n, kNumHandJoints, 3}},
      {io::paths::kFdMergedPoses, f32, {objects, n, 7}},
      {io::paths::kObjectTrackPoses, f32, {objects, n, 7}},
      {io::paths::kJointHandPoses, f32, {2, n, kManoPoseDim}},
      {io::paths::kJointObjectPoses, f32, {objects, n, 7}},
      {io::paths::kRefinedPvPoses, {DType::Float32, DType::Float64}, {n, 7}, true},
      {io::paths::kTruthPosesO, f32, {objects, n, 7}},
      {io::paths::kTruthPosesM, f32, {2, n, kManoPoseDim}},
      {io::paths::kTruthJoints, f32, {2, n, kNumHandJoints, 3}},
      {io::paths::kTruthPosesPv, {DType::Float32, DType::Float64}, {n, 7}, true},
  };
}

void surveyLabels(const Sequence& seq, CheckDepth how, AnnotationSurvey& out) {
  for (const auto& cam : seq.realsense) {
    const auto names = listFolder(seq.cameraDir(cam.serial));
    std::vector<int> present, missing;
    for (int f = 0; f < seq.numFrames(); ++f)
      (names.count("label_" + frameId(f) + ".npz") ? present : missing).push_back(f);
    if (present.empty()) continue;
    out.labelCounts[cam.serial] = static_cast<int>(present.size());
    reportMissingRuns(missing, seq.cameraDir(cam.serial), "label_", ".npz", "label file", out.problems);
    std::vector<int> sample = present;
    if (how != CheckDepth::Decode) sample = present.size() > 1 ? std::vector<int>{present.front(), present.back()} : present;
    for (int f : sample) {
      const auto path = seq.labelPath(cam.serial, f);
      try {
        const LabelFrame l = readLabelFrame(path, cam.height, cam.width);
        if (l.obj_poses.size() != seq.meta.object_ids.size())
          out.problems.push_back({path.string(), "label has " + std::to_string(l.obj_poses.size()) + " objects, meta lists " +
                                                     std::to_string(seq.meta.object_ids.size()), f});
      } catch (const FormatError& e) {
        out.problems.push_back({e.file().string(), e.detail(), f});
      }
    }
  }
}

void surveyHandmarks(const Sequence& seq, AnnotationSurvey& out) {
  const std::string rel = io::paths::kHandmarksFile;
  const auto path = seq.folder / rel;
  if (!std::filesystem::exists(path)) return;
  try {
    const NpzArchive z = readNpz(path);
    for (const auto& [key, a] : z.entries()) {
      out.shapes[rel + ":" + key] = a.shape;
      if (auto p = arrayProblem(a.dtype, a.itemsize, a.shape, {DType::Int64}, {2, seq.numFrames(), kNumHandJoints, 2}))
        out.problems.push_back({path.string(), key + ": " + *p});
    }
  } catch (const FormatError& e) {
    out.problems.push_back({e.file().string(), e.detail()});
  }
}

}  // namespace

Problems checkFrames(const Sequence& seq, CheckDepth how) {
  Problems problems;
  for (const auto& cam : seq.realsense) checkView(seq, cam, how, problems);
  if (seq.hololens) checkView(seq, *seq.hololens, how, problems);
  return problems;
}

AnnotationSurvey surveyAnnotations(const Sequence& seq, CheckDepth how) {
  AnnotationSurvey out;
  for (const auto& known : knownArrays(seq)) {
    const auto path = seq.folder / known.relative;
    if (!std::filesystem::exists(path)) continue;
    try {
      const NpyHeader h = readNpyHeader(path);
      out.shapes[known.relative] = h.shape;
      auto expected = known.shape;
      if (known.posesPv && h.shape.size() == 3) expected = {known.shape[0], 4, 4};
      if (auto p = arrayProblem(h.dtype, h.itemsize, h.shape, known.dtypes, expected))
        out.problems.push_back({path.string(), *p});
    } catch (const FormatError& e) {
      out.problems.push_back({e.file().string(), e.detail()});
    }
  }
  surveyHandmarks(seq, out);
  surveyLabels(seq, how, out);
  return out;
}

}  // namespace hocap::io
