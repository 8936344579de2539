#include "pipeline/result_arrays.h"

#include "io/format_error.h"
#include "io/npy.h"

namespace hocap::pipeline {

void keepEarlier(const std::filesystem::path& path, const std::vector<std::size_t>& shape, std::vector<float>& into, StageReport& report) {
  keepEarlier(path, into, report, [&](const std::filesystem::path& p) {
    const auto a = io::readNpy(p);
    if (a.shape != shape) throw io::FormatError(p, "shape " + a.shapeString());
    return a.values<float>();
  });
}

}  // namespace hocap::pipeline
