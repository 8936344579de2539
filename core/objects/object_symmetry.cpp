#include "objects/object_symmetry.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "geometry/se3.h"

namespace hocap::objects {
namespace {

Eigen::Vector3d parseAxis(const std::string& text) {
  if (text == "x") return Eigen::Vector3d::UnitX();
  if (text == "y") return Eigen::Vector3d::UnitY();
  if (text == "z") return Eigen::Vector3d::UnitZ();
  Eigen::Vector3d a;
  char c1 = 0, c2 = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%lf%c%lf%c%lf%c", &a.x(), &c1, &a.y(), &c2, &a.z(), &extra) != 5 || c1 != ',' || c2 != ',')
    throw std::invalid_argument("axis '" + text + "' is not x, y, z or X,Y,Z");
  if (!a.allFinite() || a.norm() < 1e-9) throw std::invalid_argument("axis '" + text + "' has no direction");
  return a.normalized();
}

std::string axisText(const Eigen::Vector3d& a) {
  if (a.isApprox(Eigen::Vector3d::UnitX(), 1e-9)) return "x";
  if (a.isApprox(Eigen::Vector3d::UnitY(), 1e-9)) return "y";
  if (a.isApprox(Eigen::Vector3d::UnitZ(), 1e-9)) return "z";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g,%g,%g", a.x(), a.y(), a.z());
  return buf;
}

// The axis and N of a discrete set that is the N-fold rotations about one axis, if it is one.
bool nFold(const Symmetry& s, Eigen::Vector3d& axis, int& n) {
  if (s.rotations.empty()) return false;
  n = static_cast<int>(s.rotations.size()) + 1;
  const Eigen::AngleAxisd first(s.rotations.front());
  axis = first.axis();
  for (int k = 1; k < n; ++k) {
    const Eigen::Matrix3d expect = Eigen::AngleAxisd(2 * M_PI * k / n, axis).toRotationMatrix();
    bool found = false;
    for (const auto& r : s.rotations) found = found || (r - expect).norm() < 1e-6;
    if (!found) return false;
  }
  return true;
}

}  // namespace

nlohmann::json symmetryJson(const Symmetry& s) {
  switch (s.kind) {
    case Symmetry::Kind::None:
      return {{"kind", "none"}};
    case Symmetry::Kind::Continuous:
      return {{"kind", "continuous"}, {"axis", {s.axis.x(), s.axis.y(), s.axis.z()}}};
    case Symmetry::Kind::Discrete: {
      nlohmann::json rs = nlohmann::json::array();
      for (const auto& r : s.rotations) {
        nlohmann::json m = nlohmann::json::array();  // row-major 3x3: no quaternion order to state
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) m.push_back(r(i, j));
        rs.push_back(m);
      }
      return {{"kind", "discrete"}, {"rotations", rs}};
    }
  }
  return {{"kind", "none"}};
}

Symmetry symmetryFromJson(const nlohmann::json& j) {
  Symmetry s;
  try {
    // Inside the try: value() throws a type_error for a kind that is not a text.
    if (!j.is_object()) throw std::invalid_argument("symmetry is not a JSON object");
    const std::string kind = j.value("kind", "none");
    if (kind == "continuous") {
      s.kind = Symmetry::Kind::Continuous;
      const auto& a = j.at("axis");
      s.axis = Eigen::Vector3d(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
      if (!s.axis.allFinite() || s.axis.norm() < 1e-9) throw std::invalid_argument("continuous symmetry without an axis");
      s.axis.normalize();
    } else if (kind == "discrete") {
      s.kind = Symmetry::Kind::Discrete;
      for (const auto& m : j.at("rotations")) {
        Eigen::Matrix3d r;
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k) r(i, k) = m.at(static_cast<std::size_t>(3 * i + k)).get<double>();
        if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-4 || r.determinant() < 0)
          throw std::invalid_argument("a symmetry rotation that is not a rotation");
        s.rotations.push_back(r);
      }
    } else if (kind != "none") {
      throw std::invalid_argument("unknown symmetry kind '" + kind + "'");
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("symmetry: ") + e.what());
  }
  return s;
}

Symmetry parseSymmetry(const std::string& text) {
  Symmetry s;
  if (text == "none" || text.empty()) return s;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (kind == "continuous") {
    if (rest.empty()) throw std::invalid_argument("symmetry '" + text + "': continuous needs an axis, e.g. continuous:z");
    s.kind = Symmetry::Kind::Continuous;
    s.axis = parseAxis(rest);
    return s;
  }
  if (kind == "discrete") {
    const auto second = rest.rfind(':');
    if (second == std::string::npos) throw std::invalid_argument("symmetry '" + text + "': discrete needs an axis and a count, e.g. discrete:z:2");
    const Eigen::Vector3d axis = parseAxis(rest.substr(0, second));
    int n = 0;
    char extra = 0;
    if (std::sscanf(rest.c_str() + second + 1, "%d%c", &n, &extra) != 1 || n < 2 || n > 360)
      throw std::invalid_argument("symmetry '" + text + "': the count must be a whole number from 2 to 360");
    s.kind = Symmetry::Kind::Discrete;
    for (int k = 1; k < n; ++k) s.rotations.push_back(Eigen::AngleAxisd(2 * M_PI * k / n, axis).toRotationMatrix());
    return s;
  }
  throw std::invalid_argument("symmetry '" + text + "': expected none, continuous:AXIS or discrete:AXIS:N");
}

std::string describeSymmetry(const Symmetry& s) {
  switch (s.kind) {
    case Symmetry::Kind::None:
      return "none";
    case Symmetry::Kind::Continuous:
      return "continuous:" + axisText(s.axis);
    case Symmetry::Kind::Discrete: {
      Eigen::Vector3d axis;
      int n = 0;
      if (nFold(s, axis, n)) return "discrete:" + axisText(axis) + ":" + std::to_string(n);
      return "discrete (" + std::to_string(s.rotations.size() + 1) + " rotations)";
    }
  }
  return "none";
}

Eigen::Matrix3d closestEquivalent(const Eigen::Matrix3d& r, const Eigen::Matrix3d& reference, const Symmetry& s) {
  switch (s.kind) {
    case Symmetry::Kind::None:
      return r;
    case Symmetry::Kind::Continuous: {
      // With M = r^T reference and S = Rot(a, t): trace(S^T M) = a'Ma + cos t (tr M - a'Ma)
      // + sin t (a . w), w the axial vector of M - M^T; its maximum is at the atan2 below.
      const Eigen::Matrix3d m = r.transpose() * reference;
      const Eigen::Vector3d& a = s.axis;
      const Eigen::Vector3d w(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
      const double t = std::atan2(a.dot(w), m.trace() - a.dot(m * a));
      return r * Eigen::AngleAxisd(t, a).toRotationMatrix();
    }
    case Symmetry::Kind::Discrete: {
      Eigen::Matrix3d best = r;
      double bestAngle = geometry::rotationAngle(r, reference);
      for (const auto& sym : s.rotations) {
        const Eigen::Matrix3d c = r * sym;
        const double angle = geometry::rotationAngle(c, reference);
        if (angle < bestAngle) best = c, bestAngle = angle;
      }
      return best;
    }
  }
  return r;
}

double symmetricAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, const Symmetry& s) {
  return geometry::rotationAngle(closestEquivalent(a, b, s), b);
}

}  // namespace hocap::objects
