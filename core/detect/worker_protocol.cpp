#include "detect/worker_protocol.h"

#include <cmath>
#include <cstdint>
#include <Eigen/Dense>

#include "io/format_error.h"
#include "io/image_io.h"
#include "io/yaml_fields.h"

namespace hocap::detect {

using nlohmann::json;

std::string kindName(WorkerKind kind) {
  switch (kind) {
    case WorkerKind::Segmenter: return "segmenter";
    case WorkerKind::PoseEstimator: return "pose_estimator";
    case WorkerKind::HandLandmarker: return "hand_landmarker";
  }
  return "segmenter";
}

std::optional<WorkerKind> parseKind(std::string_view name) {
  if (name == "segmenter") return WorkerKind::Segmenter;
  if (name == "pose_estimator") return WorkerKind::PoseEstimator;
  if (name == "hand_landmarker") return WorkerKind::HandLandmarker;
  return std::nullopt;
}

std::string taskOf(WorkerKind kind) {
  switch (kind) {
    case WorkerKind::Segmenter: return "segment";
    case WorkerKind::PoseEstimator: return "estimate_pose";
    case WorkerKind::HandLandmarker: return "hand_landmarks";
  }
  return "segment";
}

std::string excerpt(std::string_view text, std::size_t limit) {
  std::string out;
  for (char c : text) {
    if (out.size() >= limit) {
      out += "...";
      break;
    }
    out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  }
  return out;
}

json helloMessage(WorkerKind kind) {
  return {{"hello", {{"protocol", kWorkerProtocolVersion}, {"kind", kindName(kind)}}}};
}

namespace {

bool isString(const json& j, const char* key) { return j.contains(key) && j[key].is_string(); }

// A rows x cols array of finite numbers.
bool isMatrix(const json& j, std::size_t rows, std::size_t cols) {
  if (!j.is_array() || j.size() != rows) return false;
  for (const auto& row : j) {
    if (!row.is_array() || row.size() != cols) return false;
    for (const auto& x : row)
      if (!x.is_number() || !std::isfinite(x.get<double>())) return false;
  }
  return true;
}

std::string validateSegment(const json& request, const json& answer) {
  if (!isString(answer, "mask")) return "answer lacks \"mask\" (a path)";
  const std::filesystem::path mask = answer["mask"].get<std::string>();
  if (!std::filesystem::exists(mask)) return "mask file is missing: " + mask.string();
  io::ImageProbe probe;
  try {
    probe = io::probeImage(mask);
  } catch (const std::exception& e) {
    return std::string("mask file is unreadable: ") + e.what();
  }
  if (probe.format != io::ImageFormat::Png || probe.channels != 1 || probe.bitDepth != 8)
    return "mask is not an 8-bit one-channel PNG: " + mask.string();
  if (isString(request, "image")) {
    try {
      const auto image = io::probeImage(request["image"].get<std::string>());
      if (image.width != probe.width || image.height != probe.height)
        return "mask is " + std::to_string(probe.width) + "x" + std::to_string(probe.height) + ", the image " +
               std::to_string(image.width) + "x" + std::to_string(image.height);
    } catch (const std::exception&) {
      // The image itself is the caller's business; the mask's size cannot be checked.
    }
  }
  return {};
}

std::string validatePose(const json& answer) {
  if (!answer.contains("pose")) return "answer lacks \"pose\"";
  if (!isMatrix(answer["pose"], 4, 4)) return "\"pose\" is not a 4x4 array of numbers";
  const Eigen::Matrix4d T = answerPose(answer);
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    return "\"pose\" last row is not [0, 0, 0, 1]";
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
    return "\"pose\" rotation is not a rotation";
  return {};
}

std::string validateHands(const json& answer) {
  if (!answer.contains("hands") || !answer["hands"].is_array()) return "answer lacks \"hands\" (an array)";
  bool seen[2] = {false, false};
  for (std::size_t i = 0; i < answer["hands"].size(); ++i) {
    const json& h = answer["hands"][i];
    const std::string at = "hands[" + std::to_string(i) + "]";
    if (!h.is_object()) return at + " is not an object";
    if (!isString(h, "side") || (h["side"] != "right" && h["side"] != "left"))
      return at + ".side is not \"right\" or \"left\"";
    const int s = h["side"] == "right" ? 0 : 1;
    if (seen[s]) return "two " + h["side"].get<std::string>() + " hands";
    seen[s] = true;
    if (!h.contains("score") || !h["score"].is_number()) return at + ".score is not a number";
    const double score = h["score"].get<double>();
    if (!(score >= 0 && score <= 1)) return at + ".score is not in [0, 1]";
    if (!h.contains("landmarks") || !isMatrix(h["landmarks"], 21, 2))
      return at + ".landmarks is not 21 [u, v] pairs of numbers";
  }
  return {};
}

}  // namespace

std::string validateReady(const json& answer, WorkerKind expected, WorkerInfo& info) {
  if (!answer.is_object() || !answer.contains("ready") || !answer["ready"].is_object())
    return "handshake answer lacks \"ready\": " + excerpt(answer.dump());
  const json& r = answer["ready"];
  for (const char* key : {"name", "version", "kind"})
    if (!isString(r, key)) return std::string("handshake \"ready\" lacks \"") + key + "\" (a string)";
  const auto kind = parseKind(r["kind"].get<std::string>());
  if (!kind) return "handshake names an unknown kind \"" + r["kind"].get<std::string>() + "\"";
  if (*kind != expected)
    return "worker is a " + kindName(*kind) + ", a " + kindName(expected) + " was asked for";
  info.name = r["name"].get<std::string>();
  info.version = r["version"].get<std::string>();
  info.kind = *kind;
  return {};
}

json segmentRequest(const std::filesystem::path& image, const std::filesystem::path& depth,
                    const std::vector<PointPrompt>& prompts, const std::filesystem::path& outMask) {
  json p = json::array();
  for (const auto& q : prompts) p.push_back({q.u, q.v, q.label});
  return {{"task", "segment"}, {"image", image.string()}, {"depth", depth.string()}, {"prompts", p},
          {"out_mask", outMask.string()}};
}

json poseRequest(const std::filesystem::path& image, const std::filesystem::path& depth,
                 const std::filesystem::path& mask, const Eigen::Matrix3d& K, const std::filesystem::path& mesh) {
  json k = json::array();
  for (int r = 0; r < 3; ++r) k.push_back({K(r, 0), K(r, 1), K(r, 2)});
  return {{"task", "estimate_pose"}, {"image", image.string()}, {"depth", depth.string()},
          {"mask", mask.string()}, {"K", k}, {"mesh", mesh.string()}};
}

json handLandmarksRequest(const std::filesystem::path& image) {
  return {{"task", "hand_landmarks"}, {"image", image.string()}};
}

std::string validateAnswer(const json& request, const json& answer) {
  if (!answer.is_object()) return "answer is not a JSON object: " + excerpt(answer.dump());
  if (!answer.contains("id") || !answer["id"].is_number_integer()) return "answer lacks an integer \"id\"";
  if (request.contains("id") && answer["id"] != request["id"])
    return "answer has id " + answer["id"].dump() + ", expected " + request["id"].dump();
  if (!answer.contains("ok") || !answer["ok"].is_boolean()) return "answer lacks \"ok\" (true or false)";
  if (!answer["ok"].get<bool>()) {
    if (isString(answer, "error")) return "worker error: " + excerpt(answer["error"].get<std::string>(), 200);
    return "worker error (no message)";
  }
  const std::string task = request.value("task", "");
  if (task == "segment") return validateSegment(request, answer);
  if (task == "estimate_pose") return validatePose(answer);
  if (task == "hand_landmarks") return validateHands(answer);
  return {};  // a task this version does not know: passed through unchecked
}

std::optional<json> parseAnswerLine(std::string_view line) {
  try {
    return io::parseJsonText(line, "worker answer");
  } catch (const io::FormatError&) {
    return std::nullopt;
  }
}

bool isLateAnswer(const json& answer, long long id) {
  if (!answer.is_object() || !answer.contains("id")) return false;
  const json& a = answer["id"];
  // nlohmann keeps a non-negative integer as unsigned: 2^64 - 1 read as long long would be -1.
  if (a.is_number_unsigned()) return id > 0 && a.get<std::uint64_t>() < static_cast<std::uint64_t>(id);
  return a.is_number_integer() && a.get<std::int64_t>() < id;
}

Eigen::Matrix4d answerPose(const json& answer) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = answer.at("pose").at(r).at(c).get<double>();
  return T;
}

std::vector<HandDetection> answerHands(const json& answer) {
  std::vector<HandDetection> hands;
  for (const auto& h : answer.at("hands")) {
    HandDetection d;
    d.side = h.at("side").get<std::string>();
    d.score = h.at("score").get<double>();
    for (int i = 0; i < 21; ++i)
      d.landmarks[static_cast<std::size_t>(i)] = {h.at("landmarks").at(i).at(0).get<double>(),
                                                  h.at("landmarks").at(i).at(1).get<double>()};
    hands.push_back(d);
  }
  return hands;
}

std::filesystem::path answerMask(const json& answer) { return answer.at("mask").get<std::string>(); }

}  // namespace hocap::detect
