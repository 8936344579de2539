// Stage `labels`: the final annotation files of a sequence, drawn from the annotated scene
// (the joint refinement's poses, else object-track's and hand-fit's). Per RealSense view and
// frame a label_XXXXXX.npz as HO-Cap releases it (hocap-format.md), and at the sequence root
// poses_o.npy, poses_m.npy and poses_pv.npy. Existing files are kept unless --overwrite is
// given: a HO-Cap download's released annotations are never lost (then they go to backup).
//
// What a label holds where the scene has nothing: an object without a pose in a frame gets an
// obj_poses matrix of -1 (the toolkit's "missing" value; its row keeps the shape the class
// arrays index) and is not drawn; an absent hand gets -1 joints. A 2D joint behind the camera
// or outside the image is -1 too, so that every non-negative value is a pixel of the image.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "geometry/rasterizer.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/object_list.h"
#include "concurrency/parallel_for.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/hand_joints.h"
#include "pipeline/stages.h"
#include "io/layout_paths.h"
#include "io/pose_tracks.h"

namespace hocap::pipeline {
namespace {

namespace fs = std::filesystem;


// obj_class_inds index the rows of hocap-objects.tsv; objects not in it follow it, in the
// sequence's object order (architecture.md, "Hands and labels").
void objectClasses(const io::Sequence& seq, std::vector<std::int64_t>& inds, std::vector<std::string>& names) {
  std::int64_t next = static_cast<std::int64_t>(io::hocapObjectClasses().size());
  for (const auto& o : seq.objects) {
    const auto i = io::hocapClassIndex(o.id);
    inds.push_back(i ? *i : next++);
    names.push_back(o.name.empty() ? o.id : o.name);
  }
}

// Half-open runs of frames as "a:b, c:d", for messages about many files.
std::string frameRuns(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    out += (out.empty() ? "" : ", ") + std::to_string(frames[i]) + ":" + std::to_string(frames[j] + 1);
    i = j + 1;
  }
  return out;
}

// A poses_pv file as (N,7) xyzw+t rows, -1 rows kept as -1 (unset frames), whichever of the
// two layouts (N,7) / (N,4,4) it has.
std::vector<float> pvRows(const fs::path& path, int N) {
  const auto a = io::readNpy(path);
  if (a.shape.size() == 2) {
    (void)io::readPosesPv(path, N);  // validates dtype and shape
    const auto d = a.asDoubles();
    return std::vector<float>(d.begin(), d.end());
  }
  const auto poses = io::readPosesPv(path, N);
  const auto d = a.asDoubles();
  std::vector<float> out(static_cast<std::size_t>(N) * 7, -1.0f);
  for (std::size_t f = 0; f < poses.size(); ++f)
    if (d[f * 16 + 15] == 1.0) io::poseToXyzwT(poses[f], out.data() + f * 7);
  return out;
}

// One RealSense view and the frames of the range whose label files this run writes.
struct LabelView {
  const io::Camera* camera;
  std::vector<int> frames;
};

struct RootFile {
  fs::path path;
  std::vector<std::size_t> shape;
  std::vector<float> values;  // this run's values for the frames of the range
  std::size_t leadingRows;    // objects or sides before the frame axis; 0: the frame axis comes first
};

class LabelsStage : public Stage {
 public:
  std::string name() const override { return stage::kLabels; }

  StageReport run(const StageContext& ctx) override {
    const auto& seq = *ctx.sequence;
    const int N = seq.numFrames();
    const int K = static_cast<int>(seq.objects.size());
    StageReport report;

    const AnnotationPoses poses = readAnnotationPoses(ctx);
    requirePoses(ctx, poses, K);
    report.inputs = poses.sources;
    const SceneMeshes scene(seq, ctx.mano_dir);
    for (const auto& p : scene.inputs()) report.inputs.push_back(p);
    if (seq.betas.size() != 10) report.failures.push_back({-1, "", "no MANO shape for the subject (calibration/mano): hands drawn with the mean shape"});

    std::vector<std::int64_t> classInds;
    std::vector<std::string> classNames;
    objectClasses(seq, classInds, classNames);
    if (K > 4) report.failures.push_back({-1, "", "more than 4 objects: seg_mask values from 5 on are the hands' as well (HO-Cap labels 1..4 objects)"});

    // Which label files this run writes: the range's, where none exist or with --overwrite.
    std::vector<LabelView> views;
    std::size_t kept = 0, toWrite = 0;
    for (const auto& cam : seq.realsense) {
      if (!cam.world_from_cam) {
        report.failures.push_back({-1, cam.serial, "no extrinsics for this camera: no labels"});
        continue;
      }
      LabelView v{&cam, {}};
      std::vector<int> existing;
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f)
        (!ctx.overwrite && fs::exists(labelPath(ctx, cam.serial, f)) ? existing : v.frames).push_back(f);
      if (!existing.empty()) {
        const std::string why = cam.serial + ": " + std::to_string(existing.size()) + " label files exist (frames " + frameRuns(existing) +
                                "), kept; --overwrite replaces them (the old ones go to processed/backup/labels/)";
        report.failures.push_back({-1, "", why});
        std::cerr << "labels: " << why << "\n";
      }
      kept += existing.size();
      toWrite += v.frames.size();
      views.push_back(std::move(v));
    }

    QualityTable q(name(), N);
    q.setUnit("mask_px", "px");
    q.setUnit("visible_views", "count");
    drawLabels(ctx, poses, scene, views, classInds, classNames, toWrite, report, q);
    if (ctx.cancelled()) return report;
    perFrameGaps(ctx, poses, report);

    // The root poses, in the release's layouts.
    std::vector<RootFile> roots;
    {
      RootFile o{ctx.root / io::paths::kPosesO, {static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, {}, static_cast<std::size_t>(K)};
      io::PoseTracks tracks(K, N);
      for (int k = 0; k < K; ++k)
        for (int f = 0; f < N; ++f)
          if (const auto& p = poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)]) tracks.set(k, f, *p);
      o.values = std::move(tracks.values());
      roots.push_back(std::move(o));
      RootFile m{ctx.root / io::paths::kPosesM, {2, static_cast<std::size_t>(N), 51}, {}, 2};
      m.values.assign(static_cast<std::size_t>(2) * N * 51, -1.0f);
      for (int s = 0; s < 2; ++s)
        for (int f = 0; f < N; ++f)
          if (const auto& p = poses.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)])
            for (int i = 0; i < 51; ++i) m.values[(static_cast<std::size_t>(s) * N + f) * 51 + static_cast<std::size_t>(i)] = static_cast<float>((*p)[i]);
      roots.push_back(std::move(m));
    }
    std::string pvSource;
    if (const auto refined = ctx.input(io::paths::kRefinedPvPoses); fs::exists(refined)) pvSource = refined.string();
    else if (const auto raw = ctx.input(io::paths::kPvRawPoses); fs::exists(raw)) {
      pvSource = raw.string();
      report.failures.push_back({-1, "hololens", "no refined HoloLens poses (" + std::string(io::paths::kRefinedPvPoses) + "; run the hololens stage): poses_pv.npy holds the raw ones of " + io::paths::kPvRawPoses});
    } else if (seq.hololens) {
      report.failures.push_back({-1, "hololens", std::string("no HoloLens poses (") + io::paths::kRefinedPvPoses + " or " + io::paths::kPvRawPoses + "): poses_pv.npy not written"});
    }
    if (!pvSource.empty()) {
      report.inputs.push_back(pvSource);
      roots.push_back({ctx.root / io::paths::kPosesPv, {static_cast<std::size_t>(N), 7}, pvRows(pvSource, N), 0});
    }
    std::vector<std::string> keptRoots, writtenRoots;
    for (auto& r : roots) {
      if (fs::exists(r.path) && !ctx.overwrite) {
        keptRoots.push_back(r.path.filename().string());
        const std::string why = r.path.string() + " exists, kept; --overwrite replaces it (the old one goes to processed/backup/labels/)";
        report.failures.push_back({-1, "", why});
        std::cerr << "labels: " << why << "\n";
        continue;
      }
      report.outputs.add(r.path, io::serializeNpy(io::NpyArray::from<float>(r.shape, mergeRange(ctx, r, report))));
      writtenRoots.push_back(r.path.filename().string());
    }

    report.parameters = {{"pose_sources", nlohmann::json::array()},
                         {"poses_pv_source", pvSource},
                         {"overwrite", ctx.overwrite},
                         {"labels_written", toWrite},
                         {"labels_kept", kept},
                         {"root_poses_written", writtenRoots},
                         {"root_poses_kept", keptRoots},
                         {"missing_object_pose", "obj_poses -1, not drawn"},
                         {"missing_joint", "-1 (2D: also behind the camera or outside the image)"},
                         {"betas", poses.betas}};
    for (const auto& s : poses.sources) report.parameters["pose_sources"].push_back(s.string());
    report.quality = std::move(q);
    return report;
  }

 private:
  // ctx.root mirrors the sequence folder (itself, or --workspace).
  static fs::path labelPath(const StageContext& ctx, const std::string& serial, int f) {
    return ctx.root / serial / ("label_" + io::frameId(f) + ".npz");
  }

  // Labels drawn without the objects (or the hands) would call their pixels background: the
  // stage stops and names the results it needs.
  static void requirePoses(const StageContext& ctx, const AnnotationPoses& poses, int K) {
    bool objects = K == 0, hands = false;
    for (const auto& s : poses.sources) {
      objects |= s.filename() == io::paths::kPosesO;
      hands |= s.filename() == io::paths::kPosesM;
    }
    std::string missing;
    if (!objects)
      missing += ctx.input(io::paths::kObjectTrackPoses).string() + " (run object-track) or " +
                 ctx.input(io::paths::kJointObjectPoses).string() + " (run joint)";
    if (!hands)
      missing += (missing.empty() ? "" : "; and ") + ctx.input(io::paths::kHandFitPoses).string() + " (run hand-fit) or " +
                 ctx.input(io::paths::kJointHandPoses).string() + " (run joint)";
    if (!missing.empty()) throw std::runtime_error("no pose results to draw: " + missing + " is missing");
  }

  // Frames outside a range run keep what the file had; a first run leaves them unset (-1).
  static std::vector<float> mergeRange(const StageContext& ctx, const RootFile& r, StageReport& report) {
    const int N = ctx.sequence->numFrames();
    const bool whole = ctx.frames.begin == 0 && ctx.frames.end == N;
    std::vector<float> out(r.values.size(), -1.0f);
    if (!whole && fs::exists(r.path)) {
      try {
        if (r.leadingRows == 0) out = pvRows(r.path, N);
        else {
          const auto a = io::readNpy(r.path);
          if (a.shape != r.shape || a.dtype != io::DType::Float32) throw io::FormatError(r.path, "shape " + a.shapeString() + " dtype " + a.dtypeString());
          out = a.values<float>();
        }
      } catch (const std::exception& e) {
        report.failures.push_back({-1, "", std::string("earlier file unreadable, its other frames are left unset: ") + e.what()});
        out.assign(r.values.size(), -1.0f);
      }
    }
    const std::size_t rows = std::max<std::size_t>(1, r.leadingRows);
    const std::size_t width = r.values.size() / (rows * static_cast<std::size_t>(std::max(1, N)));
    for (std::size_t row = 0; row < rows; ++row)
      for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
        const std::size_t at = (row * static_cast<std::size_t>(N) + static_cast<std::size_t>(f)) * width;
        std::copy_n(r.values.begin() + static_cast<std::ptrdiff_t>(at), width, out.begin() + static_cast<std::ptrdiff_t>(at));
      }
    return out;
  }

  // Frames where the scene lacks an object or a hand, once per frame and track.
  static void perFrameGaps(const StageContext& ctx, const AnnotationPoses& poses, StageReport& report) {
    const auto& seq = *ctx.sequence;
    for (int f = ctx.frames.begin; f < ctx.frames.end; ++f) {
      for (std::size_t k = 0; k < seq.objects.size(); ++k)
        if (!poses.objects[k][static_cast<std::size_t>(f)]) report.failures.push_back({f, seq.objects[k].id, "no object pose: obj_poses -1, not drawn"});
      for (int s = 0; s < 2; ++s)
        if (sideInSequence(seq, s) && !poses.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)])
          report.failures.push_back({f, kHandSides[s], "no MANO pose: joints -1, not drawn"});
    }
  }

  static void drawLabels(const StageContext& ctx, const AnnotationPoses& poses, const SceneMeshes& scene, const std::vector<LabelView>& views,
                         const std::vector<std::int64_t>& classInds, const std::vector<std::string>& classNames, std::size_t total,
                         StageReport& report, QualityTable& q) {
    const auto& seq = *ctx.sequence;
    const int F = ctx.frames.size();
    const int K = static_cast<int>(seq.objects.size());
    // [frame - begin][view]: the npz bytes (empty: kept or not drawn), and pixels per label.
    std::vector<std::vector<std::vector<std::byte>>> bytes(static_cast<std::size_t>(F), std::vector<std::vector<std::byte>>(views.size()));
    std::vector<std::vector<std::array<int, 7>>> counts(static_cast<std::size_t>(F), std::vector<std::array<int, 7>>(views.size()));
    std::vector<std::vector<char>> wanted(static_cast<std::size_t>(F), std::vector<char>(views.size(), 0));
    for (std::size_t v = 0; v < views.size(); ++v)
      for (int f : views[v].frames) wanted[static_cast<std::size_t>(f - ctx.frames.begin)][v] = 1;

    std::atomic<std::size_t> done{0};
    // One set of rasterizers per thread, made on its first frame.
    std::vector<std::vector<geometry::Rasterizer>> rasterSets(static_cast<std::size_t>(concurrency::slotsFor(F, ctx.threads)));
    const auto drawFrame = [&](int i, int slot) {
          auto& rasters = rasterSets[static_cast<std::size_t>(slot)];
          if (rasters.empty())
            for (const auto& v : views)
              rasters.emplace_back(geometry::PinholeCamera{v.camera->K, *v.camera->world_from_cam, v.camera->width, v.camera->height});
          const int f = ctx.frames.begin + i;
          const auto& want = wanted[static_cast<std::size_t>(i)];
          if (std::none_of(want.begin(), want.end(), [](char c) { return c != 0; })) return;
          // World joints once per frame, shared by the views.
          std::array<std::optional<hands::ManoOutput>, 2> posed;
          for (int s = 0; s < 2; ++s)
            if (const auto& p = poses.hands[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)]; p && scene.mano(s))
              posed[static_cast<std::size_t>(s)] = hands::forward(*scene.mano(s), *p, poses.betas);
          for (std::size_t v = 0; v < views.size(); ++v) {
            if (!want[v]) continue;
            const auto& cam = *views[v].camera;
            auto& r = rasters[v];
            r.clear();
            scene.draw(r, poses, f);
            io::LabelFrame l;
            l.cam_K = cam.K.cast<float>();
            const Eigen::Isometry3d camFromWorld = cam.world_from_cam->inverse();
            l.obj_poses.assign(static_cast<std::size_t>(K), io::RowMatrix4f::Constant(-1.0f));
            for (int k = 0; k < K; ++k)
              if (const auto& p = poses.objects[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)])
                l.obj_poses[static_cast<std::size_t>(k)] = (camFromWorld * *p).matrix().cast<float>();
            for (int s = 0; s < 2; ++s) {
              if (!posed[static_cast<std::size_t>(s)]) continue;
              const auto& joints = posed[static_cast<std::size_t>(s)]->joints21;
              for (int j = 0; j < io::kNumHandJoints; ++j) {
                const Eigen::Vector3d pc = camFromWorld * Eigen::Vector3d(joints.row(j).transpose());
                l.hand_joints_3d[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = pc.cast<float>();
                if (pc.z() <= 0) continue;
                const Eigen::Vector3d uv = r.camera().projectCam(pc);
                const long u = std::lround(uv.x()), w = std::lround(uv.y());
                if (u < 0 || w < 0 || u >= cam.width || w >= cam.height) continue;
                l.hand_joints_2d[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] << u, w;
              }
            }
            l.seg_mask = r.labels();
            l.obj_class_inds = classInds;
            l.obj_class_names = classNames;
            auto& c = counts[static_cast<std::size_t>(i)][v];
            for (int y = 0; y < l.seg_mask.rows; ++y) {
              const auto* row = l.seg_mask.ptr<std::uint8_t>(y);
              for (int x = 0; x < l.seg_mask.cols; ++x)
                if (row[x] < 7) ++c[row[x]];
            }
            bytes[static_cast<std::size_t>(i)][v] = io::serializeLabelFrame(l, labelPath(ctx, cam.serial, f));
            const std::size_t n = ++done;
            if (ctx.progress) ctx.progress(static_cast<int>(n), static_cast<int>(total), "drawing labels");
          }
    };
    concurrency::parallelFor(F, ctx.threads, drawFrame, ctx.cancel);
    if (ctx.cancelled()) return;

    // Outputs and quality in (frame, view) order, whatever the threads did first.
    for (int i = 0; i < F; ++i) {
      const int f = ctx.frames.begin + i;
      std::array<double, 7> px{};
      std::array<int, 7> seen{};
      bool any = false;
      for (std::size_t v = 0; v < views.size(); ++v) {
        auto& b = bytes[static_cast<std::size_t>(i)][v];
        if (!wanted[static_cast<std::size_t>(i)][v]) continue;
        report.outputs.add(labelPath(ctx, views[v].camera->serial, f), std::move(b));
        any = true;
        for (int l = 1; l < 7; ++l) {
          px[static_cast<std::size_t>(l)] += counts[static_cast<std::size_t>(i)][v][static_cast<std::size_t>(l)];
          seen[static_cast<std::size_t>(l)] += counts[static_cast<std::size_t>(i)][v][static_cast<std::size_t>(l)] > 0;
        }
      }
      if (!any) continue;
      for (int l = 1; l < 7; ++l) {
        std::string track;
        if (l <= std::min(K, 4)) track = seq.objects[static_cast<std::size_t>(l - 1)].id;
        else if (l >= 5 && sideInSequence(seq, l - 5)) track = kHandSides[l - 5];
        if (track.empty()) continue;
        q.set(track, "mask_px", f, px[static_cast<std::size_t>(l)]);
        q.set(track, "visible_views", f, seen[static_cast<std::size_t>(l)]);
      }
    }
  }
};

}  // namespace

std::unique_ptr<Stage> makeLabelsStage() { return std::make_unique<LabelsStage>(); }

}  // namespace hocap::pipeline
