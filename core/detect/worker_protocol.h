#pragma once
// The external-worker protocol, version 1: a lab plugs in its own SAM2, FoundationPose or
// MediaPipe as a program that reads one JSON object per line on stdin and writes one JSON
// object per line on stdout (stderr is free for logging). Images, depths and masks travel as
// file paths, never inline.
//
//   tool   -> worker  {"hello": {"protocol": 1, "kind": "segmenter|pose_estimator|hand_landmarker"}}
//   worker -> tool    {"ready": {"name": "...", "version": "...", "kind": "<same kind>"}}
//
//   {"id": N, "task": "segment", "image": path, "depth": path, "prompts": [[u, v, label], ...],
//    "out_mask": path}                         -> {"id": N, "ok": true, "mask": path}
//     (label 1 = foreground point, 0 = background point; the worker writes an 8-bit one-channel
//      PNG of the image's size to out_mask, 0 = background, >0 = object)
//   {"id": N, "task": "estimate_pose", "image": path, "depth": path, "mask": path,
//    "K": [[fx,0,cx],[0,fy,cy],[0,0,1]], "mesh": path}
//                                              -> {"id": N, "ok": true, "pose": [[4 x 4]]}
//     (pose = object to camera, rows, metres, as FoundationPose's ob_in_cam)
//   {"id": N, "task": "hand_landmarks", "image": path}
//                                              -> {"id": N, "ok": true, "hands": [{"side":
//        "right|left", "score": s, "landmarks": [[u, v] x 21]}]}  (pixels, MediaPipe order)
//   any failure the worker knows of            -> {"id": N, "ok": false, "error": "..."}
//
// Requests are sent one at a time; an answer must carry the id of its request. Blank lines on
// stdout are ignored; answers to earlier ids (late answers after a time-out) are skipped.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hocap::detect {

inline constexpr int kWorkerProtocolVersion = 1;

enum class WorkerKind { Segmenter, PoseEstimator, HandLandmarker };

std::string kindName(WorkerKind kind);                       // "segmenter", ...
std::optional<WorkerKind> parseKind(std::string_view name);  // nullopt for an unknown name
std::string taskOf(WorkerKind kind);                         // "segment", ...

struct WorkerInfo {
  std::string name;
  std::string version;
  WorkerKind kind = WorkerKind::Segmenter;
};

nlohmann::json helloMessage(WorkerKind kind);
// Checks a handshake answer; returns an error (empty when fine) and fills `info`.
std::string validateReady(const nlohmann::json& answer, WorkerKind expected, WorkerInfo& info);

struct PointPrompt {
  double u = 0;
  double v = 0;
  int label = 1;  // 1 = foreground, 0 = background
};

// Request builders; ExternalWorker::request() stamps the "id".
nlohmann::json segmentRequest(const std::filesystem::path& image, const std::filesystem::path& depth,
                              const std::vector<PointPrompt>& prompts, const std::filesystem::path& outMask);
nlohmann::json poseRequest(const std::filesystem::path& image, const std::filesystem::path& depth,
                           const std::filesystem::path& mask, const Eigen::Matrix3d& K,
                           const std::filesystem::path& mesh);
nlohmann::json handLandmarksRequest(const std::filesystem::path& image);

// Checks an answer against its request: the id, "ok", the keys and shapes of the task, and for
// "segment" that the mask file exists and is an 8-bit one-channel PNG of the image's size.
// Returns a one-line error (empty when the answer is usable). An answer {"ok": false} yields
// "worker error: <its error>".
std::string validateAnswer(const nlohmann::json& request, const nlohmann::json& answer);

// One line of a worker's output as JSON, bounded as every JSON file is (io::parseJsonText): nullopt
// for bad syntax, a number out of range (1e400) or nesting deeper than io::kMaxJsonDepth (whose
// dump() in an error message would overflow the stack).
std::optional<nlohmann::json> parseAnswerLine(std::string_view line);
// Whether `answer` carries an integer id below `id`: the late answer to an earlier request that
// already timed out, to be skipped. Compared as the file's 64-bit value, never wrapped.
bool isLateAnswer(const nlohmann::json& answer, long long id);

// Readers of validated answers.
Eigen::Matrix4d answerPose(const nlohmann::json& answer);
struct HandDetection {
  std::string side;  // "right" or "left"
  double score = 0;
  std::array<Eigen::Vector2d, 21> landmarks;
};
std::vector<HandDetection> answerHands(const nlohmann::json& answer);
std::filesystem::path answerMask(const nlohmann::json& answer);

// Short, one-line rendering of a JSON text or value for error messages (at most `limit` chars).
std::string excerpt(std::string_view text, std::size_t limit = 80);

}  // namespace hocap::detect
