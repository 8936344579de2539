#pragma once
// `--benchmark-playback`: what a user feels while scrubbing, measured in the real window under
// the real event loop: displayed frames/s of the camera grid (masks and keypoints drawn) at the
// 30 fps pace and unpaced, the 3D view's frames/s on its own, the time from a random jump to
// the new frame painted, and the same-run baseline of decoding full-size frames on one thread
// as a script would. Prints the figures (and JSON with --json) and quits.
#include <QString>

namespace hocap::studio {

class MainWindow;

struct PlaybackBenchmarkOptions {
  int frames = 300;  // displayed frames per measurement (the sequence loops)
  int warmup = 30;
  int jumps = 20;
  bool json = false;
};

void runPlaybackBenchmarkWhenOpen(MainWindow& window, PlaybackBenchmarkOptions options);

}  // namespace hocap::studio
