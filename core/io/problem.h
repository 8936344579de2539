#pragma once
// A problem found while reading a recording: which file, which frame, what is wrong.
// Loaders collect these instead of throwing, so that the GUI and the pipeline can carry on
// with what is valid while `hocap info` lists them all.
#include <string>
#include <vector>

namespace hocap::io {

struct Problem {
  std::string file;     // path of the offending file (or folder)
  std::string message;  // what is wrong, in words a user can act on
  int frame = -1;       // frame index where it applies, -1 for the whole file
};

using Problems = std::vector<Problem>;

}  // namespace hocap::io
