#include "pipeline/frame_range.h"

#include <charconv>
#include <stdexcept>

namespace hocap::pipeline {
namespace {

int parseInt(const std::string& s, const std::string& whole) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) throw std::invalid_argument("frame range '" + whole + "': '" + s + "' is not a frame number");
  return v;
}

}  // namespace

FrameRange parseFrameRange(const std::string& text, int numFrames) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("frame range '" + text + "' must be A:B (half-open, e.g. 120:181)");
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  FrameRange r{a.empty() ? 0 : parseInt(a, text), b.empty() ? numFrames : parseInt(b, text)};
  if (r.begin < 0 || r.end > numFrames || r.begin >= r.end)
    throw std::invalid_argument("frame range '" + text + "' is empty or outside the sequence's 0:" + std::to_string(numFrames));
  return r;
}

}  // namespace hocap::pipeline
