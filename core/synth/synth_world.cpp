#include "concurrency/parallel_for.h"
#include "synth/synth_world.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "geometry/rasterizer.h"
#include "geometry/se3.h"
#include "hands/mano_forward.h"
#include "hands/mano_model.h"
#include "io/utc_time.h"
#include "io/annotation_files.h"
#include "io/atomic_write.h"
#include "io/calibration.h"
#include "io/image_io.h"
#include "io/npz.h"
#include "io/pose_text.h"
#include "io/sequence.h"
#include "io/sequence_meta.h"
#include "synth/object_catalog.h"
#include "synth/rig.h"
#include "synth/scene_script.h"
#include "synth/standin_hand.h"
#include "io/layout_paths.h"

namespace hocap::synth {
namespace {

using Iso = Eigen::Isometry3d;
constexpr std::array<double, 10> kBetas = {0.6, -0.4, 0.3, 0.1, -0.2, 0.05, 0.0, 0.1, -0.05, 0.02};
enum Purpose { kColorNoise = 1, kDepthNoise, kMask, kPose, kMarks, kHolo };

struct World {
  std::vector<SynthObject> objects;
  std::array<std::optional<hands::ManoModel>, 2> hands;
  std::vector<RigCamera> rig;
  geometry::PinholeCamera pv;
  std::vector<Iso> pvPoses;
  std::vector<SceneFrame> frames;
  io::TriangleMesh table;
  cv::Mat tableTexture;
  std::vector<Eigen::Vector3f> skin[2];
};

io::TriangleMesh tableMesh() {
  io::TriangleMesh t;
  t.vertices = {{-0.6f, -0.35f, 0.f}, {0.6f, -0.35f, 0.f}, {0.6f, 0.35f, 0.f}, {-0.6f, 0.35f, 0.f}};
  t.faces = {{0, 1, 2}, {0, 2, 3}};
  t.uvs = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
  return t;
}

cv::Mat woodTexture() {
  cv::Mat tex(350, 600, CV_8UC3);
  for (int y = 0; y < tex.rows; ++y)
    for (int x = 0; x < tex.cols; ++x) {
      const double grain = 0.5 + 0.5 * std::sin(x * 0.09 + 3 * std::sin(y * 0.02));
      tex.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(70 + 25 * grain), static_cast<uchar>(110 + 30 * grain), static_cast<uchar>(150 + 30 * grain));
    }
  return tex;
}

std::vector<Eigen::Vector3f> shadedSkin(const hands::ManoOutput& out, const hands::ManoModel& m, const Eigen::Vector3d& light) {
  std::vector<Eigen::Vector3d> n(hands::kManoVertices, Eigen::Vector3d::Zero());
  for (Eigen::Index i = 0; i < m.faces.rows(); ++i) {
    const Eigen::Vector3d a = out.vertices.row(m.faces(i, 0)), b = out.vertices.row(m.faces(i, 1)), c = out.vertices.row(m.faces(i, 2));
    const Eigen::Vector3d fn = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) n[static_cast<std::size_t>(m.faces(i, k))] += fn;
  }
  std::vector<Eigen::Vector3f> colors(hands::kManoVertices);
  const Eigen::Vector3d skin(120, 150, 205);  // BGR
  for (int v = 0; v < hands::kManoVertices; ++v) {
    const double lambert = std::max(0.0, n[static_cast<std::size_t>(v)].normalized().dot(light));
    colors[static_cast<std::size_t>(v)] = (skin * (0.45 + 0.55 * lambert)).cast<float>();
  }
  return colors;
}

// Two clicks inside the object's mask: its deepest interior point, then the deepest one at
// least 15 px away from the first, as an annotator clicks well inside an object.
std::vector<std::array<int, 3>> promptClicks(const cv::Mat& mask) {
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 3);
  cv::Point a, b;
  double va;
  cv::minMaxLoc(dist, nullptr, &va, nullptr, &a);
  cv::circle(dist, a, 15, 0, cv::FILLED);
  cv::minMaxLoc(dist, nullptr, nullptr, nullptr, &b);
  return {{a.x, a.y, 1}, {b.x, b.y, 1}};
}

void writeCalibration(const World& w, const std::filesystem::path& root) {
  writeRigCalibration(root / io::paths::kCalibration, w.rig, w.pv, std::vector<double>(kBetas.begin(), kBetas.end()));
}

void writeModels(const World& w, const std::filesystem::path& root) {
  for (const auto& o : w.objects) {
    const auto dir = root / "models" / o.id;
    io::writeObj(dir / "cleaned_mesh_10000.obj", o.mesh);
    io::writeObj(dir / "textured_mesh.obj", o.mesh, "textured_mesh_0.png");
    std::vector<unsigned char> png;
    cv::imencode(".png", o.texture, png);
    io::writeFileAtomic(dir / "textured_mesh_0.png", std::as_bytes(std::span<const unsigned char>(png)));
  }
}

}  // namespace

std::string sequenceNameForSeed(std::uint64_t seed) {
  const std::time_t base = 1698249600;  // 2023-10-25 16:00 UTC, within HO-Cap's capture dates
  const std::time_t t = base + static_cast<std::time_t>((seed * 7919) % (86400ULL * 20));
  return io::utcText(std::chrono::system_clock::from_time_t(t), io::kFolderStamp);
}

SynthResult generateSynthetic(const SynthOptions& opt, const std::function<void(int, int)>& progress, const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  if (opt.objects < 1 || opt.objects > 4) throw std::invalid_argument("--objects must be 1 to 4");
  if (opt.frames < 1) throw std::invalid_argument("--frames must be at least 1");
  if (!opt.right && !opt.left) throw std::invalid_argument("at least one hand is needed");
  const int N = opt.frames;
  World w;
  w.rig = makeHocapRig();
  w.pv = hololensCamera();
  w.pvPoses = hololensTrajectory(N, opt.seed);
  // Objects: the catalog shuffled by the seed.
  auto kinds = availableObjectKinds();
  std::mt19937_64 rng(opt.seed);
  std::shuffle(kinds.begin(), kinds.end(), rng);
  if (static_cast<int>(kinds.size()) < opt.objects) throw std::runtime_error("not enough object meshes installed for --objects");
  for (int i = 0; i < opt.objects; ++i)
    w.objects.push_back(makeSynthObject(i == 0 && opt.hard_case == HardCase::Thin ? "plate" : kinds[static_cast<std::size_t>(i)], i));

  const auto root = opt.out;
  const auto seq = root / "subject_1" / sequenceNameForSeed(opt.seed);
  std::filesystem::create_directories(seq);
  // The stand-in hand goes through MANO's file layout and loader, as a user's MANO would.
  for (int s = 0; s < 2; ++s) {
    const auto side = s == 0 ? hands::HandSide::Right : hands::HandSide::Left;
    const auto path = root / "mano_models" / (s == 0 ? "MANO_RIGHT.pkl" : "MANO_LEFT.pkl");
    writeManoPickle(path, makeStandinHand(side));
    if ((s == 0 && opt.right) || (s == 1 && opt.left)) w.hands[static_cast<std::size_t>(s)] = hands::loadManoModel(path, side);
  }
  const std::array<const hands::ManoModel*, 2> models{w.hands[0] ? &*w.hands[0] : nullptr, w.hands[1] ? &*w.hands[1] : nullptr};
  w.frames = scriptScene(w.objects, models, kBetas, {N, opt.right, opt.left, opt.seed, opt.hard_case});
  const io::TriangleMesh occluder = occluderMesh();
  const std::vector<Eigen::Vector3f> occluderColours(occluder.vertices.size(), Eigen::Vector3f(170, 190, 225));  // skin-like, BGR
  w.table = tableMesh();
  w.tableTexture = woodTexture();

  writeCalibration(w, root);
  writeModels(w, root);
  io::SequenceMeta meta;
  meta.num_frames = N;
  for (const auto& o : w.objects) meta.object_ids.push_back(o.id);
  if (opt.right) meta.mano_sides.push_back("right");
  if (opt.left) meta.mano_sides.push_back("left");
  meta.task_id = "1";
  meta.subject_id = "subject_1";
  for (const auto& c : w.rig) meta.rs_serials.push_back(c.serial);
  meta.hl_serial = kHololensSerial;
  meta.pv_width = w.pv.width;
  meta.pv_height = w.pv.height;
  meta.extrinsics = "extrinsics_20231014.yaml";
  io::writeMetaYaml(seq / "meta.yaml", meta);

  const int K = opt.objects;
  const int V = static_cast<int>(w.rig.size());
  const auto isBad = [&](int f) { return opt.bad_stretch && f >= opt.bad_stretch->first && f < opt.bad_stretch->second; };
  // Per serial (2, N, 21, 2); each frame's worker writes only its own slots.
  std::vector<std::int64_t> handmarks(static_cast<std::size_t>(V) * 2 * N * 21 * 2, -1);
  std::vector<float> posesO(static_cast<std::size_t>(K) * N * 7), posesM(2 * static_cast<std::size_t>(N) * 51, -1.f),
      joints(2 * static_cast<std::size_t>(N) * 21 * 3, -1.f);
  std::vector<cv::Mat> firstLabels(static_cast<std::size_t>(V));
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.4, 1.0).normalized();
  std::atomic<int> done{0};

  auto renderFrame = [&](int f) {
    const auto& sf = w.frames[static_cast<std::size_t>(f)];
    std::array<std::optional<hands::ManoOutput>, 2> handOut;
    std::array<std::vector<Eigen::Vector3f>, 2> handVerts, handColors;
    std::vector<Eigen::Vector3i> handFaces;
    for (int s = 0; s < 2; ++s) {
      if (!sf.hands[static_cast<std::size_t>(s)]) continue;
      const auto& m = *w.hands[static_cast<std::size_t>(s)];
      handOut[static_cast<std::size_t>(s)] = hands::forward(m, *sf.hands[static_cast<std::size_t>(s)], kBetas);
      const auto& out = *handOut[static_cast<std::size_t>(s)];
      for (int v = 0; v < hands::kManoVertices; ++v) handVerts[static_cast<std::size_t>(s)].push_back(out.vertices.row(v).cast<float>().transpose());
      handColors[static_cast<std::size_t>(s)] = shadedSkin(out, m, light);
      if (handFaces.empty())
        for (Eigen::Index i = 0; i < m.faces.rows(); ++i) handFaces.emplace_back(m.faces(i, 0), m.faces(i, 1), m.faces(i, 2));
      for (int j = 0; j < 21; ++j)
        for (int k = 0; k < 3; ++k) joints[((static_cast<std::size_t>(s) * N + f) * 21 + j) * 3 + k] = static_cast<float>(out.joints21(j, k));
      for (int k = 0; k < 51; ++k) posesM[(static_cast<std::size_t>(s) * N + f) * 51 + k] = static_cast<float>((*sf.hands[static_cast<std::size_t>(s)])[k]);
    }
    for (int i = 0; i < K; ++i) {
      std::array<double, 7> p;
      geometry::toXyzwT(sf.objects[static_cast<std::size_t>(i)], p);
      for (int k = 0; k < 7; ++k) posesO[(static_cast<std::size_t>(i) * N + f) * 7 + k] = static_cast<float>(p[static_cast<std::size_t>(k)]);
    }
    auto drawScene = [&](geometry::Rasterizer& r) {
      geometry::RenderMesh table{&w.table.vertices, &w.table.faces};
      table.uvs = &w.table.uvs;
      table.texture = &w.tableTexture;
      table.label = 0;
      r.draw(table);
      for (int i = 0; i < K; ++i) {
        const auto& o = w.objects[static_cast<std::size_t>(i)];
        geometry::RenderMesh m{&o.mesh.vertices, &o.mesh.faces, sf.objects[static_cast<std::size_t>(i)], static_cast<std::uint8_t>(i + 1)};
        m.uvs = &o.mesh.uvs;
        m.texture = &o.texture;
        r.draw(m);
      }
      if (sf.occluder) {
        // Label 0: it is nothing the masks or the detectors know, only in the way.
        geometry::RenderMesh m{&occluder.vertices, &occluder.faces, *sf.occluder, 0};
        m.colors = &occluderColours;
        r.draw(m);
      }
      for (int s = 0; s < 2; ++s) {
        if (!handOut[static_cast<std::size_t>(s)]) continue;
        geometry::RenderMesh m{&handVerts[static_cast<std::size_t>(s)], &handFaces, Iso::Identity(), static_cast<std::uint8_t>(5 + s)};
        m.colors = &handColors[static_cast<std::size_t>(s)];
        r.draw(m);
      }
    };
    for (int v = 0; v < V; ++v) {
      const auto& cam = w.rig[static_cast<std::size_t>(v)];
      geometry::Rasterizer r(cam.camera);
      r.clear(cv::Vec3b(40, 40, 40));
      drawScene(r);
      cv::Mat color = r.color().clone();
      if (opt.realistic) addColorNoise(color, opt.noise, streamSeed(opt.seed, f, v, kColorNoise));
      const auto dir = seq / cam.serial;
      io::writeColorJpeg(dir / ("color_" + io::frameId(f) + ".jpg"), color, 90);
      io::writeDepthPng(dir / ("depth_" + io::frameId(f) + ".png"),
                        opt.realistic ? noisyDepth(r.depth(), cam.camera, opt.noise, streamSeed(opt.seed, f, v, kDepthNoise)) : cleanDepth(r.depth()));
      io::writeMaskPng(seq / io::paths::kTruthMasks / cam.serial / ("mask_" + io::frameId(f) + ".png"), r.labels());
      const bool bad = isBad(f);
      io::writeMaskPng(seq / io::paths::kSam2Masks / cam.serial / "mask" / ("mask_" + io::frameId(f) + ".png"),
                       simulateSam2Mask(r.labels(), K, opt.detectors, bad, streamSeed(opt.seed, f, v, kMask)));
      if (f == 0) {
        firstLabels[static_cast<std::size_t>(v)] = r.labels().clone();
        io::writeMaskPng(seq / io::paths::kInitMasks / cam.serial / ("mask_" + io::frameId(f) + ".png"), r.labels().mul(r.labels() <= K, 1.0 / 255));
      }
      const Iso camFromWorld = cam.camera.camFromWorld();
      for (int i = 0; i < K; ++i) {
        const int pixels = cv::countNonZero(r.labels() == i + 1);
        const auto est = simulateObjectPose(camFromWorld * sf.objects[static_cast<std::size_t>(i)], pixels, opt.detectors, bad,
                                            streamSeed(opt.seed, f, v, kPose + 16 * i));
        io::writeFileAtomic(seq / io::paths::kFdPoseSolver / w.objects[static_cast<std::size_t>(i)].id / "ob_in_cam" / cam.serial / (io::frameId(f) + ".txt"),
                            io::formatPoseText(est));
      }
      // 2D landmarks: projected joints, visible where nothing nearer covers them.
      Keypoints2d truth{};
      Visibility visible{};
      std::array<bool, 2> present{handOut[0].has_value(), handOut[1].has_value()};
      for (int s = 0; s < 2; ++s) {
        if (!present[static_cast<std::size_t>(s)]) continue;
        for (int j = 0; j < 21; ++j) {
          const Eigen::Vector3d pw = handOut[static_cast<std::size_t>(s)]->joints21.row(j).transpose();
          const auto p = cam.camera.projectWorld(pw);
          if (!p) continue;
          truth[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = p->head<2>();
          const int u = static_cast<int>(std::lround(p->x())), vv = static_cast<int>(std::lround(p->y()));
          if (u < 0 || vv < 0 || u >= cam.camera.width || vv >= cam.camera.height) continue;
          const float surface = r.depth().at<float>(vv, u);
          const int label = r.labels().at<std::uint8_t>(vv, u);
          // Joints lie inside the finger: the hand's own surface is up to ~1.5 cm nearer.
          visible[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = surface > 0 && (label == 5 + s ? surface > p->z() - 0.03 : surface > p->z() - 0.012);
        }
      }
      const auto marks = simulateHandmarks(truth, visible, present, cam.camera.width, cam.camera.height, opt.detectors, bad,
                                           streamSeed(opt.seed, f, v, kMarks));
      for (int s = 0; s < 2; ++s)
        for (int j = 0; j < 21; ++j)
          for (int k = 0; k < 2; ++k)
            handmarks[((((static_cast<std::size_t>(v) * 2 + s) * N + f) * 21 + j) * 2) + k] = marks[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
    }
    // The HoloLens PV view.
    geometry::PinholeCamera pv = w.pv;
    pv.world_from_cam = w.pvPoses[static_cast<std::size_t>(f)];
    geometry::Rasterizer r(pv);
    r.clear(cv::Vec3b(40, 40, 40));
    drawScene(r);
    cv::Mat color = r.color().clone();
    if (opt.realistic) addColorNoise(color, opt.noise, streamSeed(opt.seed, f, 99, kColorNoise));
    io::writeColorJpeg(seq / kHololensSerial / ("color_" + io::frameId(f) + ".jpg"), color, 90);
    // The reference runs SAM2 on the PV view too (objects only): the HoloLens pose is checked
    // against it. View index 99 keeps the PV's random streams apart from the RealSense views'.
    io::writeMaskPng(seq / io::paths::kTruthMasks / kHololensSerial / ("mask_" + io::frameId(f) + ".png"), r.labels());
    io::writeMaskPng(seq / io::paths::kSam2Masks / kHololensSerial / "mask" / ("mask_" + io::frameId(f) + ".png"),
                     simulateSam2Mask(r.labels(), K, opt.detectors, isBad(f), streamSeed(opt.seed, f, 99, kMask)));
  };

  concurrency::parallelFor(N, opt.threads, [&](int f) {
    renderFrame(f);
    const int d = ++done;
    if (progress) progress(d, N);
  }, cancel);
  if (cancel && cancel->load()) throw std::runtime_error("cancelled");

  // Ground truth and the sequence-wide simulated outputs.
  const auto gt = seq / io::paths::kGroundTruth;
  io::writeNpy(gt / io::paths::kPosesO, io::NpyArray::from<float>({static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, posesO));
  io::writeNpy(gt / io::paths::kPosesM, io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 51}, posesM));
  io::writeNpy(gt / "hand_joints_3d.npy", io::NpyArray::from<float>({2, static_cast<std::size_t>(N), 21, 3}, joints));
  io::writePosesPv(gt / io::paths::kPosesPv, w.pvPoses);
  std::vector<Iso> raw;
  for (int f = 0; f < N; ++f) raw.push_back(jitterPose(w.pvPoses[static_cast<std::size_t>(f)], opt.detectors.holo_jitter_m, opt.detectors.holo_jitter_deg, streamSeed(opt.seed, f, 0, kHolo)));
  io::writePosesPv(seq / io::paths::kPvRawPoses, raw);
  io::NpzArchive marks;
  for (int v = 0; v < V; ++v) {
    const auto begin = handmarks.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(v) * 2 * N * 21 * 2);
    std::vector<std::int64_t> one(begin, begin + static_cast<std::ptrdiff_t>(2 * N * 21 * 2));
    marks.set(w.rig[static_cast<std::size_t>(v)].serial, io::NpyArray::from<std::int64_t>({2, static_cast<std::size_t>(N), 21, 2}, one));
  }
  io::writeNpz(seq / io::paths::kHandmarksFile, marks);
  // Prompts: two clicks per object in frame 0, in the view that sees it best.
  nlohmann::json prompts{{"objects", nlohmann::json::object()}};
  for (int i = 0; i < K; ++i) {
    int best = 0, bestPixels = -1;
    for (int v = 0; v < V; ++v) {
      const int n = cv::countNonZero(firstLabels[static_cast<std::size_t>(v)] == i + 1);
      if (n > bestPixels) {
        bestPixels = n;
        best = v;
      }
    }
    nlohmann::json points = nlohmann::json::array();
    if (bestPixels > 0)
      for (const auto& p : promptClicks(firstLabels[static_cast<std::size_t>(best)] == i + 1)) points.push_back(p);
    prompts["objects"][w.objects[static_cast<std::size_t>(i)].id] =
        nlohmann::json::array({{{"serial", w.rig[static_cast<std::size_t>(best)].serial}, {"frame", 0}, {"points", points}}});
  }
  io::writeFileAtomic(seq / io::paths::kPromptsFile, prompts.dump(2) + "\n");
  // What made this recording, so it can be made again.
  nlohmann::json run{{"tool", "hocap synth"}, {"seed", opt.seed}, {"frames", N}, {"objects", K}, {"noise", opt.realistic ? "realistic" : "clean"},
                     {"object_kinds", nlohmann::json::array()}};
  for (const auto& o : w.objects) run["object_kinds"].push_back({{"id", o.id}, {"name", o.name}});
  if (opt.bad_stretch) run["bad_stretch"] = {opt.bad_stretch->first, opt.bad_stretch->second};
  io::writeFileAtomic(gt / "synth.json", run.dump(2) + "\n");

  SynthResult result;
  result.sequence = seq;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hocap::synth
