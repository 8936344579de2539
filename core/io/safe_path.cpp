#include "io/safe_path.h"

#include "io/format_error.h"

namespace hocap::io {
namespace fs = std::filesystem;

std::string pathComponentProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name == "." || name == "..") return "'" + name + "' names a folder, not an entry";
  if (name.size() > 255) return "is longer than 255 bytes";
  for (const char c : name) {
    if (c == '/' || c == '\\') return "'" + name + "' holds a path separator";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "holds a control character";
  }
  return {};
}

const std::string& requirePathComponent(const std::string& name, const fs::path& file, const std::string& what) {
  if (const auto why = pathComponentProblem(name); !why.empty())
    throw FormatError(file, what + " " + why + ": it would be used as a file name");
  return name;
}

bool isInside(const fs::path& root, const fs::path& path) {
  std::error_code ec;
  // weakly_canonical follows the links of the part that exists, so a link inside the recording
  // that points out of it is caught as well as a "..".
  const fs::path r = fs::weakly_canonical(fs::absolute(root, ec), ec);
  if (ec) return false;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return false;
  auto ri = r.begin(), pi = p.begin();
  for (; ri != r.end(); ++ri, ++pi) {
    if (ri->empty()) continue;  // a trailing separator
    if (pi == p.end() || *ri != *pi) return false;
  }
  return true;
}

fs::path containedPath(const fs::path& root, const fs::path& relative, const fs::path& file) {
  if (relative.empty()) throw FormatError(file, "an empty path is not a file of the recording");
  if (relative.is_absolute() || relative.has_root_name() || relative.has_root_directory())
    throw FormatError(file, "'" + relative.string() + "' is an absolute path; only paths inside the recording are accepted");
  for (const auto& part : relative)
    if (part == "..") throw FormatError(file, "'" + relative.string() + "' leaves the recording's folder (..)");
  const fs::path joined = root / relative;
  if (!isInside(root, joined)) throw FormatError(file, "'" + relative.string() + "' resolves outside " + root.string());
  return joined;
}

}  // namespace hocap::io
