#include "synth/standin_hand.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>

#include "io/atomic_write.h"
#include "io/pickle_writer.h"

namespace hocap::synth {
namespace {

using Vec3 = Eigen::Vector3d;
using hands::HandSide;

// HO-Cap's wrist faces close the loop of these vertices, in this cyclic order.
constexpr std::array<int, 16> kWristLoop = {92, 234, 239, 279, 215, 214, 121, 78, 79, 108, 120, 119, 117, 118, 122, 38};
constexpr int kPalmRing = 16;   // vertices per palm cross-section (= the wrist loop)
constexpr int kPalmRings = 12;  // cross-sections from the wrist to the knuckles
constexpr int kFingerRing = 8;

// Fingers in MANO joint order: index (1-3), middle (4-6), little (7-9), ring (10-12), thumb (13-15).
struct FingerSpec {
  int firstJoint;
  int rings;          // 8-vertex rings from the base to the tip
  double radius;
  std::array<double, 3> bones;  // lengths MCP-PIP, PIP-DIP, DIP-tip (m)
};
constexpr std::array<FingerSpec, 5> kFingers{{
    {1, 15, 0.0085, {0.042, 0.025, 0.021}},
    {4, 16, 0.0088, {0.046, 0.028, 0.023}},
    {7, 12, 0.0072, {0.032, 0.019, 0.018}},
    {10, 15, 0.0082, {0.043, 0.026, 0.021}},
    {13, 14, 0.0100, {0.038, 0.032, 0.027}},
}};
// Palm columns of the distal ring that each long finger takes (top side; the bottom mirrors):
// index, middle, ring, little from the thumb side.
constexpr std::array<int, 4> kFingerSlot = {0, 1, 3, 2};  // MANO finger -> slot across the knuckles

struct Builder {
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  std::vector<std::array<double, hands::kManoJoints>> w;  // skinning weights per vertex
  std::array<Vec3, hands::kManoJoints> joints;
  std::array<std::vector<int>, hands::kManoJoints> jointRing;  // vertices averaged into each joint
  std::array<int, 5> tips{};
  std::vector<int> wristRing;

  int add(const Vec3& p, const std::array<double, hands::kManoJoints>& weights) {
    v.push_back(p);
    w.push_back(weights);
    return static_cast<int>(v.size()) - 1;
  }
  void tri(int a, int b, int c) { f.emplace_back(a, b, c); }
  void quad(int a, int b, int c, int d) {  // a b c d counter-clockwise seen from outside
    tri(a, b, c);
    tri(a, c, d);
  }
};

std::array<double, hands::kManoJoints> only(int j) {
  std::array<double, hands::kManoJoints> w{};
  w[static_cast<std::size_t>(j)] = 1;
  return w;
}
std::array<double, hands::kManoJoints> blend(int a, int b, double t) {
  std::array<double, hands::kManoJoints> w{};
  w[static_cast<std::size_t>(a)] += 1 - t;
  w[static_cast<std::size_t>(b)] += t;
  return w;
}

// A right hand: wrist at the origin, fingers along +x, back of the hand +y, little finger +z.
Builder buildRightHand() {
  Builder b;
  const double palmLength = 0.085, halfWidth = 0.041, halfThick = 0.013;
  // Palm cross-section: 16 points around a rounded rectangle in the y-z plane. Columns 0..7 run
  // along the top (back, y > 0) from the thumb side (-z) to the little side, 8..15 back along the
  // bottom. Each long finger's base uses 2 top and 2 bottom columns.
  auto section = [&](double x, double widthScale) {
    std::vector<Vec3> pts;
    for (int k = 0; k < kPalmRing; ++k) {
      const bool top = k < 8;
      const int col = top ? k : 15 - k;
      const double z = (-1 + 2 * (col + 0.5) / 8) * halfWidth * widthScale;
      const double edge = std::abs(z) / (halfWidth * widthScale);
      const double y = (top ? 1 : -1) * halfThick * std::sqrt(std::max(0.15, 1 - edge * edge * edge * edge));
      pts.emplace_back(x, y, z);
    }
    return pts;
  };
  std::vector<std::vector<int>> palm(kPalmRings);
  for (int r = 0; r < kPalmRings; ++r) {
    const double s = static_cast<double>(r) / (kPalmRings - 1);
    const double x = s * palmLength;
    const double widthScale = 0.72 + 0.28 * std::min(1.0, s * 1.6);  // the wrist is narrower
    for (const auto& p : section(x, widthScale)) {
      // The last rings move with the knuckles; the rest with the wrist.
      const double t = std::clamp((s - 0.8) / 0.2, 0.0, 1.0) * 0.5;
      const int slot = std::clamp(static_cast<int>((p.z() / (halfWidth * widthScale) + 1) * 2), 0, 3);
      const int finger = static_cast<int>(std::find(kFingerSlot.begin(), kFingerSlot.end(), slot) - kFingerSlot.begin());
      palm[static_cast<std::size_t>(r)].push_back(b.add(p, blend(0, kFingers[static_cast<std::size_t>(finger)].firstJoint, t)));
    }
  }
  b.wristRing = palm[0];
  b.joints[0] = Vec3::Zero();
  for (int r = 0; r + 1 < kPalmRings; ++r)
    for (int k = 0; k < kPalmRing; ++k) {
      const int k1 = (k + 1) % kPalmRing;
      const auto& A = palm[static_cast<std::size_t>(r)];
      const auto& B = palm[static_cast<std::size_t>(r + 1)];
      // The thumb leaves through the quad between rings 2-3, columns 0 top and 15 bottom (the
      // radial side): leave it out and attach the thumb's base ring to its four corners.
      if (r == 2 && k == 15) continue;
      b.quad(A[static_cast<std::size_t>(k)], A[static_cast<std::size_t>(k1)], B[static_cast<std::size_t>(k1)], B[static_cast<std::size_t>(k)]);
    }

  // A finger: from a 4-vertex base ring (shared), a 4-to-8 transition, rings of 8, a tip apex.
  auto finger = [&](const FingerSpec& spec, std::array<int, 4> base, const Vec3& mcp, const Vec3& dir, const Vec3& up) {
    const int j1 = spec.firstJoint, j2 = j1 + 1, j3 = j1 + 2;
    const Vec3 side = dir.cross(up).normalized();
    const double len = spec.bones[0] + spec.bones[1] + spec.bones[2];
    const double pip = spec.bones[0], dip = spec.bones[0] + spec.bones[1];
    b.joints[static_cast<std::size_t>(j1)] = mcp;
    b.joints[static_cast<std::size_t>(j2)] = mcp + pip * dir;
    b.joints[static_cast<std::size_t>(j3)] = mcp + dip * dir;
    auto weightAt = [&](double s) {
      constexpr double band = 0.005;  // blend over +-5 mm around each joint
      if (s < pip - band) return only(j1);
      if (s < pip + band) return blend(j1, j2, (s - pip + band) / (2 * band));
      if (s < dip - band) return only(j2);
      if (s < dip + band) return blend(j2, j3, (s - dip + band) / (2 * band));
      return only(j3);
    };
    // Ring positions: the last one just short of the tip; rings land exactly at PIP and DIP so
    // that the joint regressor (ring centroids) recovers the joints.
    std::vector<double> at;
    const int n = spec.rings;
    const int pipRing = std::max(2, static_cast<int>(std::lround(n * pip / len)));
    const int dipRing = std::max(pipRing + 2, static_cast<int>(std::lround(n * dip / len)));
    for (int i = 0; i < n; ++i) {
      double s;
      if (i <= pipRing) s = pip * i / pipRing;
      else if (i <= dipRing) s = pip + (dip - pip) * (i - pipRing) / (dipRing - pipRing);
      else s = dip + (len * 0.93 - dip) * (i - dipRing) / (n - 1 - dipRing);
      at.push_back(std::max(s, 0.004));
    }
    std::vector<std::vector<int>> rings;
    for (int i = 0; i < n; ++i) {
      const double s = at[static_cast<std::size_t>(i)];
      const double taper = 1.0 - 0.25 * s / len;
      std::vector<int> ring;
      for (int k = 0; k < kFingerRing; ++k) {
        // Same angular convention as the base ring: start on top at the thumb side.
        const double a = M_PI / 2 + M_PI / kFingerRing - 2 * M_PI * (k + 0.5) / kFingerRing;
        const Vec3 p = mcp + s * dir + spec.radius * taper * (std::sin(a) * up - std::cos(a) * side * -1.0);
        ring.push_back(b.add(p, weightAt(s)));
      }
      rings.push_back(ring);
    }
    b.jointRing[static_cast<std::size_t>(j1)].assign(base.begin(), base.end());
    b.jointRing[static_cast<std::size_t>(j2)] = rings[static_cast<std::size_t>(pipRing)];
    b.jointRing[static_cast<std::size_t>(j3)] = rings[static_cast<std::size_t>(dipRing)];
    // Transition: each base edge (a -> c) meets two ring vertices.
    const auto& r0 = rings[0];
    for (int k = 0; k < 4; ++k) {
      const int a = base[static_cast<std::size_t>(k)], c = base[static_cast<std::size_t>((k + 1) % 4)];
      const int n0 = r0[static_cast<std::size_t>(2 * k)], n1 = r0[static_cast<std::size_t>(2 * k + 1)], n2 = r0[static_cast<std::size_t>((2 * k + 2) % 8)];
      b.tri(a, c, n1);
      b.tri(a, n1, n0);
      b.tri(c, n2, n1);
    }
    for (std::size_t i = 0; i + 1 < rings.size(); ++i)
      for (int k = 0; k < kFingerRing; ++k) {
        const int k1 = (k + 1) % kFingerRing;
        b.quad(rings[i][static_cast<std::size_t>(k)], rings[i][static_cast<std::size_t>(k1)], rings[i + 1][static_cast<std::size_t>(k1)],
               rings[i + 1][static_cast<std::size_t>(k)]);
      }
    const int tip = b.add(mcp + len * dir, only(j3));
    const auto& last = rings.back();
    for (int k = 0; k < kFingerRing; ++k) b.tri(last[static_cast<std::size_t>(k)], last[static_cast<std::size_t>((k + 1) % kFingerRing)], tip);
    return tip;
  };

  // Long fingers on the knuckle ring. Base ring order: top left, top right, bottom right, bottom
  // left as seen looking down the finger, so the transition faces point outwards.
  const auto& knuckles = palm.back();
  const std::array<int, 4> fingerOfSlot = {0, 1, 3, 2};
  for (int slot = 0; slot < 4; ++slot) {
    const int mano = fingerOfSlot[static_cast<std::size_t>(slot)];
    const auto& spec = kFingers[static_cast<std::size_t>(mano)];
    const int c0 = 2 * slot, c1 = 2 * slot + 1;
    const std::array<int, 4> base = {knuckles[static_cast<std::size_t>(c0)], knuckles[static_cast<std::size_t>(c1)],
                                     knuckles[static_cast<std::size_t>(15 - c1)], knuckles[static_cast<std::size_t>(15 - c0)]};
    Vec3 mcp = Vec3::Zero();
    for (int i : base) mcp += b.v[static_cast<std::size_t>(i)] / 4;
    const double fan = (slot - 1.5) * 0.06;  // fingers fan out slightly
    const Vec3 dir = Vec3(std::cos(fan), 0, std::sin(fan)).normalized();
    b.tips[static_cast<std::size_t>(mano)] = finger(spec, base, mcp, dir, Vec3::UnitY());
  }
  // Webbing between neighbouring fingers: the knuckle ring's edges no finger took.
  for (int slot = 0; slot < 3; ++slot) {
    const int t0 = 2 * slot + 1, t1 = 2 * slot + 2;
    b.quad(knuckles[static_cast<std::size_t>(t0)], knuckles[static_cast<std::size_t>(t1)], knuckles[static_cast<std::size_t>(15 - t1)],
           knuckles[static_cast<std::size_t>(15 - t0)]);
  }
  // The thumb from its hole on the radial side (rings 2-3, column 0 top / 15 bottom).
  {
    const auto& A = palm[2];
    const auto& B = palm[3];
    // The same cyclic order as the quad it replaces, so the thumb continues its orientation.
    const std::array<int, 4> base = {A[15], A[0], B[0], B[15]};
    Vec3 cmc = Vec3::Zero();
    for (int i : base) cmc += b.v[static_cast<std::size_t>(i)] / 4;
    b.joints[13] = cmc;
    const Vec3 dir = Vec3(0.75, -0.25, -0.62).normalized();
    const Vec3 up = Vec3(0.3, 1.0, 0.25).normalized();
    const Vec3 upOrtho = (up - up.dot(dir) * dir).normalized();
    const int tip = finger(kFingers[4], base, cmc, dir, upOrtho);
    b.tips[4] = tip;
  }
  // Joint regressor rings of the wrist: the wrist ring.
  b.jointRing[0] = b.wristRing;
  return b;
}

// Splits the largest faces at their centroids until the face count is MANO's.
void splitToFaceCount(Builder& b, std::size_t faces) {
  while (b.f.size() < faces) {
    std::size_t best = 0;
    double bestArea = -1;
    for (std::size_t i = 0; i < b.f.size(); ++i) {
      const auto& t = b.f[i];
      const double area = (b.v[static_cast<std::size_t>(t[1])] - b.v[static_cast<std::size_t>(t[0])]).cross(b.v[static_cast<std::size_t>(t[2])] - b.v[static_cast<std::size_t>(t[0])]).norm();
      if (area > bestArea) {
        bestArea = area;
        best = i;
      }
    }
    const auto t = b.f[best];
    Vec3 c = Vec3::Zero();
    std::array<double, hands::kManoJoints> w{};
    for (int k = 0; k < 3; ++k) {
      c += b.v[static_cast<std::size_t>(t[k])] / 3;
      for (std::size_t j = 0; j < w.size(); ++j) w[j] += b.w[static_cast<std::size_t>(t[k])][j] / 3;
    }
    const int m = b.add(c, w);
    b.f[best] = Eigen::Vector3i(t[0], t[1], m);
    b.tri(t[1], t[2], m);
    b.tri(t[2], t[0], m);
  }
}

// Full axis-angle of the 15 finger joints (MANO order) for a grasp of the given shape.
Eigen::Matrix<double, 45, 1> graspAxisAngles(HandSide side, double curl, double spread, double thumbOpposition) {
  Eigen::Matrix<double, 45, 1> full = Eigen::Matrix<double, 45, 1>::Zero();
  const double mirror = side == HandSide::Left ? -1.0 : 1.0;
  // Flexion curls a finger toward the palm (-y): about -z for the right hand's fingers (+x).
  const std::array<double, 4> spreadOf = {-1.0, 0.0, 1.6, 0.8};  // index, middle, little, ring
  for (int finger = 0; finger < 4; ++finger)
    for (int k = 0; k < 3; ++k) {
      const int joint = 1 + finger * 3 + k;
      const double flex = curl * (k == 0 ? 1.2 : k == 1 ? 1.5 : 1.0);
      Vec3 aa(0, 0, -flex);
      if (k == 0) aa.y() += spread * 0.15 * spreadOf[static_cast<std::size_t>(finger)];
      aa.x() *= mirror;  // mirroring z flips the x and y components of an axis-angle
      aa.y() *= mirror;
      full.segment<3>(3 * (joint - 1)) = aa;
    }
  for (int k = 0; k < 3; ++k) {
    const int joint = 13 + k;
    Vec3 aa = thumbOpposition * (k == 0 ? Vec3(0.6, 0.3, -0.4) : Vec3(0.1, 0.0, -0.6 - 0.3 * k)) * (0.5 + 0.5 * curl);
    aa.x() *= mirror;
    aa.y() *= mirror;
    full.segment<3>(3 * (joint - 1)) = aa;
  }
  return full;
}

}  // namespace

hands::ManoModel makeStandinHand(HandSide side) {
  Builder b = buildRightHand();
  splitToFaceCount(b, hands::kManoFaces);
  // Renumber: the wrist loop and the fingertips take MANO's ids, the rest fill in order.
  const auto tipIds = hands::manoFingertipVertices(side);  // thumb, index, middle, ring, little
  std::vector<int> newId(b.v.size(), -1);
  std::vector<bool> taken(hands::kManoVertices, false);
  // The loop's direction must make HO-Cap's wrist faces wind like the rest of the surface.
  auto assignWrist = [&](bool reversed) {
    for (int k = 0; k < kPalmRing; ++k) {
      const int id = kWristLoop[static_cast<std::size_t>(reversed ? (kPalmRing - k) % kPalmRing : k)];
      newId[static_cast<std::size_t>(b.wristRing[static_cast<std::size_t>(k)])] = id;
    }
  };
  const std::array<int, 5> manoOrderOfTip = {4, 0, 1, 3, 2};  // tips[] is in MANO finger order
  for (int i = 0; i < 5; ++i) newId[static_cast<std::size_t>(b.tips[static_cast<std::size_t>(manoOrderOfTip[static_cast<std::size_t>(i)])])] = tipIds[static_cast<std::size_t>(i)];
  assignWrist(false);
  // Every other vertex takes the lowest free id, in the order it was built.
  for (int id : newId)
    if (id >= 0) taken[static_cast<std::size_t>(id)] = true;
  int next = 0;
  for (auto& id : newId) {
    if (id >= 0) continue;
    while (taken[static_cast<std::size_t>(next)]) ++next;
    id = next;
    taken[static_cast<std::size_t>(next)] = true;
  }
  hands::ManoModel m;
  m.side = side;
  const int V = hands::kManoVertices;
  auto build = [&]() {
    m.vTemplate.resize(V, 3);
    m.weights = Eigen::MatrixXd::Zero(V, hands::kManoJoints);
    for (std::size_t i = 0; i < b.v.size(); ++i) {
      const int id = newId[i];
      m.vTemplate.row(id) = b.v[i].transpose();
      for (int j = 0; j < hands::kManoJoints; ++j) m.weights(id, j) = b.w[i][static_cast<std::size_t>(j)];
    }
    m.faces.resize(hands::kManoClosedFaces, 3);
    for (std::size_t i = 0; i < b.f.size(); ++i)
      for (int k = 0; k < 3; ++k) m.faces(static_cast<Eigen::Index>(i), k) = newId[static_cast<std::size_t>(b.f[i][k])];
  };
  build();
  // HO-Cap's closing faces (right-hand winding, as in hocap-format.md).
  static constexpr int kWristFaces[14][3] = {{92, 38, 234}, {234, 38, 239}, {38, 122, 239}, {239, 122, 279}, {122, 118, 279},
                                             {279, 118, 215}, {118, 117, 215}, {215, 117, 214}, {117, 119, 214}, {214, 119, 121},
                                             {119, 120, 121}, {121, 120, 78}, {120, 108, 78}, {78, 108, 79}};
  // The cap runs the loop backwards (92 -> 38 ... 234 -> 92): the surface must run it forwards,
  // i.e. hold the directed edge 92 -> 234.
  auto holdsForwardLoop = [&]() {
    for (int i = 0; i < hands::kManoFaces; ++i)
      for (int k = 0; k < 3; ++k)
        if (m.faces(i, k) == kWristLoop[0] && m.faces(i, (k + 1) % 3) == kWristLoop[1]) return true;
    return false;
  };
  if (!holdsForwardLoop()) {
    assignWrist(true);
    build();
  }
  for (int i = 0; i < 14; ++i) m.faces.row(hands::kManoFaces + i) << kWristFaces[i][0], kWristFaces[i][1], kWristFaces[i][2];

  if (side == HandSide::Left) {
    // The mirror image in z; windings flip so normals stay outward (HO-Cap reverses the wrist
    // faces for the left hand for the same reason).
    m.vTemplate.col(2) *= -1;
    for (int i = 0; i < hands::kManoClosedFaces; ++i) std::swap(m.faces(i, 1), m.faces(i, 2));
  }

  // Joint regressor: each joint the mean of its ring (the wrist: the wrist ring).
  m.jRegressor = Eigen::MatrixXd::Zero(hands::kManoJoints, V);
  for (int j = 0; j < hands::kManoJoints; ++j) {
    const auto& ring = b.jointRing[static_cast<std::size_t>(j)];
    for (int i : ring) m.jRegressor(j, newId[static_cast<std::size_t>(i)]) = 1.0 / static_cast<double>(ring.size());
  }
  m.parents = {-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14};

  std::mt19937_64 rng(side == HandSide::Right ? 1234 : 4321);
  std::normal_distribution<double> gauss(0, 1);
  // Shape: beta0 scales about the wrist, beta1 lengthens the fingers, beta2 widens the palm;
  // the rest swell and thin the surface along its normals in smooth patterns of falling size,
  // like MANO's later principal components. Along the normal, not along one fixed direction:
  // a field that moves every vertex the same way is a translation of the whole hand, which the
  // pose absorbs, and no fit could tell such a beta from the hand's position.
  m.shapeDirs = Eigen::MatrixXd::Zero(3 * V, hands::kManoShapes);
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(V, 3);
  for (int f = 0; f < m.faces.rows(); ++f) {
    const Vec3 p0 = m.vTemplate.row(m.faces(f, 0)).transpose(), p1 = m.vTemplate.row(m.faces(f, 1)).transpose(),
               p2 = m.vTemplate.row(m.faces(f, 2)).transpose();
    const Vec3 n = (p1 - p0).cross(p2 - p0);  // area-weighted
    for (int k = 0; k < 3; ++k) normals.row(m.faces(f, k)) += n.transpose();
  }
  normals.rowwise().normalize();
  std::array<Vec3, hands::kManoShapes> fieldDir;
  for (auto& d : fieldDir) d = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  for (int i = 0; i < V; ++i) {
    const Vec3 p = m.vTemplate.row(i).transpose();
    for (int k = 0; k < 3; ++k) {
      m.shapeDirs(3 * i + k, 0) = 0.04 * p[k];
      m.shapeDirs(3 * i + k, 1) = k == 0 ? 0.06 * std::max(0.0, p.x() - 0.08) : 0.0;
      m.shapeDirs(3 * i + k, 2) = k == 2 ? 0.05 * p.z() : 0.0;
    }
    for (int s = 3; s < hands::kManoShapes; ++s) {
      const auto si = static_cast<std::size_t>(s);
      const double amplitude = 0.003 * std::pow(0.85, s - 3), wavenumber = 25.0 + 5.0 * (s - 3);  // 3 mm down to 1.1 mm
      const double h = amplitude * std::cos(wavenumber * p.dot(fieldDir[si]) + s);
      for (int k = 0; k < 3; ++k) m.shapeDirs(3 * i + k, s) = h * normals(i, k);
    }
  }
  // Pose blend shapes: a small bulge along the vertex's direction from its joint.
  m.poseDirs = Eigen::MatrixXd::Zero(3 * V, hands::kManoPoseBlends);
  for (int i = 0; i < V; ++i) {
    const Vec3 p = m.vTemplate.row(i).transpose();
    for (int j = 1; j < hands::kManoJoints; ++j) {
      const double w = m.weights(i, j);
      if (w == 0) continue;
      Vec3 jp = Vec3::Zero();
      for (int v = 0; v < V; ++v) jp += m.jRegressor(j, v) * m.vTemplate.row(v).transpose();
      const Vec3 out = (p - jp).normalized();
      for (int e = 0; e < 9; ++e)
        for (int k = 0; k < 3; ++k) m.poseDirs(3 * i + k, (j - 1) * 9 + e) = 0.001 * w * out[k] * ((e % 4 == 0) ? -1.0 : 0.3);
    }
  }
  // An orthonormal PCA basis (rows), and a mean pose with the fingers slightly bent.
  Eigen::MatrixXd g(hands::kManoPcaComponents, hands::kManoPcaComponents);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) g(r, c) = gauss(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
  m.handsComponents = qr.householderQ();
  m.handsMean = graspAxisAngles(side, 0.2, 0.0, 0.3);  // MANO's mean hand is relaxed, not flat
  return m;
}

Eigen::Matrix<double, 45, 1> graspCoefficients(const hands::ManoModel& m, double curl, double spread, double thumbOpposition) {
  return m.handsComponents * (graspAxisAngles(m.side, curl, spread, thumbOpposition) - m.handsMean);
}

void writeManoPickle(const std::filesystem::path& path, const hands::ManoModel& m) {
  using io::NpyArray;
  const auto V = static_cast<std::size_t>(hands::kManoVertices);
  const auto J = static_cast<std::size_t>(hands::kManoJoints);
  auto dense = [](const Eigen::MatrixXd& mat, std::vector<std::size_t> shape) {
    std::vector<double> v(static_cast<std::size_t>(mat.size()));
    for (Eigen::Index r = 0; r < mat.rows(); ++r)
      for (Eigen::Index c = 0; c < mat.cols(); ++c) v[static_cast<std::size_t>(r * mat.cols() + c)] = mat(r, c);
    return NpyArray::from<double>(std::move(shape), v);
  };
  io::PickleWriter w;
  w.emptyDict();
  w.mark();
  w.str("v_template");
  w.ndarray(dense(m.vTemplate, {V, 3}));
  w.str("shapedirs");  // (778, 3, 10): row 3v+k of shapeDirs is [v, k, :]
  w.ndarray(dense(m.shapeDirs, {V, 3, static_cast<std::size_t>(hands::kManoShapes)}));
  w.str("posedirs");
  w.ndarray(dense(m.poseDirs, {V, 3, static_cast<std::size_t>(hands::kManoPoseBlends)}));
  w.str("weights");
  w.ndarray(dense(m.weights, {V, J}));
  // J_regressor as scipy's csc_matrix: column-compressed.
  {
    std::vector<double> data;
    std::vector<std::int32_t> indices, indptr{0};
    for (Eigen::Index c = 0; c < m.jRegressor.cols(); ++c) {
      for (Eigen::Index r = 0; r < m.jRegressor.rows(); ++r)
        if (m.jRegressor(r, c) != 0) {
          data.push_back(m.jRegressor(r, c));
          indices.push_back(static_cast<std::int32_t>(r));
        }
      indptr.push_back(static_cast<std::int32_t>(data.size()));
    }
    w.str("J_regressor");
    w.cscMatrix(J, V, NpyArray::from<double>({data.size()}, data), NpyArray::from<std::int32_t>({indices.size()}, indices),
                NpyArray::from<std::int32_t>({indptr.size()}, indptr));
  }
  {
    std::vector<std::uint32_t> f;
    for (int i = 0; i < hands::kManoFaces; ++i)
      for (int k = 0; k < 3; ++k) f.push_back(static_cast<std::uint32_t>(m.faces(i, k)));
    w.str("f");
    w.ndarray(NpyArray::from<std::uint32_t>({static_cast<std::size_t>(hands::kManoFaces), 3}, f));
  }
  {
    std::vector<std::int64_t> kt(2 * J);
    for (std::size_t j = 0; j < J; ++j) {
      kt[j] = m.parents[j] < 0 ? 4294967295LL : m.parents[j];  // MANO stores the root's parent as uint32 max
      kt[J + j] = static_cast<std::int64_t>(j);
    }
    w.str("kintree_table");
    w.ndarray(NpyArray::from<std::int64_t>({2, J}, kt));
  }
  Eigen::MatrixXd joints = m.jRegressor * m.vTemplate.cast<double>();
  w.str("J");
  w.ndarray(dense(joints, {J, 3}));
  w.str("hands_components");
  w.ndarray(dense(m.handsComponents, {45, 45}));
  w.str("hands_mean");
  w.ndarray(dense(m.handsMean.transpose(), {45}));
  w.str("hands_coeffs");
  w.ndarray(dense(Eigen::MatrixXd::Zero(1, 45), {1, 45}));
  w.str("bs_type");
  w.str("lrotmin");
  w.str("bs_style");
  w.str("lbs");
  w.setItemsFromMark();
  const auto bytes = w.finish();
  io::writeFileAtomic(path, bytes);
}

}  // namespace hocap::synth
