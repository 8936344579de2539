#include "qa/dataset_scan.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "concurrency/parallel_for.h"
#include "eval/calibration_check.h"
#include "eval/penetration.h"
#include "geometry/se3.h"
#include "io/annotation_files.h"
#include "io/atomic_write.h"
#include "io/sequence.h"
#include "io/sequence_check.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/runner.h"
#include "qa/dataset_spread.h"
#include "qa/evidence_findings.h"
#include "qa/hand_shape.h"
#include "qa/hand_swap.h"
#include "qa/penetration_findings.h"
#include "qa/qa_frames.h"
#include "qa/scan_cache.h"
#include "qa/view_evidence.h"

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

namespace {

// The wrist of each hand per frame: MANO's translation, which moves with the wrist.
std::array<std::vector<std::optional<Eigen::Vector3d>>, 2> wrists(const pipeline::AnnotationPoses& poses) {
  std::array<std::vector<std::optional<Eigen::Vector3d>>, 2> out;
  for (std::size_t s = 0; s < 2; ++s)
    for (const auto& p : poses.hands[s]) out[s].push_back(p ? std::optional<Eigen::Vector3d>(p->tail<3>()) : std::nullopt);
  return out;
}

bool anyValue(const Series& s) { return std::any_of(s.begin(), s.end(), [](const auto& v) { return v.has_value(); }); }

// What the report plots: each track's depth residual, and the worst view's label joints and
// masks per frame.
void addSigns(const ViewEvidence& e, std::map<std::string, Series>& out) {
  for (const auto& [track, series] : e.depth_mm)
    if (anyValue(series)) out["depth_mm " + track] = series;
  const auto worstView = [](const auto& perView) {
    Series w;
    for (const auto& s : perView) {
      w.resize(std::max(w.size(), s.size()));
      for (std::size_t f = 0; f < s.size(); ++f)
        if (s[f] && (!w[f] || *s[f] > *w[f])) w[f] = s[f];
    }
    return w;
  };
  for (std::size_t side = 0; side < 2; ++side) {
    std::vector<Series> perView;
    for (const auto& v : e.joints_px) perView.push_back(v[side]);
    if (auto w = worstView(perView); anyValue(w)) out[std::string("label_joints_px ") + (side == 0 ? "right" : "left")] = std::move(w);
  }
  if (!e.mask_miss.empty())
    for (const auto& [track, unused] : e.mask_miss.front()) {
      std::vector<Series> perView;
      for (const auto& v : e.mask_miss) perView.push_back(v.at(track));
      if (auto w = worstView(perView); anyValue(w)) out["label_mask_miss " + track] = std::move(w);
    }
}

RecordingFindings scanOne(const fs::path& folder, const ScanOptions& options, std::optional<HandShape>* shape) {
  RecordingFindings r;
  r.path = folder;
  const auto load = io::loadSequence(folder);
  const io::Sequence* seq = load.sequence ? &*load.sequence : nullptr;
  for (const auto& p : load.problems) r.findings.push_back(fileFinding(p, seq));
  if (!seq) {
    if (r.findings.empty()) r.findings.push_back(fileFinding({(folder / "meta.yaml").string(), "cannot be read", -1}, nullptr));
    return r;
  }
  r.frames = seq->numFrames();
  for (const auto& o : seq->objects) r.tracks.push_back(o.id);
  for (const auto& side : seq->meta.mano_sides) r.tracks.push_back(side);
  for (const auto& c : seq->realsense) r.tracks.push_back(c.serial);
  r.tracks.push_back("recording");
  try {
    for (const auto& p : io::checkFrames(*seq, io::CheckDepth::Quick)) r.findings.push_back(fileFinding(p, seq));
    for (const auto& p : io::surveyAnnotations(*seq, io::CheckDepth::Headers).problems) r.findings.push_back(fileFinding(p, seq));
  } catch (const std::exception& e) {
    r.findings.push_back(fileFinding({folder.string(), e.what(), -1}, seq));
  }
  try {
    calibrationFindings(*seq, r.findings);
  } catch (const std::exception& e) {
    r.findings.push_back(fileFinding({folder.string(), std::string("calibration not checked: ") + e.what(), 0}, seq));
  }
  if (shape) *shape = recordingHandShape(*seq);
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
  const auto swaps = handSwaps(wrists(poses));
  for (const auto& f : swaps) r.findings.push_back(f);
  // What needs the meshes: the MANO model and the objects' fields (baked once per mesh, cached
  // as the joint stage's are) for penetration, the rendered scene for the depth and the label
  // masks; a recording without them is checked for the rest.
  std::optional<pipeline::SceneMeshes> scene;
  try {
    std::vector<std::string> skipped;
    scene.emplace(*seq, options.mano_dir, &skipped);
    for (const auto& why : skipped) r.notes.push_back("depth, masks and penetration measured without it: " + why);
    const eval::ObjectFields fields(*scene, options.cache_dir.empty() ? pipeline::defaultCacheDir() : options.cache_dir);
    eval::AnnotationSet set;
    set.present = true;
    set.poses = poses;
    const auto depth = eval::penetrationOf(set, *scene, fields.grids());
    for (int side = 0; side < 2; ++side) {
      const auto& d = depth[static_cast<std::size_t>(side)];
      for (auto& f : penetrationStretches(side == 0 ? "right" : "left", d)) r.findings.push_back(std::move(f));
      Series mm(d.size());
      for (std::size_t f = 0; f < d.size(); ++f)
        if (d[f]) mm[f] = *d[f] * 1000;
      if (std::any_of(mm.begin(), mm.end(), [](const auto& v) { return v.has_value(); })) r.signs[std::string("penetration_mm ") + (side == 0 ? "right" : "left")] = mm;
    }
  } catch (const std::exception& e) {
    r.notes.push_back(std::string("penetration not checked: ") + e.what());
  }
  // Every label file is read whole here: a release's users read them all, and the survey above
  // only samples their content.
  ViewEvidenceOptions vo;
  vo.threads = std::max(1, options.frame_threads);
  vo.cancel = options.cancel;
  const auto evidence = gatherViewEvidence(*seq, poses, scene ? &*scene : nullptr, vo);
  for (const auto& p : evidence.unreadable) r.findings.push_back(fileFinding(p, seq));
  if (!scene) r.notes.push_back("depth and label masks not checked: the scene's meshes cannot be read");
  auto explained = poseVsDepthFindings(evidence);
  for (const auto& f : explained) r.findings.push_back(f);
  addSigns(evidence, r.signs);
  explained.insert(explained.end(), swaps.begin(), swaps.end());
  for (auto& f : label2dFindings(*seq, evidence, explained)) r.findings.push_back(std::move(f));
  // The survey and the label reads can both name one file: once is enough.
  std::set<std::string> seen;
  std::erase_if(r.findings, [&](const Finding& f) { return f.kind == kind::kFile && !seen.insert(f.detail).second; });
  std::stable_sort(r.findings.begin(), r.findings.end(), [](const Finding& a, const Finding& b) { return a.score > b.score; });
  return r;
}

}  // namespace

RecordingFindings scanRecording(const fs::path& folder, const ScanOptions& options) { return scanOne(folder, options, nullptr); }

ScanResult scanRecordings(const std::vector<fs::path>& folders, const ScanOptions& options) {
  std::vector<std::optional<CachedScan>> slots(folders.size());
  std::vector<char> reused(folders.size(), 0);
  std::vector<std::string> cacheNotes(folders.size());
  std::atomic<int> done{0};
  const int n = static_cast<int>(folders.size());
  // Recordings side by side; a lone recording spreads its frames over the threads instead.
  const int threads = concurrency::threadsFor(options.threads);
  ScanOptions inner = options;
  inner.frame_threads = n < threads ? std::max(1, threads / std::max(1, n)) : 1;
  concurrency::parallelFor(n, threads, [&](int i) {
    const auto k = static_cast<std::size_t>(i);
    const auto fingerprint = recordingFingerprint(folders[k]);
    if (options.reuse)
      if (auto cached = readCachedScan(folders[k], fingerprint)) {
        slots[k] = std::move(cached);
        reused[k] = 1;
      }
    if (!slots[k]) {
      CachedScan scan;
      scan.recording = scanOne(folders[k], inner, &scan.shape);
      // A cancelled scan's recording is incomplete: neither kept nor remembered.
      if (options.cancel && options.cancel->load()) return;
      try {
        if (options.remember && scan.recording.frames > 0) writeCachedScan(folders[k], fingerprint, scan);
      } catch (const std::exception& e) {
        cacheNotes[k] = std::string("not remembered for the next scan: ") + e.what();
      }
      slots[k] = std::move(scan);
    }
    if (options.progress) options.progress(++done, n);
  }, options.cancel);
  ScanResult out;
  std::vector<std::optional<HandShape>> shapes;
  for (std::size_t k = 0; k < slots.size(); ++k) {
    if (!slots[k]) continue;
    out.recordings.push_back(std::move(slots[k]->recording));
    if (!cacheNotes[k].empty()) out.recordings.back().notes.push_back(cacheNotes[k]);
    shapes.push_back(slots[k]->shape);
    ++(reused[k] ? out.reused : out.scanned);
  }
  addHandShapeFindings(out.recordings, shapes);
  addDatasetSpreadFindings(out.recordings);
  rank(out.recordings);
  // The per-frame files, with the dataset's findings in them; a read-only dataset keeps none.
  if (options.remember)
    for (auto& r : out.recordings) {
      if (r.frames <= 0) continue;
      try {
        fs::create_directories(r.path / kQaFolder);
        io::writeFileAtomic(r.path / kQaFolder / kQaFramesFile, qaFramesCsv(r));
      } catch (const std::exception& e) {
        r.notes.push_back(std::string("qa_frames.csv not written: ") + e.what());
      }
    }
  return out;
}

}  // namespace hocap::qa
