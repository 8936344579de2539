#pragma once
// The annotation as one MP4 to watch: every frame of the sequence as a grid of all views (3
// columns; the RealSense cameras in meta order, then the HoloLens PV camera), each tile the
// colour image scaled down with drawLabelOverlay over it. The HoloLens has no label files: its
// tile shows the objects of poses_o.npy rendered with the PV pose of poses_pv.npy and the hand
// joints of a RealSense label projected into it (no hand masks); just the image without
// poses_pv.npy. Written with cv::VideoWriter ('mp4v') to a temporary file, then renamed.
#include <filesystem>

#include "export/export_input.h"

namespace hocap::exporting {

struct VideoOptions {
  int tile_width = 320;
  int tile_height = 240;
  int columns = 3;
  std::string file_name = "video.mp4";
};

ExportSummary exportVideo(const ExportInput& in, const std::filesystem::path& out, const ExportProgress& progress = {},
                          const VideoOptions& options = {});

}  // namespace hocap::exporting
