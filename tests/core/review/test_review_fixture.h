#pragma once
// The annotated fixture (every stage run on the synthetic recording) opened for review.
#include <filesystem>
#include <memory>

#include "review/review_data.h"

namespace hocap::testing {

inline std::filesystem::path annotatedSequence() {
  const auto root = std::filesystem::path(HOCAP_TEST_DATA) / "annotated_a" / "subject_1";
  if (!std::filesystem::is_directory(root)) return {};
  for (const auto& e : std::filesystem::directory_iterator(root))
    if (std::filesystem::exists(e.path() / "meta.yaml")) return e.path();
  return {};
}

inline std::shared_ptr<const review::ReviewData> openAnnotated(io::Problems& problems) {
  return review::ReviewData::open(annotatedSequence(), {}, problems);
}

}  // namespace hocap::testing
