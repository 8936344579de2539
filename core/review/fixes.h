#pragma once
// The annotator's fixes as operations on the constraints the stages hold (pipeline/
// constraints.h): hold an object's pose, nudge it, hold a hand joint from a 2D drag, release a
// frame's fixes, swap the hands over a range, and which stages a fix needs to take effect. The
// GUI maps keys and mouse drags to them and draws the result; `hocap fix` maps its arguments to
// the same calls, so a scripted correction is the correction the window makes.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.h"
#include "pipeline/constraints.h"
#include "pipeline/frame_range.h"

namespace hocap::review {

using HandJoints = std::array<std::optional<Eigen::Vector3d>, 21>;  // world, MediaPipe order

// "right" (0) or "left" (1): the constraints' and the files' names of the hands.
const char* sideName(int side);

// The pose an object is shown at (and nudged from) on `frame`: the held one if a fix holds it
// there (the last fix of the frame, as the stages take it), else the pipeline's.
std::optional<Eigen::Isometry3d> shownObjectPose(const pipeline::Constraints& constraints, const std::string& objectId, int frame,
                                                 const std::optional<Eigen::Isometry3d>& worldFromObjectComputed);
// A hand's joints as shown: the pipeline's, with every joint a fix holds on `frame` in its place.
HandJoints shownHandJoints(const pipeline::Constraints& constraints, int side, int frame, const HandJoints& computed);

// A nudge of world_from_object: moved by `worldStep` (metres, world axes) and turned by
// `degreesAboutZ` about the world z axis through the object's own origin, so that what a key
// does on screen does not depend on how the object is turned.
Eigen::Isometry3d nudged(const Eigen::Isometry3d& worldFromObject, const Eigen::Vector3d& worldStep, double degreesAboutZ);

// Each replaces the fix of the same frame (and joint) if there is one.
void holdObjectPose(pipeline::Constraints& constraints, const std::string& objectId, int frame, const Eigen::Isometry3d& worldFromObject);
void holdJoint(pipeline::Constraints& constraints, int side, int frame, int joint, const Eigen::Vector3d& world);
// Every fix of `frame` for the object and the hand named (empty id or side < 0: that kind left alone).
void releaseFixes(pipeline::Constraints& constraints, int frame, const std::string& objectId, int side);
void swapHands(pipeline::Constraints& constraints, pipeline::FrameRange frames);

// A 2D drag of a joint in one camera as a 3D fix: the joint keeps its depth in that camera and
// moves to the pixel. nullopt when the joint is behind the camera.
std::optional<Eigen::Vector3d> dragTarget(const geometry::PinholeCamera& camera, const Eigen::Vector3d& jointWorld, const Eigen::Vector2d& pixel);
// The joint drawn nearest to `pixel` within `radiusPx`, or -1.
int nearestJoint(const geometry::PinholeCamera& camera, const HandJoints& joints, const Eigen::Vector2d& pixel, double radiusPx);

// What a re-optimisation around `frame` runs, in pipeline order: object-track if an object is
// held there, hand-fit if a joint is, then joint (the poses the window shows); empty when no fix
// holds anything on that frame.
std::vector<std::string> stagesForFixesAt(const pipeline::Constraints& constraints, int frame);
// The frames around `frame` that a re-optimisation runs on: `radius` each side, clipped.
pipeline::FrameRange fixWindow(int frame, int radius, int numFrames);

}  // namespace hocap::review
