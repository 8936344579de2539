#include "io/pose_text.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <locale>
#include <sstream>
#include <vector>

#include "geometry/se3.h"
#include "io/format_error.h"

namespace hocap::io {

PoseText readPoseText(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(path, std::filesystem::exists(path) ? "cannot be opened" : "file is missing");
  in.imbue(std::locale::classic());
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    try {
      std::size_t used = 0;
      const double x = std::stod(token, &used);
      if (used != token.size()) throw std::invalid_argument(token);
      v.push_back(x);
    } catch (const std::exception&) {
      throw FormatError(path, "'" + token + "' is not a number");
    }
  }
  if (v.size() != 7 && v.size() != 8) throw FormatError(path, "expected 7 values (qx qy qz qw tx ty tz), found " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw FormatError(path, "holds NaN or infinite values");
  PoseText out;
  if (v.size() == 8) out.valid_flag = v[7] != 0;
  bool failed = true;
  for (std::size_t i = 0; i < 7; ++i) failed &= v[i] == -1.0;
  if (failed) return out;
  if (std::hypot(v[0], v[1], v[2]) == 0 && v[3] == 0) throw FormatError(path, "quaternion is zero");
  std::array<double, 7> a;
  std::copy(v.begin(), v.begin() + 7, a.begin());
  out.pose = geometry::fromXyzwT(a);
  return out;
}

std::string formatPoseText(const std::optional<Eigen::Isometry3d>& pose, std::optional<bool> validFlag) {
  std::array<double, 7> v;
  if (pose) geometry::toXyzwT(*pose, v);
  else v.fill(-1.0);
  std::string text;
  char buf[64];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%.18e\n", x);  // np.savetxt's default format
    text += buf;
  }
  if (validFlag) {
    std::snprintf(buf, sizeof buf, "%.18e\n", *validFlag ? 1.0 : 0.0);
    text += buf;
  }
  return text;
}

}  // namespace hocap::io
