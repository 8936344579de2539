#pragma once
// The quality scan's findings of the recording under review, as the timeline shows them: one
// strip per kind and track (stage "qa"), red over a finding's frames and green elsewhere, so a
// finding reads like every other quality track and "next worst" walks through them too; and
// the order in which "next finding" visits them.
#include "qa/finding.h"
#include "review/quality_tracks.h"

namespace hocap::review {

// One track per (kind, track, view) with a finding; the value is the finding's score over its
// frames (12, the threshold, is fully bad) and 0 elsewhere.
std::vector<QualityTrack> findingTracks(const qa::RecordingFindings& recording);

// The index of the finding to go to after the cursor at `frame`, in the order of their first
// frames (then score): the one after `current` if the cursor still stands at its first frame
// (several findings can start together), else the first beginning after the cursor; wrapping
// to the first. -1 when there are none.
int nextFinding(const std::vector<qa::Finding>& findings, int frame, int current = -1);

}  // namespace hocap::review
