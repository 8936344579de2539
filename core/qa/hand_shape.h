#pragma once
// A subject's hand shape differing between recordings: both hands of a subject share one set of
// MANO betas (HO-Cap's format), and hand-calibrate measures them again from every recording it
// runs on. A recording whose betas stand off the subject's median over the dataset has hands of
// another size than the same person's elsewhere: wrong subject in meta, or a bad calibration.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "qa/finding.h"

namespace hocap::qa {

struct HandShape {
  std::string subject;
  std::array<double, 10> betas{};
  std::string source;  // the file the betas were read from
  std::vector<std::string> sides;  // the recording's hands (mano_sides)
};

// The shape a recording's hands were fitted with: what hand-calibrate measured from it (its
// run.json) if it ran there, else the subject's shape file; nothing if neither is readable.
std::optional<HandShape> recordingHandShape(const io::Sequence& seq);

struct HandShapeParams {
  double min_distance = 1.0;  // betas are in standard deviations of MANO's shape space
  double floor = 0.2;         // the smallest spread between one subject's recordings judged against
  int min_recordings = 3;     // with two, neither can be called the odd one
};

// Adds a finding of kind hand_shape to each recording (same index in `shapes`) whose betas lie
// past its subject's median over the recordings.
void addHandShapeFindings(std::vector<RecordingFindings>& recordings, const std::vector<std::optional<HandShape>>& shapes,
                          const HandShapeParams& params = {});

}  // namespace hocap::qa
