#pragma once
// Findings from what the images say (view_evidence.h): `pose_vs_depth`, an object or hand whose
// rendered surface stands off the observed depth over a stretch, and `label_2d`, a view's label
// files whose 2D joints leave their own 3D joints' projection or whose masks leave the rendered
// silhouettes. Each sign is judged against its own track's (and view's) spread over the
// recording, and against an absolute floor of what sensors and rounding give.
#include <vector>

#include "io/sequence.h"
#include "qa/finding.h"
#include "qa/stretches.h"
#include "qa/view_evidence.h"

namespace hocap::qa {

struct EvidenceParams {
  // Depth off the rendered surface: RealSense noise at arm's length is 1-3 mm, a pose a
  // centimetre off gives about its offset.
  OutlierRule depth{12, 5.0, 0.5, 3};
  // Label joints: integer pixels round by at most 0.71 px.
  OutlierRule joints{12, 3.0, 0.3, 3};
  // Label masks against the rendered silhouette (1 - IoU): the masks of the labels stage are
  // the render; SAM2's differ at the edges and where an arm occludes.
  OutlierRule masks{12, 0.3, 0.03, 3};
};

std::vector<Finding> poseVsDepthFindings(const ViewEvidence& evidence, const EvidenceParams& params = {});
// A mask stretch that overlaps a finding of `explained` on the same track (its pose off the
// depth, the hands swapped) is left out: there the pose is what is wrong, and every view's
// masks disagree with it.
std::vector<Finding> label2dFindings(const io::Sequence& seq, const ViewEvidence& evidence, const std::vector<Finding>& explained,
                                     const EvidenceParams& params = {});

}  // namespace hocap::qa
