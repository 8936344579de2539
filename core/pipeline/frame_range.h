#pragma once
// Frame ranges are half-open, Python style: "120:181" is frames 120..180 (the CLI contract).
#include <string>

namespace hocap::pipeline {

struct FrameRange {
  int begin = 0;
  int end = 0;  // one past the last frame
  int size() const { return end > begin ? end - begin : 0; }
  bool contains(int f) const { return f >= begin && f < end; }
  std::string text() const { return std::to_string(begin) + ":" + std::to_string(end); }
  static FrameRange all(int numFrames) { return {0, numFrames}; }
  bool operator==(const FrameRange&) const = default;
};

// "A:B", "A:" (to the end) or ":B"; throws std::invalid_argument with the reason when the text
// is malformed, empty, or outside 0..numFrames.
FrameRange parseFrameRange(const std::string& text, int numFrames);

}  // namespace hocap::pipeline
