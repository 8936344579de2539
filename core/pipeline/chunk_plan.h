#pragma once
// How a recording's automatic stages are cut up for a cluster (hocap submit): the stages that
// work frame by frame run in chunks of frames, each with an overlap on both sides so that its
// warm starts and smoothness terms see the frames around it (only the chunk's own frames, its
// core, are kept); the stages that need the whole sequence at once run once, in order, between
// them. A plan is plain data, written as plan.json beside the job scripts.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/frame_range.h"

namespace hocap::pipeline {

// object-init and object-track give the same frames cut into chunks as in one run. The others
// run on the whole sequence: labels (it writes beside processed/, at the recording's root), segment (SAM2 propagates from the first frame's prompts),
// hand-detect (one npz for the whole sequence), hand-triangulate (its smoothing spline spans
// the track), hand-fit and joint (each frame's fit starts from the previous frame's: started
// elsewhere they settle 2 to 4 mm apart in every frame, measured on synth_a in 8-frame chunks)
// and hololens (one refinement of the whole track).
bool runsInChunks(const std::string& stage);

struct Chunk {
  int index = 0;
  FrameRange frames;  // what the chunk computes: its core and the overlap
  FrameRange core;    // what is kept of it; the cores tile the sequence
};

// A group of consecutive stages run as one job: an array of chunks, or once on all frames.
struct StageGroup {
  std::vector<std::string> stages;
  bool chunked = false;
};

// `chunkFrames` >= 1, `overlap` >= 0; the last chunk takes the remainder.
std::vector<Chunk> planChunks(int numFrames, int chunkFrames, int overlap);
// The stages (in pipeline order) as groups: each run of chunked stages is one array job, each
// run of whole-sequence stages one task.
std::vector<StageGroup> groupStages(const std::vector<std::string>& stages);

nlohmann::json toJson(const Chunk& c);
Chunk chunkFromJson(const nlohmann::json& j);

}  // namespace hocap::pipeline
