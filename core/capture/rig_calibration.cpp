#include "capture/rig_calibration.h"

#include <algorithm>

#include "io/atomic_write.h"
#include "io/calibration.h"
#include "io/format_error.h"
#include "io/npy.h"

namespace hocap::capture {
namespace fs = std::filesystem;

RigCalibration readRigCalibration(const fs::path& dir) {
  RigCalibration c;
  c.dir = dir;
  const fs::path extrDir = dir / "extrinsics";
  if (!fs::is_directory(extrDir)) throw io::FormatError(extrDir, "missing: a calibration folder holds intrinsics/ and extrinsics/");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(extrDir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  if (files.empty()) throw io::FormatError(extrDir, "holds no extrinsics_*.yaml");
  std::sort(files.begin(), files.end());
  c.extrinsics = files.back();  // extrinsics_YYYYMMDD.yaml: the newest calibration
  const auto extr = io::readExtrinsicsYaml(c.extrinsics);
  c.master = extr.rs_master;
  for (const auto& [key, m] : extr.entries)
    if (key.rfind("tag_", 0) != 0) c.serials.push_back(key);
  for (const auto& s : c.serials)
    if (!fs::exists(dir / "intrinsics" / (s + ".yaml")))
      throw io::FormatError(dir / "intrinsics" / (s + ".yaml"), "missing: camera " + s + " is in " + c.extrinsics.filename().string());
  if (fs::is_directory(dir / "intrinsics"))
    for (const auto& e : fs::directory_iterator(dir / "intrinsics"))
      if (e.path().stem().string().rfind("hololens", 0) == 0 && e.path().extension() == ".yaml") c.hololens = e.path().stem().string();
  return c;
}

void copyCalibration(const RigCalibration& c, const fs::path& target, const std::string& subject, const std::string& hololens,
                     std::vector<std::string>& notes) {
  std::error_code ec;
  if (fs::exists(target) && fs::equivalent(c.dir, target, ec)) return;
  std::vector<std::pair<fs::path, fs::path>> files;
  for (const auto& s : c.serials) files.push_back({c.dir / "intrinsics" / (s + ".yaml"), target / "intrinsics" / (s + ".yaml")});
  if (!hololens.empty()) files.push_back({c.dir / "intrinsics" / (hololens + ".yaml"), target / "intrinsics" / (hololens + ".yaml")});
  files.push_back({c.extrinsics, target / "extrinsics" / c.extrinsics.filename()});
  const fs::path mano = c.dir / "mano" / (subject + ".yaml");
  if (fs::exists(mano)) files.push_back({mano, target / "mano" / mano.filename()});
  else notes.push_back(mano.string() + " is missing: the hand stages need the subject's MANO shape there");
  for (const auto& [from, to] : files) {
    const auto bytes = io::readFileBytes(from);
    if (fs::exists(to)) {
      if (io::readFileBytes(to) != bytes)
        throw io::FormatError(to, "exists and differs from " + from.string() + ": it is another calibration; import into another --out");
      continue;
    }
    io::writeFileAtomic(to, bytes);
  }
}

}  // namespace hocap::capture
