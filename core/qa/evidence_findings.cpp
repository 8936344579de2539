#include "qa/evidence_findings.h"

#include <sstream>

namespace hocap::qa {

std::vector<Finding> poseVsDepthFindings(const ViewEvidence& e, const EvidenceParams& p) {
  std::vector<Finding> out;
  for (const auto& [track, series] : e.depth_mm) {
    double m = 0;
    for (const auto& run : outlierRuns(series, p.depth, &m)) {
      std::ostringstream d;
      d.precision(3);
      d << "its rendered surface stands up to " << run.worst << " mm off the observed depth (median over its pixels; this track's median "
        << m << " mm)";
      out.push_back({kind::kPoseVsDepth, track, "", run.frames, run.score, d.str()});
    }
  }
  return out;
}

std::vector<Finding> label2dFindings(const io::Sequence& seq, const ViewEvidence& e, const std::vector<Finding>& explained, const EvidenceParams& p) {
  const auto isExplained = [&](const std::string& track, pipeline::FrameRange frames) {
    for (const auto& f : explained)
      if (f.track == track && f.frames.begin < frames.end && frames.begin < f.frames.end) return true;
    return false;
  };
  std::vector<Finding> out;
  for (std::size_t v = 0; v < e.joints_px.size() && v < seq.realsense.size(); ++v) {
    const auto& serial = seq.realsense[v].serial;
    for (int s = 0; s < 2; ++s) {
      double m = 0;
      for (const auto& run : outlierRuns(e.joints_px[v][static_cast<std::size_t>(s)], p.joints, &m)) {
        std::ostringstream d;
        d.precision(3);
        d << "view " << serial << ": label 2D joints up to " << run.worst << " px from their own 3D joints projected (this view's median " << m
          << " px)";
        out.push_back({kind::kLabel2d, s == 0 ? "right" : "left", serial, run.frames, run.score, d.str()});
      }
    }
    for (const auto& [track, series] : e.mask_miss[v]) {
      double m = 0;
      for (const auto& run : outlierRuns(series, p.masks, &m)) {
        if (isExplained(track, run.frames)) continue;
        std::ostringstream d;
        d.precision(3);
        d << "view " << serial << ": the label mask and the rendered silhouette overlap by as little as " << 100 * (1 - run.worst)
          << "% (IoU; this view's median " << 100 * (1 - m) << "%)";
        out.push_back({kind::kLabel2d, track, serial, run.frames, run.score, d.str()});
      }
    }
  }
  return out;
}

}  // namespace hocap::qa
