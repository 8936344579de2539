#include "review/fixes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pipeline/stage_names.h"

namespace hocap::review {

const char* sideName(int side) { return side == 0 ? "right" : "left"; }

std::optional<Eigen::Isometry3d> shownObjectPose(const pipeline::Constraints& c, const std::string& objectId, int frame,
                                                 const std::optional<Eigen::Isometry3d>& worldFromObjectComputed) {
  if (const auto held = c.heldPose(objectId, frame)) return held;
  return worldFromObjectComputed;
}

HandJoints shownHandJoints(const pipeline::Constraints& c, int side, int frame, const HandJoints& computed) {
  HandJoints out = computed;
  for (const auto& h : c.heldJoints(sideName(side), frame))
    if (h.joint >= 0 && h.joint < 21) out[static_cast<std::size_t>(h.joint)] = h.world;
  return out;
}

Eigen::Isometry3d nudged(const Eigen::Isometry3d& worldFromObject, const Eigen::Vector3d& worldStep, double degreesAboutZ) {
  Eigen::Isometry3d out = worldFromObject;
  out.linear() = Eigen::AngleAxisd(degreesAboutZ * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() * worldFromObject.linear();
  out.translation() += worldStep;
  return out;
}

void holdObjectPose(pipeline::Constraints& c, const std::string& objectId, int frame, const Eigen::Isometry3d& worldFromObject) {
  auto& list = c.objects[objectId];
  std::erase_if(list, [&](const pipeline::HeldObjectPose& h) { return h.frame == frame; });
  list.push_back({frame, worldFromObject});
}

void holdJoint(pipeline::Constraints& c, int side, int frame, int joint, const Eigen::Vector3d& world) {
  if (joint < 0 || joint > 20) throw std::invalid_argument("joint " + std::to_string(joint) + " is not one of 0..20 (MediaPipe order)");
  auto& list = c.hands[sideName(side)];
  std::erase_if(list, [&](const pipeline::HeldHandJoint& h) { return h.frame == frame && h.joint == joint; });
  list.push_back({frame, joint, world});
}

void releaseFixes(pipeline::Constraints& c, int frame, const std::string& objectId, int side) {
  if (!objectId.empty())
    if (auto it = c.objects.find(objectId); it != c.objects.end()) {
      std::erase_if(it->second, [&](const pipeline::HeldObjectPose& h) { return h.frame == frame; });
      if (it->second.empty()) c.objects.erase(it);
    }
  if (side >= 0)
    if (auto it = c.hands.find(sideName(side)); it != c.hands.end()) {
      std::erase_if(it->second, [&](const pipeline::HeldHandJoint& h) { return h.frame == frame; });
      if (it->second.empty()) c.hands.erase(it);
    }
}

void swapHands(pipeline::Constraints& c, pipeline::FrameRange frames) {
  if (frames.end <= frames.begin) throw std::invalid_argument("an empty frame range " + frames.text() + " swaps nothing");
  c.swap_hands.push_back(frames);
}

std::optional<Eigen::Vector3d> dragTarget(const geometry::PinholeCamera& camera, const Eigen::Vector3d& jointWorld, const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d inCam = camera.world_from_cam.inverse() * jointWorld;
  if (!(inCam.z() > 0)) return std::nullopt;
  return camera.unprojectWorld(pixel.x(), pixel.y(), inCam.z());
}

int nearestJoint(const geometry::PinholeCamera& camera, const HandJoints& joints, const Eigen::Vector2d& pixel, double radiusPx) {
  int best = -1;
  double bestPx = radiusPx;
  for (int j = 0; j < 21; ++j) {
    if (!joints[static_cast<std::size_t>(j)]) continue;
    const auto p = camera.projectWorld(*joints[static_cast<std::size_t>(j)]);
    if (!p) continue;
    const double d = (p->head<2>() - pixel).norm();
    if (d < bestPx) bestPx = d, best = j;
  }
  return best;
}

std::vector<std::string> stagesForFixesAt(const pipeline::Constraints& c, int frame) {
  bool object = false, hand = false;
  for (const auto& [id, list] : c.objects)
    for (const auto& h : list) object |= h.frame == frame;
  for (const auto& [side, list] : c.hands)
    for (const auto& h : list) hand |= h.frame == frame;
  std::vector<std::string> stages;
  if (object) stages.emplace_back(pipeline::stage::kObjectTrack);
  if (hand) stages.emplace_back(pipeline::stage::kHandFit);
  if (object || hand) stages.emplace_back(pipeline::stage::kJoint);
  return stages;
}

pipeline::FrameRange fixWindow(int frame, int radius, int numFrames) {
  return {std::max(0, frame - std::max(0, radius)), std::min(numFrames, frame + std::max(0, radius) + 1)};
}

}  // namespace hocap::review
