#include "concurrency/job_queue.h"
#include "capture/bag_import.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <tuple>

#include "capture/bag_reader.h"
#include "capture/frame_writer.h"
#include "capture/import_resume.h"
#include "capture/rig_calibration.h"
#include "capture/pose_interpolation.h"
#include "capture/stream_sync.h"
#include "capture/topic_map.h"
#include "io/atomic_write.h"
#include "io/calibration.h"
#include "io/file_lock.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "io/sequence_meta.h"
#include "io/utc_time.h"
#include "io/yaml_fields.h"
#include "version.h"
#include "io/layout_paths.h"

namespace hocap::capture {
namespace fs = std::filesystem;
namespace {

constexpr int kCheckpointFrames = 30;  // frames between flushes of the state file

std::string seconds(std::int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

// --- Streams and the synchronisation plan ---------------------------------------------------

enum class StreamKind { Color, Depth, Pv };

struct Stream {
  std::string topic;
  std::string serial;
  StreamKind kind;
};

const char* kindName(StreamKind k) { return k == StreamKind::Color ? "color" : k == StreamKind::Depth ? "depth" : "pv"; }

std::string topicList(const BagReader& bag) {
  std::string s;
  for (const auto& t : bag.topics()) s += "\n  " + t.topic + " (" + t.datatype + ", " + std::to_string(t.messages) + ")";
  return s;
}

void requireTopic(const BagReader& bag, const std::string& topic, const std::string& what, const std::vector<std::string>& types) {
  const auto* t = bag.topic(topic);
  if (!t) throw BagError(bag.path().string() + ": topic " + topic + " (" + what + ") is not in the bag; it holds:" + topicList(bag));
  if (std::find(types.begin(), types.end(), t->datatype) == types.end()) {
    std::string expected;
    for (const auto& ty : types) expected += (expected.empty() ? "" : " or ") + ty;
    throw BagError(bag.path().string() + ": topic " + topic + " (" + what + ") holds " + t->datatype + ", not " + expected);
  }
  if (t->messages == 0) throw BagError(bag.path().string() + ": topic " + topic + " (" + what + ") has no messages");
}

StreamStamps readStamps(const BagReader& bag, const std::string& topic, double toleranceMs, std::vector<std::string>& notes) {
  const auto raw = bag.stamps(topic);
  StreamStamps s;
  s.name = topic;
  if (!std::isfinite(toleranceMs)) toleranceMs = 0;  // the default
  s.tolerance_ns = static_cast<std::int64_t>(std::clamp(toleranceMs, 0.0, 1e6) * 1e6);  // at most 1000 s
  const bool unstamped = std::all_of(raw.begin(), raw.end(), [](const BagStamp& b) { return b.stamp_ns == 0; });
  if (unstamped) notes.push_back(topic + " has no header stamps: its record times are used");
  for (const auto& b : raw) s.stamps_ns.push_back(unstamped ? b.record_ns : b.stamp_ns);
  if (const auto i = firstBackwardStamp(s.stamps_ns))
    throw BagError(bag.path().string() + ": topic " + topic + ": timestamps go backwards at message " + std::to_string(*i) + ": " +
                   seconds(s.stamps_ns[*i]) + " comes after " + seconds(s.stamps_ns[*i - 1]) +
                   " (a stream must be recorded in capture order)");
  return s;
}

std::string utcName(std::int64_t ns) {
  return io::utcText(std::chrono::system_clock::time_point(std::chrono::seconds(ns / 1'000'000'000)), io::kFolderStamp);
}

nlohmann::json summaryJson(const SyncPlan& plan, const std::vector<Stream>& streams) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < plan.streams.size(); ++k) {
    const auto& s = plan.streams[k];
    const Stream& st = streams[k];
    out.push_back({{"topic", s.name}, {"serial", st.serial}, {"kind", kindName(st.kind)}, {"messages", s.messages},
                   {"period_ms", s.period_ms}, {"tolerance_ms", static_cast<double>(s.tolerance_ns) * 1e-6}, {"matched", s.matched},
                   {"missing", s.missing}, {"frames_without", s.frames_without}, {"reused", s.reused},
                   {"repeated_stamps", s.repeated_stamps}, {"unused", s.unused}, {"offset_mean_ms", s.offset_mean_ms},
                   {"offset_max_abs_ms", s.offset_max_abs_ms}});
  }
  return out;
}

// --- Parallel encoding and writing -----------------------------------------------------------

// Encoders take (frame, file, how to make its bytes) jobs off a bounded queue: the bag is read
// on one thread (rosbag is not thread-safe), JPEG/PNG encoding runs on the others. This class
// keeps the frames' accounting; the threads are concurrency::JobQueue's.
class FrameWriterPool {
 public:
  using Encode = std::function<std::vector<unsigned char>()>;

  FrameWriterPool(int threads, int firstFrame, int numFrames)
      : pending_(static_cast<std::size_t>(numFrames), 0), contiguous_(firstFrame), jobs_(threads, kQueue) {}
  ~FrameWriterPool() { finish(); }

  // A frame's file count goes first and announced() after its last job, so a frame counts as
  // done only when all its files are written.
  void beginFrame(int frame, int files) {
    std::lock_guard lock(mutex_);
    pending_[static_cast<std::size_t>(frame)] = files;
  }
  void announced(int frame) {
    std::lock_guard lock(mutex_);
    announced_ = frame + 1;
    advance();
  }
  void submit(int frame, fs::path path, Encode encode) {
    jobs_.submit([this, frame, path = std::move(path), encode = std::move(encode)] {
      const auto bytes = encode();
      io::writeFileAtomic(path, std::as_bytes(std::span<const unsigned char>(bytes)), io::FileSync::Later);
      // A failed file never gets here: its frame keeps its pending count, so no checkpoint
      // ever passes it.
      std::lock_guard lock(mutex_);
      --pending_[static_cast<std::size_t>(frame)];
      advance();
    });
  }
  // Frames [0, contiguousDone()) are written (up to the first still pending).
  int contiguousDone() {
    std::lock_guard lock(mutex_);
    return contiguous_;
  }
  // The first job's failure, kept with its type (BagError: bad data; FormatError: a write).
  std::exception_ptr error() { return jobs_.error(); }
  void finish() { jobs_.finish(); }

 private:
  static constexpr std::size_t kQueue = 48;

  void advance() {
    while (contiguous_ < static_cast<int>(pending_.size()) && pending_[static_cast<std::size_t>(contiguous_)] == 0 &&
           announced_ > contiguous_)
      ++contiguous_;
  }

  std::mutex mutex_;
  std::vector<int> pending_;
  int contiguous_ = 0;
  int announced_ = 0;
  concurrency::JobQueue jobs_;  // last: its threads stop before the counts they update go
};

// OpenCV's own exceptions (a step that does not fit the pixel type, a failed conversion) say
// nothing of where the image came from.
template <typename F> std::vector<unsigned char> namingWhere(const std::string& where, F&& f) {
  try {
    return f();
  } catch (const cv::Exception& e) {
    throw BagError(where + ": " + e.what());
  }
}

}  // namespace

BagImportResult importBag(const BagImportOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  const auto startedWall = std::chrono::system_clock::now();
  BagImportResult result;
  auto report = [&](int done, int total, const std::string& what) {
    if (o.progress) o.progress(done, total, what);
  };
  auto cancelled = [&] { return o.cancel && o.cancel->load(); };

  const RigCalibration calib = readRigCalibration(o.calibration);
  report(0, 1, "opening the bag");
  BagReader bag(o.bag);
  TopicMap map = defaultTopicMap(calib.serials, calib.master, calib.hololens.empty() ? "hololens_kv5h72" : calib.hololens);
  if (o.topic_map) applyTopicMapYaml(map, *o.topic_map);
  for (auto& n : resolveAgainstBag(map, bag)) result.notes.push_back(std::move(n));

  const std::vector<std::string> imageTypes{"sensor_msgs/Image", "sensor_msgs/CompressedImage"};
  std::vector<Stream> streams;  // [0] = master colour
  for (const auto& c : map.realsense)
    if (c.serial == map.master) streams.push_back({c.color, c.serial, StreamKind::Color});
  for (const auto& c : map.realsense) {
    if (c.serial != map.master) streams.push_back({c.color, c.serial, StreamKind::Color});
    streams.push_back({c.depth, c.serial, StreamKind::Depth});
  }
  if (map.hololens) streams.push_back({map.hololens->color, map.hololens->serial, StreamKind::Pv});
  if (streams.empty() || streams[0].serial != map.master)
    throw io::FormatError(calib.extrinsics, "rs_master " + map.master + " is not one of its cameras");
  for (const auto& s : streams)
    requireTopic(bag, s.topic, std::string(kindName(s.kind)) + " of " + s.serial, imageTypes);
  if (map.hololens)
    requireTopic(bag, map.hololens->pose, "head pose of " + map.hololens->serial, {"geometry_msgs/PoseStamped", "geometry_msgs/TransformStamped"});

  // Pass 1: every message's header stamp, then the frame sets.
  std::vector<StreamStamps> stamps;
  for (std::size_t k = 0; k < streams.size(); ++k) {
    if (cancelled()) return result.cancelled = true, result;
    report(static_cast<int>(k), static_cast<int>(streams.size()), "reading timestamps");
    stamps.push_back(readStamps(bag, streams[k].topic, o.tolerance_ms, result.notes));
  }
  std::optional<PoseInterpolator> poses;
  if (map.hololens) {
    const auto poseStamps = readStamps(bag, map.hololens->pose, 0, result.notes);
    std::vector<TimedPose> list;
    for (std::size_t i = 0; i < poseStamps.stamps_ns.size(); ++i) {
      const auto p = bag.pose(map.hololens->pose, i);
      list.push_back({poseStamps.stamps_ns[i], Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz), Eigen::Vector3d(p.tx, p.ty, p.tz)});
    }
    poses.emplace(std::move(list));
  }
  const StreamStamps& master = stamps[0];
  const std::vector<StreamStamps> others(stamps.begin() + 1, stamps.end());
  SyncPlan plan = synchronize(master, others, true);
  // A PV image the head poses cannot reach misses its pose: a gap like a missing image.
  std::vector<SyncedFrame> kept;
  std::vector<std::optional<TimedPose>> pvPoses;
  std::size_t poseMissing = 0;
  for (auto& f : plan.frames) {
    std::optional<TimedPose> pose;
    bool complete = f.complete();
    if (map.hololens) {
      const long pv = f.picks.back();
      if (pv >= 0) pose = poses->at(others.back().stamps_ns[static_cast<std::size_t>(pv)]);
      if (!pose) ++poseMissing, complete = false;
    }
    if (!complete && !o.keep_gaps) {
      ++plan.dropped;
      continue;
    }
    kept.push_back(std::move(f));
    pvPoses.push_back(pose);
  }
  plan.frames = std::move(kept);
  summarize(plan, master, others);
  if (plan.frames.empty()) {
    std::string worst;
    std::size_t most = 0;
    for (std::size_t k = 1; k < plan.streams.size(); ++k)
      if (plan.streams[k].frames_without > most) most = plan.streams[k].frames_without, worst = plan.streams[k].name;
    throw BagError(o.bag.string() + ": no frame has every stream within tolerance" +
                   (worst.empty() ? std::string() : "; " + worst + " misses " + std::to_string(most) + " of " + std::to_string(master.stamps_ns.size()) + " frames") +
                   " (raise --tolerance-ms, or --keep-gaps)");
  }
  const int N = static_cast<int>(plan.frames.size());
  result.num_frames = N;
  result.bag_seconds = static_cast<double>(master.stamps_ns.back() - master.stamps_ns.front()) * 1e-9 + (plan.fps > 0 ? 1.0 / plan.fps : 0.0);

  // Read the first frame set: sizes for meta.yaml, and every stream's encoding checked before
  // anything is written.
  auto where = [&](std::size_t k, long index) {
    return o.bag.string() + ": topic " + streams[k].topic + " at " + seconds(stamps[k].stamps_ns[static_cast<std::size_t>(index)]);
  };
  auto messageIndex = [&](const SyncedFrame& f, std::size_t k) { return k == 0 ? static_cast<long>(f.master) : f.picks[k - 1]; };
  io::SequenceMeta meta;
  meta.rs_width = meta.rs_height = 0;
  for (std::size_t k = 0; k < streams.size(); ++k) {
    long idx = -1;
    for (const auto& f : plan.frames)
      if ((idx = messageIndex(f, k)) >= 0) break;
    if (idx < 0) continue;
    const auto im = bag.image(streams[k].topic, static_cast<std::size_t>(idx));
    if (streams[k].kind == StreamKind::Depth) {
      const cv::Mat d = depthMillimetres(im, where(k, idx));
      if (d.cols != meta.rs_width || d.rows != meta.rs_height)
        throw BagError(where(k, idx) + ": depth is " + std::to_string(d.cols) + "x" + std::to_string(d.rows) + " but colour is " +
                       std::to_string(meta.rs_width) + "x" + std::to_string(meta.rs_height) + ": HO-Cap needs depth aligned to colour");
      continue;
    }
    const cv::Size size = colorSize(im, where(k, idx));
    if (!im.compressed) colorImage(im, where(k, idx));  // the encoding is known
    if (streams[k].kind == StreamKind::Pv) {
      meta.pv_width = size.width, meta.pv_height = size.height;
    } else if (meta.rs_width == 0) {
      meta.rs_width = size.width, meta.rs_height = size.height;
    } else if (size.width != meta.rs_width || size.height != meta.rs_height) {
      throw BagError(where(k, idx) + ": colour is " + std::to_string(size.width) + "x" + std::to_string(size.height) + " but " +
                     streams[0].topic + " is " + std::to_string(meta.rs_width) + "x" + std::to_string(meta.rs_height) +
                     ": HO-Cap's RealSense cameras share one size");
    }
  }

  // The destination: a finished recording is never touched; an unfinished import of the same
  // bag and options is continued.
  const std::string name = o.sequence_name.empty() ? utcName(master.stamps_ns[plan.frames.front().master]) : o.sequence_name;
  const fs::path seq = o.out / o.subject / name;
  result.sequence = seq;
  const fs::path importDir = seq / io::paths::kProcessed / io::paths::kImportFolder;
  const fs::path stateFile = importDir / "state.json";
  if (fs::exists(seq / "meta.yaml"))
    throw io::FormatError(seq / "meta.yaml", "a finished recording is already here; remove " + seq.string() + " to import again");
  const nlohmann::json identity = identityOf(o, o.bag, map);
  if (fs::exists(seq) && !fs::exists(stateFile) && !onlyImportRecords(seq))
    throw io::FormatError(seq, "exists and is not an import in progress; import into another --out or remove it");
  const ImportLock lock(importDir / "lock");  // before anything of an earlier run is touched
  if (!lock.note.empty()) result.notes.push_back(lock.note);
  int firstFrame = 0;
  if (fs::exists(stateFile)) {
    const auto state = io::loadJsonFile(stateFile);
    // value() throws a type_error for a key of another type: a FormatError naming the file.
    const auto [finished, sameImport, checkpoint] = io::readJsonFields(stateFile, [&] {
      if (!state.is_object()) throw io::FormatError(stateFile, "expected a JSON object");
      const bool same = state.value("identity", nlohmann::json()) == identity &&
                        state.contains("num_frames") && io::jsonInt(state, "num_frames", stateFile) == N;
      return std::tuple(state.value("finished", false), same, state.contains("checkpoint") ? io::jsonInt(state, "checkpoint", stateFile) : 0);
    });
    // Looked at again under the lock: another import may have finished it meanwhile.
    if (fs::exists(seq / "meta.yaml") || finished)
      throw io::FormatError(seq / "meta.yaml", "a finished recording is already here; remove " + seq.string() + " to import again");
    if (!sameImport)
      throw io::FormatError(stateFile, "an unfinished import of another bag or with other options is in " + seq.string() +
                                           "; run it with the same options to finish it, or remove the folder");
    firstFrame = std::clamp(checkpoint, 0, N);
    result.resumed = true;
    removeStaleTemporaries(seq);
    result.notes.push_back("resuming an interrupted import at frame " + std::to_string(firstFrame) + " of " + std::to_string(N));
  }

  copyCalibration(calib, o.out / io::paths::kCalibration, o.subject, map.hololens ? map.hololens->serial : "", result.notes);
  for (const auto& id : o.objects)
    if (!fs::exists(o.out / "models" / id))
      result.notes.push_back((o.out / "models" / id).string() + " is missing: copy the object's meshes there (hocap objects add)");

  // sync.json: the summary, and per frame which message of each stream it took.
  nlohmann::json summary = {{"bag", o.bag.string()}, {"bag_seconds", result.bag_seconds}, {"fps", plan.fps}, {"num_frames", N},
                            {"master", streams[0].topic}, {"dropped", plan.dropped}, {"keep_gaps", o.keep_gaps},
                            {"streams", summaryJson(plan, streams)}};
  if (map.hololens)
    summary["pose"] = {{"topic", map.hololens->pose}, {"frames_without", poseMissing},
                       {"max_gap_ms", static_cast<double>(poses->maxGapNs()) * 1e-6}};
  summary["notes"] = result.notes;
  result.summary = summary;
  nlohmann::json perFrame = {{"master_stamp_ns", nlohmann::json::array()}, {"picks", nlohmann::json::object()}, {"offsets_ms", nlohmann::json::object()}};
  result.offsets_ms.assign(streams.size(), std::vector<double>(static_cast<std::size_t>(N), std::nan("")));
  nlohmann::json gaps = nlohmann::json::array();
  for (int f = 0; f < N; ++f) {
    const auto& fs_ = plan.frames[static_cast<std::size_t>(f)];
    perFrame["master_stamp_ns"].push_back(master.stamps_ns[fs_.master]);
    for (std::size_t k = 0; k < streams.size(); ++k) {
      const long idx = messageIndex(fs_, k);
      perFrame["picks"][streams[k].topic].push_back(idx);
      if (idx >= 0) {
        const double off = static_cast<double>(stamps[k].stamps_ns[static_cast<std::size_t>(idx)] - master.stamps_ns[fs_.master]) * 1e-6;
        result.offsets_ms[k][static_cast<std::size_t>(f)] = off;
        perFrame["offsets_ms"][streams[k].topic].push_back(off);
      } else {
        perFrame["offsets_ms"][streams[k].topic].push_back(nullptr);
      }
      if (idx < 0) gaps.push_back({{"frame", f}, {"topic", streams[k].topic}});
    }
    if (map.hololens && !pvPoses[static_cast<std::size_t>(f)]) gaps.push_back({{"frame", f}, {"topic", map.hololens->pose}});
  }
  nlohmann::json sync = summary;
  sync["per_frame"] = perFrame;
  sync["gaps"] = gaps;
  if (!result.resumed) writeState(stateFile, identity, N, 0, false);
  io::writeFileAtomic(importDir / "sync.json", sync.dump(1) + "\n");

  // Pass 2: the frames, from the last checkpoint on.
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  FrameWriterPool pool(threads, firstFrame, N);
  int checkpoint = firstFrame;
  auto flushCheckpoint = [&](int done) {
    if (done <= checkpoint) return;
    io::syncFileSystem(seq);  // every frame file below `done` is on disk before the state says so
    writeState(stateFile, identity, N, done, false);
    checkpoint = done;
  };
  std::map<std::pair<std::size_t, long>, std::shared_ptr<const BagImage>> pvCache;  // a slower PV serves several frames
  for (int f = firstFrame; f < N && !cancelled() && !pool.error(); ++f) {
    const auto& set = plan.frames[static_cast<std::size_t>(f)];
    std::vector<std::pair<std::size_t, long>> files;
    for (std::size_t k = 0; k < streams.size(); ++k)
      if (const long idx = messageIndex(set, k); idx >= 0) files.push_back({k, idx});
    pool.beginFrame(f, static_cast<int>(files.size()));
    for (const auto& [k, idx] : files) {
      std::shared_ptr<const BagImage> im;
      const auto key = std::make_pair(k, idx);
      if (auto it = pvCache.find(key); it != pvCache.end()) im = it->second;
      else im = std::make_shared<const BagImage>(bag.image(streams[k].topic, static_cast<std::size_t>(idx)));
      if (streams[k].kind == StreamKind::Pv) {
        pvCache.clear();
        pvCache[key] = im;
      }
      const std::string id = io::frameId(f);
      const std::string at = where(k, idx);
      switch (streams[k].kind) {
        case StreamKind::Depth:
          pool.submit(f, seq / streams[k].serial / ("depth_" + id + ".png"), [im, at, script = o.script_encoders] {
            return namingWhere(at, [&] { return script ? depthPngOpenCv(*im, at) : depthPng(*im, at); });
          });
          break;
        case StreamKind::Color:
        case StreamKind::Pv:
          pool.submit(f, seq / streams[k].serial / ("color_" + id + ".jpg"), [im, at, pass = !o.script_encoders] {
            return namingWhere(at, [&] { return colorJpeg(*im, at, pass); });
          });
          break;
      }
    }
    pool.announced(f);
    const int done = pool.contiguousDone();
    report(done, N, "writing frames");
    if (done - checkpoint >= kCheckpointFrames) flushCheckpoint(done);
  }
  pool.finish();
  const int done = pool.contiguousDone();
  result.frames_written = done - firstFrame;
  if (const auto e = pool.error()) {
    try {
      flushCheckpoint(done);  // the frames before the failed one are good
    } catch (const std::exception&) {
      // the same full disk, say: the worker's error is the one to report
    }
    std::rethrow_exception(e);
  }
  flushCheckpoint(done);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (done < N) {
    result.cancelled = true;
    return result;
  }

  // Last: the HoloLens poses, provenance, and meta.yaml, which makes it a recording.
  if (map.hololens) {
    std::vector<float> rows;
    for (const auto& p : pvPoses) {
      if (!p) {
        rows.insert(rows.end(), 7, -1.0f);  // a kept gap: no pose, as HO-Cap marks missing values
        continue;
      }
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = p->q.toRotationMatrix();
      pose.translation() = p->t;
      const Eigen::Isometry3d world_from_pv = map.hololens->world_from_pose * pose;
      const Eigen::Quaterniond q(world_from_pv.rotation());
      const Eigen::Vector3d t = world_from_pv.translation();
      for (double v : {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()}) rows.push_back(static_cast<float>(v));  // xyzw, as HO-Cap files
    }
    io::writeNpy(seq / io::paths::kPvRawPoses, io::NpyArray::from<float>({static_cast<std::size_t>(N), 7}, rows));
  }
  nlohmann::json run = {{"tool", "hocap-studio"}, {"version", kVersion}, {"stage", "import-bag"},
                        {"parameters", identity}, {"calibration", fs::absolute(o.calibration).lexically_normal().string()},
                        {"started", io::utcStamp(startedWall)}, {"finished", io::utcStamp()},
                        {"seconds", result.seconds}, {"resumed", result.resumed}, {"num_frames", N}};
  io::writeFileAtomic(importDir / io::paths::kRunRecord, run.dump(2) + "\n");
  meta.num_frames = N;
  meta.object_ids = o.objects;
  meta.mano_sides = o.mano_sides;
  meta.task_id = o.task_id;
  meta.subject_id = o.subject;
  for (const auto& c : map.realsense) meta.rs_serials.push_back(c.serial);
  if (map.hololens) meta.hl_serial = map.hololens->serial;
  meta.extrinsics = calib.extrinsics.filename().string();
  meta.fps = std::round(plan.fps * 1000.0) / 1000.0;
  io::syncFileSystem(seq);
  io::writeMetaYaml(seq / "meta.yaml", meta);
  writeState(stateFile, identity, N, N, true);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  report(N, N, "done");
  return result;
}

}  // namespace hocap::capture
