#pragma once
// Putting a chunked run back together (hocap jobs): each finished chunk ran in its own
// workspace; its core frames of every result are spliced into the recording's processed/ —
// arrays along their frame axis, per-frame files by the frame in their name, quality.json per
// frame — and nothing else of it is kept. The old results go to backup first and every file is
// written atomically (StageOutputs), so a merge that fails changes nothing.
#include <filesystem>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "pipeline/chunk_plan.h"

namespace hocap::pipeline {

struct ChunkResult {
  Chunk chunk;
  std::filesystem::path workspace;  // its --workspace (holds processed/)
};

struct MergeReport {
  int files = 0;                          // written into <seq>/processed/
  std::vector<std::string> notes;         // files not merged and why
  std::vector<FrameRange> missing;        // core frames no finished chunk brought
  std::filesystem::path backup;
};

// `all`: every chunk of the plan (to report the missing ones); `finished`: those to merge.
// Throws io::FormatError naming a chunk's file that cannot be read.
MergeReport mergeChunks(const io::Sequence& seq, const std::vector<Chunk>& all, const std::vector<ChunkResult>& finished,
                        const std::string& jobName);

}  // namespace hocap::pipeline
