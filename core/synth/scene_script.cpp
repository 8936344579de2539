#include "synth/scene_script.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "geometry/se3.h"
#include "sdf/mesh_distance.h"
#include "synth/mesh_tools.h"
#include "synth/standin_hand.h"

namespace hocap::synth {
namespace {

using Vec3 = Eigen::Vector3d;
using Iso = Eigen::Isometry3d;

// Minimum-jerk profile: zero velocity and acceleration at both ends.
double minJerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10 - 15 * t + 6 * t * t);
}
// Position of t in [a, b] mapped to [0, 1].
double phase(double t, double a, double b) { return std::clamp((t - a) / (b - a), 0.0, 1.0); }

Iso lerpPose(const Iso& a, const Iso& b, double s) { return geometry::interpolate(a, b, minJerk(s)); }

Iso restPose(const Vec3& xy, double yaw, double halfHeight) {
  Iso p = Iso::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.translation() = Vec3(xy.x(), xy.y(), halfHeight + 0.001);
  return p;
}

// A hand (world_from_hand with hand x = fingers, y = back of the hand) grasping an object from
// above, approaching along the horizontal direction `d`.
Iso graspPose(const Iso& object, double halfHeight, const Vec3& d) {
  const Vec3 x = (d - 0.35 * Vec3::UnitZ()).normalized();
  const Vec3 y = (Vec3::UnitZ() - Vec3::UnitZ().dot(x) * x).normalized();
  Iso h = Iso::Identity();
  h.linear().col(0) = x;
  h.linear().col(1) = y;
  h.linear().col(2) = x.cross(y);
  // Object centre at hand (0.085, -(r + 0.015), 0): under the palm, between the fingers.
  h.translation() = object.translation() - 0.085 * x + (halfHeight + 0.015) * y;
  return h;
}

Iso homePose(int side) {
  Iso h = Iso::Identity();
  const Vec3 x = Vec3(side == 0 ? -0.3 : 0.3, 1, -0.3).normalized();
  const Vec3 y = (Vec3::UnitZ() - Vec3::UnitZ().dot(x) * x).normalized();
  h.linear().col(0) = x;
  h.linear().col(1) = y;
  h.linear().col(2) = x.cross(y);
  h.translation() = Vec3(side == 0 ? 0.32 : -0.32, -0.36, 0.16);
  return h;
}

struct HandState {
  Iso pose = Iso::Identity();  // world_from_hand at the wrist
  double curl = 0.1;
};

// A task: one hand (or two, with a handover) moves one object from its rest pose to a target.
struct Task {
  int object = 0;
  int first = 0, last = 0;  // frames [first, last)
  int carrier = 0;          // side that picks it up
  int receiver = -1;        // side that takes it over, or -1
  Iso from, to;             // rest poses
  double yawTurn = 0;
};

// Out to `peakDeg` about a tumbling axis and back over [a, b) of a task's phase, the profile
// scaled so that the fastest frame turns `peakRateDeg` whatever the task's length.
Iso spin(double tau, double a, double b, int taskFrames, double peakRateDeg) {
  const double half = 0.5 * (b - a);
  // A minimum-jerk move over `half` of the phase peaks at 1.875 times its mean rate.
  const double peakDeg = peakRateDeg * half * std::max(1, taskFrames) / 1.875;
  const double angle = peakDeg * (minJerk(phase(tau, a, a + half)) - minJerk(phase(tau, a + half, b)));
  Iso r = Iso::Identity();
  r.linear() = Eigen::AngleAxisd(angle * M_PI / 180, Vec3(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  return r;
}

}  // namespace

HardCase parseHardCase(const std::string& name) {
  for (const auto c : {HardCase::None, HardCase::FastTurn, HardCase::Thin, HardCase::Occluded, HardCase::LeaveView})
    if (hardCaseName(c) == name) return c;
  throw std::invalid_argument("unknown hard case '" + name + "' (none, fast-turn, thin, occluded, leave-view)");
}

std::string hardCaseName(HardCase c) {
  switch (c) {
    case HardCase::None: return "none";
    case HardCase::FastTurn: return "fast-turn";
    case HardCase::Thin: return "thin";
    case HardCase::Occluded: return "occluded";
    case HardCase::LeaveView: return "leave-view";
  }
  return "none";
}

io::TriangleMesh occluderMesh() { return makeBox({0.20, 0.20, 0.02}); }

std::vector<SceneFrame> scriptScene(const std::vector<SynthObject>& objects, const std::array<const hands::ManoModel*, 2>& models,
                                    const std::array<double, 10>& betas, const ScriptOptions& opt) {
  std::mt19937_64 rng(opt.seed * 0x9E3779B97F4A7C15ULL + 17);
  std::uniform_real_distribution<double> uni(-1, 1);
  const int K = static_cast<int>(objects.size());
  const int N = opt.frames;
  std::vector<int> sides;
  if (opt.right) sides.push_back(0);
  if (opt.left) sides.push_back(1);

  // Rest poses spread across the table; targets shifted and turned.
  std::vector<Iso> rest(static_cast<std::size_t>(K));
  std::vector<Task> tasks;
  for (int i = 0; i < K; ++i) {
    const double x = K == 1 ? 0.0 : -0.28 + 0.56 * i / (K - 1);
    rest[static_cast<std::size_t>(i)] = restPose(Vec3(x + 0.03 * uni(rng), 0.10 * (i % 2 ? -1 : 1) + 0.03 * uni(rng), 0), M_PI * uni(rng),
                                                 objects[static_cast<std::size_t>(i)].half_height);
  }
  // Radius of an object's footprint on the table, about its centre.
  auto footprint = [&](int i) {
    double r = 0;
    for (const auto& v : objects[static_cast<std::size_t>(i)].mesh.vertices) r = std::max(r, std::hypot(double(v.x()), double(v.y())));
    return r;
  };
  for (int i = 0; i < K && !sides.empty(); ++i) {
    Task t;
    t.object = i;
    t.first = N * i / K;
    t.last = N * (i + 1) / K;
    t.carrier = sides[static_cast<std::size_t>(i) % sides.size()];
    t.receiver = sides.size() == 2 && i % 2 == 0 ? 1 - t.carrier : -1;
    t.from = rest[static_cast<std::size_t>(i)];
    // A free spot: clear of every other object where it will be when this one lands.
    Vec3 target = Vec3::Zero();
    for (int attempt = 0; attempt < 200; ++attempt) {
      target = Vec3(0.38 * uni(rng), 0.2 * uni(rng), 0);
      bool clear = (target - t.from.translation()).head<2>().norm() > 0.15;
      for (int k = 0; k < K && clear; ++k) {
        if (k == i) continue;
        const Vec3 other = k < i ? tasks[static_cast<std::size_t>(k)].to.translation() : rest[static_cast<std::size_t>(k)].translation();
        clear = (target - other).head<2>().norm() > footprint(i) + footprint(k) + 0.03;
      }
      if (clear) break;
    }
    t.yawTurn = 0.8 * uni(rng);
    t.to = restPose(target, 0, objects[static_cast<std::size_t>(i)].half_height);
    t.to.linear() = Eigen::AngleAxisd(t.yawTurn, Vec3::UnitZ()) * t.from.linear();
    tasks.push_back(t);
  }

  std::array<Vec3, 2> j0{Vec3::Zero(), Vec3::Zero()};  // wrist joint J0(beta) in the model frame
  for (int s = 0; s < 2; ++s) {
    if (!models[static_cast<std::size_t>(s)]) continue;
    const auto& m = *models[static_cast<std::size_t>(s)];
    Eigen::VectorXd shaped = Eigen::Map<const Eigen::VectorXd>(m.vTemplate.data(), 3 * hands::kManoVertices);  // row-major: 3v + k
    for (int b = 0; b < hands::kManoShapes; ++b) shaped += m.shapeDirs.col(b) * betas[static_cast<std::size_t>(b)];
    for (int v = 0; v < hands::kManoVertices; ++v) j0[static_cast<std::size_t>(s)] += m.jRegressor(0, v) * shaped.segment<3>(3 * v);
  }

  // A grasp placed by rule sinks the fingers into objects wider than tall; each grasp is moved
  // out of its object once, with the hand as it closes on it (curl 0.6), so that the whole carry,
  // the hand and object moving together, stays clear of it without a frame-by-frame push.
  std::vector<sdf::MeshDistance> distance;
  for (const auto& o : objects) distance.emplace_back(o.mesh);
  // A hand wrapped round an object can be inside it on both sides, where no shift helps: then it
  // closes less (curl 0.6 down to 0.3).
  struct Grasp {
    Iso pose;
    double curl;
  };
  std::map<std::pair<int, int>, Grasp> settled;  // (task, 0 carrier / 1 receiver) -> grasp
  auto settle = [&](int task, int role, const Iso& grasp, int side, const Iso& object, int k) {
    const auto key = std::make_pair(task, role);
    if (const auto it = settled.find(key); it != settled.end()) return it->second;
    Grasp g{grasp, 0.6};
    if (const auto* model = models[static_cast<std::size_t>(side)])
      for (double curl : {0.6, 0.5, 0.4, 0.3}) {
        Iso h = grasp;
        double deepest = 0;
        const Iso objectFromWorld = object.inverse();
        for (int round = 0; round < 10; ++round) {
        Pose51 p = Pose51::Zero();
        p.head<3>() = geometry::axisAngleFromRotation(h.linear());
        p.segment<45>(3) = graspCoefficients(*model, curl, 0.3, 0.4 + 0.6 * curl);
        p.tail<3>() = h.translation() - j0[static_cast<std::size_t>(side)];
        const auto out = hands::forward(*model, p, betas);
        deepest = 0.0005;
        Vec3 push = Vec3::Zero();
        for (Eigen::Index v = 0; v < out.vertices.rows(); ++v) {
          const Vec3 q = objectFromWorld * Vec3(out.vertices.row(v).transpose());
          if ((q.array() < distance[static_cast<std::size_t>(k)].boxMin().array()).any() ||
              (q.array() > distance[static_cast<std::size_t>(k)].boxMax().array()).any())
            continue;
          const auto r = distance[static_cast<std::size_t>(k)].query(q);
          if (-r.distance <= deepest) continue;
          deepest = -r.distance;
          push = object.linear() * (r.closest - q);
        }
        if (push.isZero()) {
          deepest = 0;
          break;
        }
        h.translation() += push.normalized() * (push.norm() + 0.0005);
        }
        g = {h, curl};
        if (deepest < 0.001) break;
      }
    return settled[key] = g;
  };

  std::vector<SceneFrame> frames(static_cast<std::size_t>(N));
  for (int f = 0; f < N; ++f) {
    SceneFrame& out = frames[static_cast<std::size_t>(f)];
    std::vector<Iso> obj(static_cast<std::size_t>(K));
    for (int i = 0; i < K; ++i) {
      // Before its task an object rests where it started; after it, where it was put.
      const auto& t = tasks[static_cast<std::size_t>(std::min<int>(i, static_cast<int>(tasks.size()) - 1))];
      obj[static_cast<std::size_t>(i)] = tasks.empty() ? rest[static_cast<std::size_t>(i)] : (f < t.first ? t.from : t.to);
    }
    std::array<HandState, 2> hand;
    const double sway = 0.01 * std::sin(f / 30.0 * 1.3);
    for (int s = 0; s < 2; ++s) {
      hand[static_cast<std::size_t>(s)].pose = homePose(s);
      hand[static_cast<std::size_t>(s)].pose.translation().z() += sway * (s ? -1 : 1);
    }
    for (const auto& t : tasks) {
      if (f < t.first || f >= t.last) continue;
      const double tau = (f - t.first + 0.5) / std::max(1, t.last - t.first);
      const double hh = objects[static_cast<std::size_t>(t.object)].half_height;
      const Vec3 toObject = t.from.translation() - homePose(t.carrier).translation();
      const Vec3 d = Vec3(toObject.x(), toObject.y(), 0).normalized();
      const int ti = static_cast<int>(&t - tasks.data());
      const Grasp carried = settle(ti, 0, graspPose(t.from, hh, d), t.carrier, t.from, t.object);
      const Iso grasp = carried.pose;
      const double hold = carried.curl;
      Iso pre = grasp;
      pre.translation().z() += 0.06;
      const Iso handFromObject = grasp.inverse() * t.from;
      // The carried path: lift, travel (through the handover point), lower.
      Iso lifted = t.from;
      lifted.translation().z() += 0.18;
      Iso mid = geometry::interpolate(t.from, t.to, 0.5);
      mid.translation().z() += 0.22;
      // 0.8 m above the table: above every camera's view (the highest looks down from 0.85 m,
      // its view's top edge 0.5 m above the table's centre).
      if (opt.hard_case == HardCase::LeaveView && t.object == 0) mid.translation().z() += 0.6;
      Iso above = t.to;
      above.translation().z() += 0.12;
      auto& carrier = hand[static_cast<std::size_t>(t.carrier)];
      Iso& o = obj[static_cast<std::size_t>(t.object)];
      // Until the carrier has it, the object stays where it rests; the phases below move it.
      if (tau < 0.32) o = t.from;
      const bool handover = t.receiver >= 0;
      const double release = handover ? 0.55 : 0.82;  // the carrier lets go here
      if (tau < 0.22) {
        carrier.pose = lerpPose(homePose(t.carrier), pre, phase(tau, 0.0, 0.22));
      } else if (tau < 0.32) {
        carrier.pose = lerpPose(pre, grasp, phase(tau, 0.22, 0.32));
        carrier.curl = 0.1 + (hold - 0.1) * minJerk(phase(tau, 0.22, 0.32));
      } else if (tau < release) {
        if (!handover) {
          if (tau < 0.45) o = lerpPose(t.from, lifted, phase(tau, 0.32, 0.45));
          else if (tau < 0.7) o = tau < 0.58 ? lerpPose(lifted, mid, phase(tau, 0.45, 0.58)) : lerpPose(mid, above, phase(tau, 0.58, 0.7));
          else o = lerpPose(above, t.to, phase(tau, 0.7, 0.82));
        } else {
          o = tau < 0.42 ? lerpPose(t.from, lifted, phase(tau, 0.32, 0.42)) : lerpPose(lifted, mid, phase(tau, 0.42, 0.5));
        }
        if (opt.hard_case == HardCase::FastTurn && t.object == 0)
          o = o * (handover ? spin(tau, 0.34, 0.5, t.last - t.first, 8) : spin(tau, 0.38, 0.7, t.last - t.first, 8));
        carrier.pose = o * handFromObject.inverse();
        carrier.curl = hold;
      } else {
        // From where it let go: the handover point, or the target (here `o` is not yet this
        // frame's object pose: in a handover the receiver moves it below).
        const Iso released = handover ? mid : t.to;
        carrier.pose = lerpPose(released * handFromObject.inverse(), homePose(t.carrier), phase(tau, release, std::min(1.0, release + 0.18)));
        carrier.curl = hold - (hold - 0.1) * minJerk(phase(tau, release, release + 0.1));
      }
      if (handover) {
        // The receiver grasps the raised object from the other side, then carries it down.
        auto& receiver = hand[static_cast<std::size_t>(t.receiver)];
        const Grasp taken = settle(ti, 1, graspPose(mid, hh, Vec3(-d.x(), -d.y(), 0)), t.receiver, mid, t.object);
        const Iso midGrasp = taken.pose;
        const double held = taken.curl;
        const Iso receiverFromObject = midGrasp.inverse() * mid;
        Iso midPre = midGrasp;
        midPre.translation() -= 0.05 * midGrasp.linear().col(0);
        if (tau < 0.35) {
          // waits at home
        } else if (tau < 0.5) {
          receiver.pose = lerpPose(homePose(t.receiver), midPre, phase(tau, 0.35, 0.5));
        } else if (tau < 0.56) {
          o = mid;
          receiver.pose = lerpPose(midPre, midGrasp, phase(tau, 0.5, 0.56));
          receiver.curl = 0.1 + (held - 0.1) * minJerk(phase(tau, 0.5, 0.56));
        } else if (tau < 0.85) {
          o = tau < 0.72 ? lerpPose(mid, above, phase(tau, 0.56, 0.72)) : lerpPose(above, t.to, phase(tau, 0.72, 0.85));
          receiver.pose = o * receiverFromObject.inverse();
          receiver.curl = held;
        } else {
          receiver.pose = lerpPose(t.to * receiverFromObject.inverse(), homePose(t.receiver), phase(tau, 0.85, 1.0));
          receiver.curl = held - (held - 0.1) * minJerk(phase(tau, 0.85, 0.93));
        }
      }
    }
    out.objects = obj;
    if (opt.hard_case == HardCase::Occluded && !tasks.empty()) {
      // Over object 0 for the middle third of its carry, 1.5 cm above its top.
      const auto& t = tasks.front();
      const double tau = (f - t.first + 0.5) / std::max(1, t.last - t.first);
      if (tau >= 0.4 && tau < 0.7) {
        Iso c = Iso::Identity();
        c.translation() = obj[0].translation() + Vec3(0, 0, objects[0].half_height + 0.025);
        out.occluder = c;
      }
    }
    for (int s : sides) {
      if (!models[static_cast<std::size_t>(s)]) continue;
      const auto& h = hand[static_cast<std::size_t>(s)];
      Pose51 p = Pose51::Zero();
      p.head<3>() = geometry::axisAngleFromRotation(h.pose.linear());
      p.segment<45>(3) = graspCoefficients(*models[static_cast<std::size_t>(s)], h.curl, 0.3, 0.4 + 0.6 * h.curl);
      // MANO rotates about J0(beta) and adds t: the wrist lands at J0 + t.
      p.tail<3>() = h.pose.translation() - j0[static_cast<std::size_t>(s)];
      out.hands[static_cast<std::size_t>(s)] = p;
    }
  }
  separateHandsFromObjects(frames, objects, models, betas);
  return frames;
}

void separateHandsFromObjects(std::vector<SceneFrame>& frames, const std::vector<SynthObject>& objects,
                              const std::array<const hands::ManoModel*, 2>& models, const std::array<double, 10>& betas, double tolerance) {
  std::vector<sdf::MeshDistance> distance;
  for (const auto& o : objects) distance.emplace_back(o.mesh);
  // The way out for one hand in one frame: the deepest vertex inside any object moves out by
  // its depth, a few times, as the next deepest may be in another object or another finger.
  // At most `limit` in all: deeper means the script passes the hand through an object.
  auto wayOut = [&](const SceneFrame& frame, int s, Pose51 pose, double limit) {
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (int round = 0; round < 8; ++round) {
      const auto out = hands::forward(*models[static_cast<std::size_t>(s)], pose, betas);
      double deepest = tolerance;
      Eigen::Vector3d push = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < objects.size(); ++k) {
        const Iso objectFromWorld = frame.objects[k].inverse();
        const Eigen::Vector3d lo = distance[k].boxMin(), hi = distance[k].boxMax();
        for (Eigen::Index v = 0; v < out.vertices.rows(); ++v) {
          const Eigen::Vector3d p = objectFromWorld * Eigen::Vector3d(out.vertices.row(v).transpose());
          if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
          const auto r = distance[k].query(p);
          if (-r.distance <= deepest) continue;
          deepest = -r.distance;
          push = frame.objects[k].linear() * (r.closest - p);
        }
      }
      if (push.isZero()) break;
      const Eigen::Vector3d step = push.normalized() * (push.norm() + 0.5 * tolerance);
      if ((total + step).norm() > limit) break;
      total += step;
      pose.tail<3>() += step;
    }
    return total;
  };
  // Pushes per frame; each frame then takes the largest push within 3 frames (so that smoothing
  // does not leave a deep frame short), smoothed over time (Gaussian, sigma 2 frames) so the
  // hand eases off the object as a hand would; what is left is pushed out frame by frame.
  const int N = static_cast<int>(frames.size());
  for (int s = 0; s < 2; ++s) {
    if (!models[static_cast<std::size_t>(s)]) continue;
    std::vector<Eigen::Vector3d> push(static_cast<std::size_t>(N), Eigen::Vector3d::Zero()), widest = push;
    for (int f = 0; f < N; ++f)
      if (const auto& pose = frames[static_cast<std::size_t>(f)].hands[static_cast<std::size_t>(s)])
        push[static_cast<std::size_t>(f)] = wayOut(frames[static_cast<std::size_t>(f)], s, *pose, 0.04);
    for (int f = 0; f < N; ++f)
      for (int g = std::max(0, f - 3); g <= std::min(N - 1, f + 3); ++g)
        if (push[static_cast<std::size_t>(g)].norm() > widest[static_cast<std::size_t>(f)].norm()) widest[static_cast<std::size_t>(f)] = push[static_cast<std::size_t>(g)];
    for (int f = 0; f < N; ++f) {
      auto& pose = frames[static_cast<std::size_t>(f)].hands[static_cast<std::size_t>(s)];
      if (!pose) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double wsum = 0;
      for (int g = std::max(0, f - 6); g <= std::min(N - 1, f + 6); ++g) {
        const double w = std::exp(-0.125 * (g - f) * (g - f));
        sum += w * widest[static_cast<std::size_t>(g)], wsum += w;
      }
      pose->tail<3>() += sum / wsum;
      pose->tail<3>() += wayOut(frames[static_cast<std::size_t>(f)], s, *pose, 0.04);
    }
  }
}

}  // namespace hocap::synth
