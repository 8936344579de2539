#include "qa/qa_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "concurrency/parallel_for.h"
#include "eval/html_text.h"
#include "eval/plot.h"
#include "io/atomic_write.h"
#include "io/sequence.h"
#include "io/utc_time.h"
#include "qa/finding_thumbnail.h"
#include "qa/qa_frames.h"

namespace hocap::qa {
namespace fs = std::filesystem;
using eval::htmlEscape;

namespace {

// A plotted sign: its title, and the kind of finding whose stretches are shaded on it.
struct SignPlot {
  const char* prefix;
  const char* title;
  const char* kind;
};
constexpr SignPlot kPlots[] = {
    {"depth_mm", "Depth off the rendered surface (mm, median)", kind::kPoseVsDepth},
    {"label_joints_px", "Label 2D joints off their 3D joints (px, worst view)", kind::kLabel2d},
    {"label_mask_miss", "Label mask vs rendered (1 - IoU, worst view)", kind::kLabel2d},
    {"penetration_mm", "Hand vertices inside objects (mm, deepest)", kind::kPenetration},
};

std::string fixed(double v, int digits = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

// The recording's folder in the report: its rank, then its path's last two parts.
std::string folderName(std::size_t rank, const fs::path& path) {
  std::string name = std::to_string(rank + 1) + "_" + path.parent_path().filename().string() + "_" + path.filename().string();
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
  return name;
}

void writeJpeg(const fs::path& path, const cv::Mat& image) {
  std::vector<unsigned char> buf;
  if (image.empty() || !cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, 88})) throw std::runtime_error(path.string() + ": cannot encode the image");
  io::writeFileAtomic(path, std::span<const std::byte>(reinterpret_cast<const std::byte*>(buf.data()), buf.size()));
}

// One sign's tracks over time, the stretches of its kind of finding shaded.
cv::Mat signChart(const RecordingFindings& r, const SignPlot& plot) {
  std::vector<eval::Series> series;
  for (const auto& [name, values] : r.signs) {
    if (!name.starts_with(std::string(plot.prefix) + " ")) continue;
    eval::Series s;
    s.name = name.substr(std::string(plot.prefix).size() + 1);
    for (const auto& v : values) s.y.push_back(v ? *v : std::nan(""));
    series.push_back(std::move(s));
  }
  if (series.empty()) return {};
  eval::ChartStyle style;
  style.width = 760;
  style.height = 230;
  style.title = plot.title;
  style.xlabel = "frame";
  eval::ChartGeometry g;
  cv::Mat chart = eval::lineChart(series, style, &g);
  if (!g.hasData) return chart;
  cv::Mat shade = chart.clone();
  for (const auto& f : r.findings) {
    if (f.kind != plot.kind) continue;
    const auto a = g.toPixel(f.frames.begin - 0.5, g.ymin), b = g.toPixel(f.frames.end - 0.5, g.ymax);
    const cv::Rect box(cv::Point(static_cast<int>(std::lround(std::max(a.x, double(g.plot.x)))), g.plot.y),
                       cv::Point(static_cast<int>(std::lround(std::min(b.x, double(g.plot.x + g.plot.width)))), g.plot.y + g.plot.height));
    cv::rectangle(shade, box, cv::Scalar(80, 80, 230), cv::FILLED);
  }
  cv::addWeighted(shade, 0.25, chart, 0.75, 0, chart);
  return chart;
}

struct Drawn {
  std::vector<std::string> plots;  // file names in the recording's folder
  std::vector<std::pair<std::string, std::string>> thumbnails;  // file name, caption
  std::string problem;
};

Drawn drawRecording(const fs::path& folder, const RecordingFindings& r, const ReportOptions& o) {
  Drawn d;
  fs::create_directories(folder);
  io::writeFileAtomic(folder / "qa_frames.csv", qaFramesCsv(r));
  for (const auto& plot : kPlots) {
    const cv::Mat chart = signChart(r, plot);
    if (chart.empty()) continue;
    const std::string name = std::string(plot.prefix) + "_plot.png";
    eval::writePng(folder / name, chart);
    d.plots.push_back(name);
  }
  std::vector<const Finding*> drawn;
  for (const auto& f : r.findings)
    if (f.kind != kind::kFile && f.kind != kind::kHandShape && static_cast<int>(drawn.size()) < o.thumbnails) drawn.push_back(&f);
  if (drawn.empty()) return d;
  try {
    const auto load = io::loadSequence(r.path);
    if (!load.sequence) return d;
    const auto& seq = *load.sequence;
    const auto poses = pipeline::readReviewedPoses(seq);
    std::optional<pipeline::SceneMeshes> scene;
    try {
      std::vector<std::string> skipped;
      scene.emplace(seq, o.mano_dir, &skipped);
    } catch (const std::exception&) {
      // Label files are still drawn.
    }
    for (std::size_t i = 0; i < drawn.size(); ++i) {
      const auto& f = *drawn[i];
      const auto t = findingThumbnail(seq, poses, scene ? &*scene : nullptr, f);
      if (t.image.empty()) continue;
      cv::Mat small;
      const double s = std::min(1.0, 420.0 / std::max(1, t.image.cols));
      cv::resize(t.image, small, cv::Size(), s, s, cv::INTER_AREA);
      const std::string name = "finding_" + std::to_string(i + 1) + ".jpg";
      writeJpeg(folder / name, small);
      d.thumbnails.emplace_back(name, f.kind + " " + f.track + ", frame " + std::to_string(t.frame) + ", view " + t.serial);
    }
  } catch (const std::exception& e) {
    d.problem = std::string("thumbnails not drawn: ") + e.what();
  }
  return d;
}

}  // namespace

void writeReport(const fs::path& dir, const ScanResult& scan, const ReportOptions& o) {
  try {
    fs::create_directories(dir);
  } catch (const std::exception& e) {
    throw std::runtime_error(dir.string() + ": cannot be created (" + e.what() + ")");
  }
  const auto& recs = scan.recordings;
  std::vector<Drawn> drawn(recs.size());
  concurrency::parallelFor(static_cast<int>(recs.size()), concurrency::threadsFor(o.threads), [&](int i) {
    const auto k = static_cast<std::size_t>(i);
    try {
      drawn[k] = drawRecording(dir / folderName(k, recs[k].path), recs[k], o);
    } catch (const std::exception& e) {
      drawn[k].problem = e.what();
    }
  }, o.cancel);

  std::map<std::string, int> byKind;
  int flagged = 0;
  for (const auto& r : recs) {
    if (!r.findings.empty()) ++flagged;
    for (const auto& f : r.findings) ++byKind[f.kind];
  }
  std::ostringstream h;
  h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>HO-Cap Studio: dataset QA</title>\n<style>"
    << "body{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}table{border-collapse:collapse;margin:8px 0}"
    << "td,th{border-bottom:1px solid #ddd;padding:3px 8px;text-align:left;font-size:14px;vertical-align:top}"
    << "th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums}.clean{color:#2a7f2a}"
    << ".k{display:inline-block;padding:0 6px;border-radius:3px;background:#eee;font-size:13px}section{border-top:2px solid #ccc;margin-top:28px}"
    << "figure{display:inline-block;margin:4px 8px 4px 0}figcaption{font-size:12px;color:#555}.note{color:#8a5a00}</style></head><body>\n"
    << "<h1>Dataset quality scan</h1>\n<p>" << recs.size() << " recordings (" << scan.scanned << " scanned now, " << scan.reused
    << " unchanged since their last scan); " << flagged << " with findings. Made by HO-Cap Studio on " << htmlEscape(io::utcStamp())
    << ", without ground truth. Scores: how many robust spreads past the recording's own a sign lies (12 is the threshold; files 100).</p>\n<p>";
  for (const auto& [k, n] : byKind) h << "<span class=\"k\">" << htmlEscape(k) << ": " << n << "</span> ";
  h << "</p>\n<h2>Recordings, worst first</h2>\n<table><tr><th>#</th><th>score</th><th>recording</th><th>frames</th><th>findings</th><th>worst finding</th></tr>\n";
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const auto& r = recs[i];
    h << "<tr><td class=\"n\">" << i + 1 << "</td><td class=\"n\">" << fixed(r.score()) << "</td><td><a href=\"#r" << i + 1 << "\">"
      << htmlEscape(r.path.string()) << "</a></td><td class=\"n\">" << r.frames << "</td><td class=\"n\">" << r.findings.size() << "</td><td>";
    if (r.findings.empty())
      h << "<span class=\"clean\">none</span>";
    else
      h << htmlEscape(r.findings.front().kind + " " + r.findings.front().track + " " + r.findings.front().frames.text());
    h << "</td></tr>\n";
  }
  h << "</table>\n";
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const auto& r = recs[i];
    const std::string folder = folderName(i, r.path);
    h << "<section id=\"r" << i + 1 << "\"><h2>" << i + 1 << ". " << htmlEscape(r.path.string()) << "</h2>\n<p>score " << fixed(r.score()) << ", "
      << r.findings.size() << " findings, " << r.frames << " frames; <a href=\"" << htmlEscape(folder) << "/qa_frames.csv\">qa_frames.csv</a></p>\n";
    for (const auto& n : r.notes) h << "<p class=\"note\">note: " << htmlEscape(n) << "</p>\n";
    if (!drawn[i].problem.empty()) h << "<p class=\"note\">" << htmlEscape(drawn[i].problem) << "</p>\n";
    for (const auto& [file, caption] : drawn[i].thumbnails)
      h << "<figure><img src=\"" << htmlEscape(folder + "/" + file) << "\" alt=\"" << htmlEscape(caption) << "\"><figcaption>" << htmlEscape(caption)
        << "</figcaption></figure>\n";
    if (!drawn[i].thumbnails.empty()) h << "<br>\n";
    for (const auto& p : drawn[i].plots) h << "<img src=\"" << htmlEscape(folder + "/" + p) << "\" alt=\"" << htmlEscape(p) << "\"><br>\n";
    if (!r.findings.empty()) {
      h << "<table><tr><th>score</th><th>kind</th><th>track</th><th>view</th><th>frames</th><th>detail</th></tr>\n";
      for (const auto& f : r.findings)
        h << "<tr><td class=\"n\">" << fixed(f.score) << "</td><td>" << htmlEscape(f.kind) << "</td><td>" << htmlEscape(f.track) << "</td><td>"
          << htmlEscape(f.serial) << "</td><td>" << f.frames.text() << "</td><td>" << htmlEscape(f.detail) << "</td></tr>\n";
      h << "</table>\n";
    }
    h << "</section>\n";
  }
  h << "</body></html>\n";
  io::writeFileAtomic(dir / "index.html", h.str());
}

}  // namespace hocap::qa
