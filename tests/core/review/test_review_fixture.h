#pragma once
// The annotated fixture (every stage run on the synthetic recording) opened for review.
#include <filesystem>
#include <memory>

#include "review/review_data.h"
#include "test_support.h"

namespace hocap::testing {

inline std::filesystem::path annotatedSequence() { return test::sequenceIn(std::filesystem::path(HOCAP_TEST_DATA) / "annotated_a"); }

inline std::shared_ptr<const review::ReviewData> openAnnotated(io::Problems& problems) {
  return review::ReviewData::open(annotatedSequence(), {}, problems);
}

}  // namespace hocap::testing
