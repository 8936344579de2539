// A worker's answer line (segmenter, pose estimator, hand landmarker): parsed as the worker
// client parses it, checked against each kind of request, and read where it passes.
#include "fuzz_support.h"
#include "detect/worker_protocol.h"
#include "io/yaml_fields.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  return fuzz::expectFormatError([&] {
    const nlohmann::json answer = io::parseJsonText(fuzz::asText(data, size), "worker answer");
    detect::WorkerInfo info;
    for (auto kind : {detect::WorkerKind::Segmenter, detect::WorkerKind::PoseEstimator, detect::WorkerKind::HandLandmarker})
      (void)detect::validateReady(answer, kind, info);
    const auto dir = fuzz::scratchFolder();
    auto pose = detect::poseRequest(dir / "c.jpg", dir / "d.png", dir / "m.png", Eigen::Matrix3d::Identity(), dir / "o.obj");
    auto hands = detect::handLandmarksRequest(dir / "c.jpg");
    auto segment = detect::segmentRequest(dir / "c.jpg", dir / "d.png", {{10, 10, 1}}, dir / "out.png");
    for (auto* request : {&pose, &hands, &segment}) {
      (*request)["id"] = answer.is_object() && answer.contains("id") ? answer["id"] : nlohmann::json(1);
      if (!detect::validateAnswer(*request, answer).empty()) continue;
      if (request == &pose) (void)detect::answerPose(answer);
      if (request == &hands) (void)detect::answerHands(answer);
      if (request == &segment) (void)detect::answerMask(answer);
    }
  });
}
