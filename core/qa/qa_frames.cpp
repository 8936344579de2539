#include "qa/qa_frames.h"

#include <algorithm>
#include <set>
#include <sstream>

namespace hocap::qa {

std::string qaFramesCsv(const RecordingFindings& r) {
  std::vector<std::string> tracks = r.tracks;
  for (const auto& f : r.findings)
    if (std::find(tracks.begin(), tracks.end(), f.track) == tracks.end()) tracks.push_back(f.track);
  // [frame][track]: the kinds failing it, in a fixed order.
  std::vector<std::vector<std::set<std::string>>> why(static_cast<std::size_t>(std::max(0, r.frames)), std::vector<std::set<std::string>>(tracks.size()));
  for (const auto& f : r.findings) {
    const auto t = static_cast<std::size_t>(std::find(tracks.begin(), tracks.end(), f.track) - tracks.begin());
    for (int g = std::max(0, f.frames.begin); g < std::min(r.frames, f.frames.end); ++g) why[static_cast<std::size_t>(g)][t].insert(f.kind);
    // A finding in a view's labels fails that view's column too.
    if (!f.serial.empty() && f.serial != f.track)
      if (const auto v = std::find(tracks.begin(), tracks.end(), f.serial); v != tracks.end())
        for (int g = std::max(0, f.frames.begin); g < std::min(r.frames, f.frames.end); ++g)
          why[static_cast<std::size_t>(g)][static_cast<std::size_t>(v - tracks.begin())].insert(f.kind);
  }
  std::ostringstream out;
  out << "frame";
  for (const auto& t : tracks) out << "," << t;
  out << "\n";
  for (std::size_t g = 0; g < why.size(); ++g) {
    out << g;
    for (const auto& kinds : why[g]) {
      if (kinds.empty()) {
        out << ",pass";
        continue;
      }
      out << ",fail:";
      bool first = true;
      for (const auto& k : kinds) out << (first ? "" : ";") << k, first = false;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace hocap::qa
