#include "pipeline/result_arrays.h"

#include "io/format_error.h"
#include "io/npy.h"

namespace hocap::pipeline {

void keepEarlier(const std::filesystem::path& path, const std::vector<std::size_t>& shape, std::vector<float>& into, StageReport& report) {
  if (!std::filesystem::exists(path)) return;
  try {
    const auto a = io::readNpy(path);
    if (a.shape != shape) throw io::FormatError(path, "shape " + a.shapeString());
    into = a.values<float>();
  } catch (const std::exception& e) {
    report.failures.push_back({-1, "", std::string("earlier result unreadable, replaced: ") + e.what()});
  }
}

}  // namespace hocap::pipeline
