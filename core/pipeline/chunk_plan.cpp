#include "pipeline/chunk_plan.h"

#include <algorithm>
#include <stdexcept>

#include "pipeline/stage_table.h"

namespace hocap::pipeline {

bool runsInChunks(const std::string& stage) {
  const auto* info = stageInfo(stage);
  return info && info->in_chunks;
}

std::vector<Chunk> planChunks(int numFrames, int chunkFrames, int overlap) {
  if (chunkFrames < 1) throw std::invalid_argument("--chunk-frames must be at least 1");
  if (overlap < 0) throw std::invalid_argument("--overlap must not be negative");
  std::vector<Chunk> out;
  for (int begin = 0; begin < numFrames; begin += chunkFrames) {
    Chunk c;
    c.index = static_cast<int>(out.size());
    c.core = {begin, std::min(numFrames, begin + chunkFrames)};
    c.frames = {std::max(0, c.core.begin - overlap), std::min(numFrames, c.core.end + overlap)};
    out.push_back(c);
  }
  return out;
}

std::vector<StageGroup> groupStages(const std::vector<std::string>& stages) {
  std::vector<StageGroup> out;
  for (const auto& s : stages) {
    const bool chunked = runsInChunks(s);
    if (!out.empty() && out.back().chunked == chunked) out.back().stages.push_back(s);
    else out.push_back({{s}, chunked});
  }
  return out;
}

nlohmann::json toJson(const Chunk& c) {
  return {{"index", c.index}, {"frames", {c.frames.begin, c.frames.end}}, {"core", {c.core.begin, c.core.end}}};
}

Chunk chunkFromJson(const nlohmann::json& j) {
  Chunk c;
  c.index = j.at("index").get<int>();
  c.frames = {j.at("frames").at(0).get<int>(), j.at("frames").at(1).get<int>()};
  c.core = {j.at("core").at(0).get<int>(), j.at("core").at(1).get<int>()};
  return c;
}

}  // namespace hocap::pipeline
