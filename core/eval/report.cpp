#include "eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "eval/plot.h"
#include "eval/html_text.h"
#include "export/overlay.h"
#include "geometry/rasterizer.h"
#include "io/atomic_write.h"
#include "io/image_io.h"

namespace hocap::eval {
namespace fs = std::filesystem;
namespace {

constexpr int kWorstImages = 8;

std::string fmt(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string html(const std::string& s) { return htmlEscape(s); }

std::vector<double> perFrameMean(const std::vector<std::vector<double>>& byFrame) {
  std::vector<double> out;
  for (const auto& v : byFrame) {
    double s = 0;
    for (const double x : v) s += x;
    out.push_back(v.empty() ? std::nan("") : s / static_cast<double>(v.size()));
  }
  return out;
}

std::vector<double> values(const FrameSeries& s) {
  std::vector<double> out;
  for (const auto& v : s) out.push_back(v ? *v : std::nan(""));
  return out;
}

// The final annotation of `frame` drawn over view `view`'s colour image.
cv::Mat thumbnail(const ReportInputs& in, int view, int frame, int* labelledPixels = nullptr) {
  const auto& seq = *in.sequence;
  const auto& c = seq.realsense[static_cast<std::size_t>(view)];
  geometry::Rasterizer r(geometry::PinholeCamera{c.K, *c.world_from_cam, c.width, c.height});
  r.clear();
  in.scene->draw(r, in.final_set->poses, frame);
  if (labelledPixels) *labelledPixels = cv::countNonZero(r.labels());
  io::LabelFrame label;
  label.cam_K = c.K.cast<float>();
  label.seg_mask = r.labels().clone();
  const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
  for (int s = 0; s < 2; ++s)
    if (const auto& j = in.final_set->joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(frame)])
      for (int i = 0; i < 21; ++i)
        if (const auto p = cam.projectWorld((*j)[static_cast<std::size_t>(i)]); p && p->x() >= 0 && p->y() >= 0 && p->x() < c.width && p->y() < c.height)
          label.hand_joints_2d[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)] << std::llround(p->x()), std::llround(p->y());
  cv::Mat bgr;
  if (const auto file = seq.colorPath(c.serial, frame); fs::exists(file)) {
    try {
      bgr = io::readColorImage(file);
    } catch (const std::exception&) {
      // An unreadable frame still shows its annotation, on the grey tile below.
    }
  }
  if (bgr.empty()) bgr = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(40, 40, 40));
  return exporting::cropAroundLabels(exporting::drawLabelOverlay(bgr, label), label.seg_mask);
}

class Page {
 public:
  explicit Page(fs::path dir) : dir_(std::move(dir)) {}
  void png(const std::string& name, const cv::Mat& image, const std::string& caption) {
    writePng(dir_ / name, image);
    written_.push_back(dir_ / name);
    body_ << "<figure><img src=\"" << name << "\" alt=\"" << html(caption) << "\"><figcaption>" << html(caption) << "</figcaption></figure>\n";
  }
  std::ostringstream& body() { return body_; }
  std::vector<fs::path> finish(const std::string& title) {
    std::ostringstream page;
    page << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" << html(title) << "</title>\n<style>"
         << "body{font-family:sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse;margin:1em 0}"
         << "td,th{border:1px solid #ccc;padding:4px 10px;text-align:right}th{background:#eee}"
         << "figure{display:inline-block;margin:8px}img{max-width:100%;border:1px solid #ddd}.bad{color:#b00}</style></head><body>\n"
         << "<h1>" << html(title) << "</h1>\n"
         << body_.str() << "</body></html>\n";
    io::writeFileAtomic(dir_ / "index.html", page.str());
    written_.push_back(dir_ / "index.html");
    return written_;
  }

 private:
  fs::path dir_;
  std::ostringstream body_;
  std::vector<fs::path> written_;
};

void evaluationSection(Page& page, const ReportInputs& in) {
  const auto& ev = *in.evaluation;
  const auto& j = ev.json;
  auto& b = page.body();
  b << "<h2>2D error against " << html(ev.reference) << "</h2>\n<p>Mean (std) pixel distance of object keypoints and hand joints in the "
    << "RealSense views, as in the paper's Table 3.</p>\n<table><tr><th>stage</th><th>object</th><th>left hand</th><th>right hand</th></tr>\n";
  for (const auto& st : ev.stages) {
    if (!st.present) continue;
    b << "<tr><th>" << stageLabel(st.stage) << "</th>";
    for (const char* t : {"object", "left", "right"}) {
      const auto& s = j["stages"][stageKey(st.stage)][t];
      b << "<td>" << fmt(s["mean_px"].get<double>()) << " (" << fmt(s["std_px"].get<double>()) << ")</td>";
    }
    b << "</tr>\n";
  }
  b << "<tr><th>paper (jointly refined)</th><td>" << fmt(kPaperObjectPx) << "</td><td>" << fmt(kPaperLeftPx) << "</td><td>" << fmt(kPaperRightPx)
    << "</td></tr></table>\n";
  if (ev.has_ground_truth) {
    b << "<h2>3D against the ground truth</h2>\n<table><tr><th>stage</th><th>object</th><th>ADD AUC</th><th>ADD-S AUC</th><th>rot median (deg)</th>"
      << "<th>trans median (mm)</th></tr>\n";
    for (const auto& st : ev.stages) {
      if (!st.present) continue;
      for (const auto& [id, o] : j["objects_by_stage"][stageKey(st.stage)].items())
        b << "<tr><th>" << stageLabel(st.stage) << "</th><td>" << html(id) << "</td><td>" << fmt(o["add_auc"].get<double>()) << "</td><td>"
          << fmt(o["adds_auc"].get<double>()) << "</td><td>" << fmt(o["rot_deg_median"].get<double>(), 3) << "</td><td>"
          << fmt(o["trans_mm_median"].get<double>()) << "</td></tr>\n";
    }
    b << "</table>\n<table><tr><th>stage</th><th>hand</th><th>MPJPE (mm)</th><th>PCK 0.05</th><th>PCK 0.10</th><th>PCK 0.15</th><th>PCK 0.20</th></tr>\n";
    for (const auto& st : ev.stages) {
      if (!st.present) continue;
      for (const auto& [side, h] : j["hands_by_stage"][stageKey(st.stage)].items()) {
        b << "<tr><th>" << stageLabel(st.stage) << "</th><td>" << side << "</td><td>" << fmt(h["mpjpe_mm"].get<double>()) << "</td>";
        for (const char* t : {"0.05", "0.10", "0.15", "0.20"}) b << "<td>" << fmt(h["pck"][t].get<double>() * 100, 1) << "%</td>";
        b << "</tr>\n";
      }
    }
    b << "</table>\n";
  }
  b << "<p>Mean penetration of hands into objects (mm): ";
  for (const auto stage : kPipelineStages)
    if (j["penetration_mm_by_stage"].contains(stageKey(stage))) b << stageLabel(stage) << " " << fmt(j["penetration_mm_by_stage"][stageKey(stage)].get<double>()) << "; ";
  if (j["penetration_mm"].contains("ground_truth")) b << "ground truth " << fmt(j["penetration_mm"]["ground_truth"].get<double>());
  b << "</p>\n";

  for (const char* t : {"object", "left", "right"}) {
    std::vector<HistogramGroup> groups;
    for (const auto& st : ev.stages)
      if (st.present) groups.push_back({stageLabel(st.stage), st.errors.tracks.at(t).values, std::nullopt});
    page.png(std::string("hist_") + t + ".png", histogramChart(groups, 30, {800, 320, std::string("2D error: ") + t, "px", "points", {}, {}}),
             std::string("Error histogram per stage, ") + t);
  }
  std::vector<std::string> tracks;
  for (const auto& o : in.sequence->objects) tracks.push_back(o.id);
  tracks.push_back("right");
  tracks.push_back("left");
  for (const auto& t : tracks) {
    std::vector<Series> series;
    for (const auto& st : ev.stages)
      if (st.present && st.errors.tracks.count(t)) series.push_back({stageLabel(st.stage), {}, perFrameMean(st.errors.tracks.at(t).by_frame), std::nullopt});
    page.png("time_" + t + ".png", lineChart(series, {900, 300, "2D error over time: " + t, "frame", "mean px", 0.0, {}}), "Error over time, " + t);
  }
}

void consistencySection(Page& page, const SelfConsistency& sc) {
  auto& b = page.body();
  b << "<h2>Self-consistency</h2>\n<p>Signs read from the recording itself, no ground truth needed. The score of a frame is its largest sign "
    << "in units of that sign's robust spread over the sequence; frames above " << fmt(kFlagScore, 0) << " are flagged.</p>\n";
  b << "<p>Flagged frames: ";
  if (sc.flagged.empty()) b << "none";
  for (std::size_t i = 0; i < sc.flagged.size(); ++i) b << (i ? ", " : "") << sc.flagged[i];
  b << "</p>\n";
  const std::size_t N = sc.score.size();
  page.png("consistency_score.png",
           lineChart({{"score", {}, sc.score, std::nullopt}, {"flag", {}, std::vector<double>(N, kFlagScore), cv::Scalar(160, 160, 160)}},
                     {900, 300, "Self-consistency score per frame", "frame", "robust z", 0.0, {}}),
           "Self-consistency score per frame");
  for (const auto& [sign, tracks] : sc.tracks) {
    std::vector<Series> series;
    for (const auto& [track, s] : tracks) series.push_back({track, {}, values(s), std::nullopt});
    page.png("consistency_" + sign + ".png", lineChart(series, {900, 260, sign, "frame", sc.units.at(sign), 0.0, {}}), sign + " per frame");
  }
}

void worstSection(Page& page, const ReportInputs& in) {
  std::vector<std::pair<int, int>> picks;  // (view, frame)
  std::vector<std::string> captions;
  std::set<int> frames;
  if (in.evaluation) {
    const auto& st = *std::find_if(in.evaluation->stages.rbegin(), in.evaluation->stages.rend(), [](const StageEvaluation& s) { return s.present; });
    auto images = st.errors.images;
    std::stable_sort(images.begin(), images.end(), [](const ImageError& a, const ImageError& b) { return a.mean_px > b.mean_px; });
    for (const auto& e : images) {
      if (static_cast<int>(picks.size()) >= kWorstImages) break;
      if (!frames.insert(e.frame).second) continue;
      picks.emplace_back(e.view, e.frame);
      captions.push_back("frame " + std::to_string(e.frame) + " " + in.sequence->realsense[static_cast<std::size_t>(e.view)].serial + "\n" + e.track +
                         " " + fmt(e.mean_px, 1) + " px");
    }
  } else if (in.consistency) {
    for (const int f : in.consistency->worst_frames) {
      if (static_cast<int>(picks.size()) >= kWorstImages) break;
      // The view that shows most of the annotation.
      int best = 0, bestPx = -1;
      for (std::size_t v = 0; v < in.sequence->realsense.size(); ++v) {
        if (!in.sequence->realsense[v].world_from_cam) continue;
        int px = 0;
        thumbnail(in, static_cast<int>(v), f, &px);
        if (px > bestPx) bestPx = px, best = static_cast<int>(v);
      }
      picks.emplace_back(best, f);
      captions.push_back("frame " + std::to_string(f) + " " + in.sequence->realsense[static_cast<std::size_t>(best)].serial + "\nscore " +
                         fmt(in.consistency->score[static_cast<std::size_t>(f)], 1));
    }
  }
  if (picks.empty()) return;
  std::vector<cv::Mat> tiles;
  for (const auto& [v, f] : picks) tiles.push_back(thumbnail(in, v, f));
  page.body() << "<h2>Worst frames</h2>\n";
  page.png("worst_frames.png", thumbnailGrid(tiles, captions, 4, 280), "The worst images, annotation drawn over the colour image");
}

}  // namespace

std::vector<fs::path> writeReport(const fs::path& dir, const ReportInputs& in) {
  fs::create_directories(dir);
  Page page(dir);
  page.body() << "<p>Sequence: " << html(in.sequence->folder.string()) << " (" << in.sequence->numFrames() << " frames, "
              << in.sequence->realsense.size() << " RealSense views)</p>\n";
  if (in.evaluation) evaluationSection(page, in);
  if (in.consistency) consistencySection(page, *in.consistency);
  if (in.against) {
    page.body() << "<h2>Against " << html(in.against_dir.string()) << "</h2>\n";
    std::vector<Series> series{{"largest ADD / MPJPE of the frame", {}, in.against->frame_difference, std::nullopt}};
    page.png("against.png", lineChart(series, {900, 300, "Difference per frame", "frame", "mm", 0.0, {}}), "Difference between the two annotations per frame");
  }
  if (in.calibration) {
    auto& b = page.body();
    b << "<h2>Calibration check</h2>\n<table><tr><th>camera</th><th>table plane angle (deg)</th><th>offset (mm)</th></tr>\n";
    for (const auto& p : in.calibration->planes)
      b << "<tr><th>" << html(p.serial) << "</th><td>" << (p.found ? fmt(p.angle_deg) : "-") << "</td><td>" << (p.found ? fmt(p.offset_mm) : "-") << "</td></tr>\n";
    b << "</table>\n<p>Suspect cameras: ";
    if (in.calibration->suspects.empty()) b << "none";
    for (const auto& s : in.calibration->suspects) b << "<span class=\"bad\">" << html(s) << "</span> ";
    b << "</p>\n";
  }
  worstSection(page, in);
  return page.finish("HO-Cap Studio evaluation: " + in.sequence->folder.filename().string());
}

}  // namespace hocap::eval
