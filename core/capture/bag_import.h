#pragma once
// `hocap import-bag`: one ROS 1 bag of the capture rig (8 RealSense colour + aligned depth
// streams, the HoloLens PV images and head poses) to a synchronised HO-Cap recording at
// <out>/<subject>/<YYYYMMDD_HHMMSS of the first frame, UTC>/, with the calibration copied to
// <out>/calibration/. meta.yaml is written last, so an interrupted import never looks like a
// recording; running the same import again resumes at its last checkpoint.
#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hocap::capture {

struct BagImportOptions {
  std::filesystem::path bag;
  std::filesystem::path out;          // the dataset root
  std::filesystem::path calibration;  // intrinsics/, extrinsics/, mano/ (the HO-Cap layout)
  std::optional<std::filesystem::path> topic_map;  // see topic_map.h
  double tolerance_ms = 0;            // 0: half a frame period (per stream, see stream_sync.h)
  bool keep_gaps = false;             // keep frames missing a stream (their files not written)
  std::string subject = "subject_1";
  std::string sequence_name;          // empty: the first frame's UTC time
  std::vector<std::string> objects;   // meta object_ids
  std::vector<std::string> mano_sides{"right", "left"};
  std::string task_id;
  int threads = 0;                    // encoders; 0: one per core
  // The benchmark's baseline, what a cv_bridge + imwrite script does: every colour image decoded
  // and re-encoded, depth through OpenCV's PNG writer.
  bool script_encoders = false;
  std::function<void(int done, int total, const std::string& what)> progress;
  const std::atomic<bool>* cancel = nullptr;
};

struct BagImportResult {
  std::filesystem::path sequence;
  int num_frames = 0;
  int frames_written = 0;      // by this run; an interrupted earlier run wrote the others
  bool resumed = false;
  bool cancelled = false;      // stopped at a checkpoint; the same call resumes
  double seconds = 0;          // this run
  double bag_seconds = 0;      // the master stream's span
  nlohmann::json summary;      // sync.json without its per-frame lists
  // Per stream (the order of summary["streams"]), per frame: its stamp minus the master's, ms;
  // NaN where a kept gap has none. What the import dialog plots.
  std::vector<std::vector<double>> offsets_ms;
  std::vector<std::string> notes;
};

// Throws BagError for a bad bag (names topic and time) and io::FormatError for bad
// calibration, topic maps or a destination that holds something else.
BagImportResult importBag(const BagImportOptions& options);

}  // namespace hocap::capture
