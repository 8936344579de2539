#include "qa/dataset_scan.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "concurrency/parallel_for.h"
#include "eval/calibration_check.h"
#include "eval/penetration.h"
#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/sequence.h"
#include "io/sequence_check.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/runner.h"
#include "qa/penetration_findings.h"

namespace hocap::qa {
namespace fs = std::filesystem;

namespace {

// A file that cannot be read outranks any motion finding: nothing else about it can be trusted.
constexpr double kFileScore = 100;

bool isRecording(const fs::path& folder) { return fs::exists(folder / "meta.yaml") || fs::exists(folder / "meta.json"); }

// The camera folder a problem's file lies in, if any.
std::string serialOf(const io::Sequence& seq, const std::string& file) {
  const fs::path p = fs::path(file).lexically_normal();
  for (const auto& c : seq.realsense) {
    const auto dir = seq.cameraDir(c.serial).lexically_normal();
    const auto rel = p.lexically_relative(dir);
    if (!rel.empty() && *rel.begin() != "..") return c.serial;
  }
  return {};
}

Finding fileFinding(const io::Problem& problem, const io::Sequence* seq) {
  const int n = seq ? seq->numFrames() : 0;
  Finding f{kind::kFile, "recording", "", {0, n}, kFileScore, problem.file + ": " + problem.message};
  if (seq) {
    if (const auto serial = serialOf(*seq, problem.file); !serial.empty()) f.track = f.serial = serial;
  }
  if (problem.frame >= 0) f.frames = {problem.frame, problem.frame + 1};
  return f;
}

std::vector<std::optional<Eigen::Isometry3d>> handTrack(const std::vector<std::optional<hands::Pose51>>& poses) {
  std::vector<std::optional<Eigen::Isometry3d>> out(poses.size());
  for (std::size_t f = 0; f < poses.size(); ++f) {
    if (!poses[f]) continue;
    Eigen::Isometry3d world_from_hand = Eigen::Isometry3d::Identity();
    world_from_hand.linear() = geometry::rotationFromAxisAngle(poses[f]->head<3>());
    world_from_hand.translation() = poses[f]->tail<3>();
    out[f] = world_from_hand;
  }
  return out;
}

// A camera whose depth disagrees with the others on frame 0 (hocap eval's calibration check):
// scored as a jitter at the threshold times how far past its limit it is.
void calibrationFindings(const io::Sequence& seq, std::vector<Finding>& out) {
  const auto check = eval::checkCalibration(seq, 0);
  for (const auto& serial : check.suspects) {
    double worst = 1;
    std::ostringstream d;
    d.precision(3);
    for (const auto& p : check.planes)
      if (p.serial == serial && p.found) {
        worst = std::max({worst, p.angle_deg / eval::kPlaneAngleLimitDeg, p.offset_mm / eval::kPlaneOffsetLimitMm});
        d << "its table plane is " << p.angle_deg << " deg and " << p.offset_mm << " mm off the others'";
      }
    for (const auto& p : check.pairs)
      if ((p.a == serial || p.b == serial) && p.overlap > 0) worst = std::max(worst, p.median_mm / eval::kPairLimitMm);
    if (d.str().empty()) d << "its depth does not lie on the other cameras'";
    out.push_back({kind::kCalibration, serial, serial, {0, seq.numFrames()}, 12 * worst, d.str() + " (frame 0)"});
  }
}

}  // namespace

std::vector<fs::path> findRecordings(const std::vector<fs::path>& roots) {
  std::vector<fs::path> out;
  for (const auto& root : roots) {
    std::error_code ec;
    if (isRecording(root)) {
      out.push_back(root);
      continue;
    }
    if (!fs::is_directory(root, ec)) continue;
    for (fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end; it.increment(ec)) {
      if (!it->is_directory(ec)) continue;
      if (isRecording(it->path())) {
        out.push_back(it->path());
        it.disable_recursion_pending();  // a recording's own folders hold no recording
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

RecordingFindings scanRecording(const fs::path& folder, const ScanOptions& options) {
  RecordingFindings r;
  r.path = folder;
  const auto load = io::loadSequence(folder);
  const io::Sequence* seq = load.sequence ? &*load.sequence : nullptr;
  for (const auto& p : load.problems) r.findings.push_back(fileFinding(p, seq));
  if (!seq) {
    if (r.findings.empty()) r.findings.push_back(fileFinding({(folder / "meta.yaml").string(), "cannot be read", -1}, nullptr));
    return r;
  }
  try {
    for (const auto& p : io::checkFrames(*seq, io::CheckDepth::Quick)) r.findings.push_back(fileFinding(p, seq));
    for (const auto& p : io::surveyAnnotations(*seq, io::CheckDepth::Headers).problems) r.findings.push_back(fileFinding(p, seq));
  } catch (const std::exception& e) {
    r.findings.push_back(fileFinding({folder.string(), e.what(), -1}, seq));
  }
  // Every label file read whole: a release's users read them all, and the survey above only
  // samples their content.
  for (const auto& cam : seq->realsense)
    for (int f = 0; f < seq->numFrames(); ++f) {
      const auto label = seq->labelPath(cam.serial, f);
      if (!fs::exists(label)) continue;
      try {
        io::readLabelFrame(label, cam.height, cam.width);
      } catch (const std::exception& e) {
        r.findings.push_back(fileFinding({label.string(), e.what(), f}, seq));
      }
    }
  try {
    calibrationFindings(*seq, r.findings);
  } catch (const std::exception& e) {
    r.findings.push_back(fileFinding({folder.string(), std::string("calibration not checked: ") + e.what(), 0}, seq));
  }
  pipeline::AnnotationPoses poses;
  try {
    poses = pipeline::readReviewedPoses(*seq);
  } catch (const std::exception& e) {
    r.findings.push_back(fileFinding({(seq->processedDir()).string(), std::string("poses unreadable: ") + e.what(), -1}, seq));
    return r;
  }
  for (std::size_t k = 0; k < poses.objects.size() && k < seq->objects.size(); ++k)
    for (auto& f : poseJitter(seq->objects[k].id, poses.objects[k], options.jitter)) r.findings.push_back(std::move(f));
  for (int side = 0; side < 2; ++side)
    for (auto& f : poseJitter(side == 0 ? "right" : "left", handTrack(poses.hands[static_cast<std::size_t>(side)]), options.jitter))
      r.findings.push_back(std::move(f));
  // The survey and the label reads can both name one file: once is enough.
  // Hands inside objects: needs the meshes, the MANO model and the objects' fields (baked once
  // per mesh, cached as the joint stage's are); a recording without them is not checked for it.
  try {
    std::vector<std::string> skipped;
    const pipeline::SceneMeshes scene(*seq, {}, &skipped);
    for (const auto& why : skipped) r.notes.push_back("penetration measured without it: " + why);
    const eval::ObjectFields fields(scene, options.cache_dir.empty() ? pipeline::defaultCacheDir() : options.cache_dir);
    eval::AnnotationSet set;
    set.present = true;
    set.poses = poses;
    const auto depth = eval::penetrationOf(set, scene, fields.grids());
    for (int side = 0; side < 2; ++side)
      for (auto& f : penetrationStretches(side == 0 ? "right" : "left", depth[static_cast<std::size_t>(side)])) r.findings.push_back(std::move(f));
  } catch (const std::exception& e) {
    r.notes.push_back(std::string("penetration not checked: ") + e.what());
  }
  std::set<std::string> seen;
  std::erase_if(r.findings, [&](const Finding& f) { return f.kind == kind::kFile && !seen.insert(f.detail).second; });
  std::stable_sort(r.findings.begin(), r.findings.end(), [](const Finding& a, const Finding& b) { return a.score > b.score; });
  return r;
}

std::vector<RecordingFindings> scanRecordings(const std::vector<fs::path>& folders, const ScanOptions& options) {
  std::vector<std::optional<RecordingFindings>> slots(folders.size());
  std::atomic<int> done{0};
  const int n = static_cast<int>(folders.size());
  concurrency::parallelFor(n, concurrency::threadsFor(options.threads), [&](int i) {
    slots[static_cast<std::size_t>(i)] = scanRecording(folders[static_cast<std::size_t>(i)], options);
    if (options.progress) options.progress(++done, n);
  }, options.cancel);
  std::vector<RecordingFindings> out;
  for (auto& s : slots)
    if (s) out.push_back(std::move(*s));
  rank(out);
  return out;
}

}  // namespace hocap::qa
