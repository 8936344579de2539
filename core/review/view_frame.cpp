#include "review/view_frame.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "export/overlay.h"
#include "geometry/rasterizer.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "pipeline/segmentation_source.h"

namespace fs = std::filesystem;

namespace hocap::review {

namespace {

int reducedFlag(int reduce) {
  switch (reduce) {
    case 2: return cv::IMREAD_REDUCED_COLOR_2;
    case 4: return cv::IMREAD_REDUCED_COLOR_4;
    case 8: return cv::IMREAD_REDUCED_COLOR_8;
    default: return cv::IMREAD_COLOR;
  }
}

// One read of the file through io::readImageFile (a truncated copy is refused: OpenCV would
// decode the part that is there and show a grey band without a word; a header larger than the
// camera is refused before anything is allocated), decoded at 1/reduce: libjpeg scales while
// it decodes, which is most of the grid's speed.
cv::Mat readReducedColor(const fs::path& path, int reduce, cv::Size camera) {
  io::ImageProbe probe;
  cv::Mat img = io::readImageFile(path, reducedFlag(reduce), camera, &probe);
  // PNG has no reduced decoding: shrink after.
  const cv::Size want((img.cols + reduce - 1) / reduce, (img.rows + reduce - 1) / reduce);
  if (probe.format == io::ImageFormat::Png && reduce > 1) cv::resize(img, img, want, 0, 0, cv::INTER_AREA);
  return img;
}

cv::Mat toSize(const cv::Mat& m, cv::Size size) {
  if (m.empty() || m.size() == size) return m;
  cv::Mat out;
  cv::resize(m, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

// Pixel centres stay pixel centres: u' = (u + 0.5) / r - 0.5.
cv::Point2f reducedPixel(double u, double v, int r) {
  return {static_cast<float>((u + 0.5) / r - 0.5), static_cast<float>((v + 0.5) / r - 0.5)};
}

void appendError(std::string& error, const std::string& more) {
  if (more.empty()) return;
  error += error.empty() ? more : "; " + more;
}

// A file of this view-frame that cannot be shown: said on the tile by its name, listed with
// its path. A FormatError's own text names the file already: only its detail is added.
void failed(ViewFrame& f, const fs::path& file, const std::exception& e) {
  const auto* format = dynamic_cast<const io::FormatError*>(&e);
  const std::string detail = format ? format->detail() : e.what();
  appendError(f.error, file.filename().string() + ": " + detail);
  f.problems.push_back({file.string(), detail, f.frame});
}

}  // namespace

ViewFrame readViewFrame(const ReviewData& data, int view, int frame, int reduce, Layers layers) {
  ViewFrame f;
  f.view = view;
  f.frame = frame;
  f.reduce = reduce;
  const auto& seq = data.sequence();
  const auto& cam = data.camera(view);
  const cv::Size size((cam.width + reduce - 1) / reduce, (cam.height + reduce - 1) / reduce);
  if (!fs::is_directory(seq.cameraDir(cam.serial))) {
    f.error = "the folder " + cam.serial + "/ is missing: no images of this view";
    return f;
  }
  const cv::Size cameraSize(cam.width, cam.height);
  try {
    f.color = readReducedColor(seq.colorPath(cam.serial, frame), reduce, cameraSize);
  } catch (const std::exception& e) {
    failed(f, seq.colorPath(cam.serial, frame), e);
  }
  if (!f.color.empty() && f.color.size() != size) cv::resize(f.color, f.color, size, 0, 0, cv::INTER_AREA);

  if (layers & (kMasks | kKeypoints)) {
    const auto labelPath = seq.labelPath(cam.serial, frame);
    if (!data.isHoloLens(view) && fs::exists(labelPath)) {
      try {
        // The camera's size bounds the mask when the intrinsics give it (0: not known).
        const bool sized = cam.width > 0 && cam.height > 0;
        const auto label = io::readLabelFrame(labelPath, sized ? cam.height : -1, sized ? cam.width : -1);
        f.labels = toSize(label.seg_mask, size);
        f.labelSource = "labels";
        for (int s = 0; s < 2; ++s) {
          std::vector<cv::Point2f> pts;
          bool any = false;
          for (const auto& j : label.hand_joints_2d[static_cast<std::size_t>(s)]) {
            const bool ok = j(0) >= 0 && j(1) >= 0;
            any |= ok;
            pts.push_back(ok ? reducedPixel(static_cast<double>(j(0)), static_cast<double>(j(1)), reduce) : cv::Point2f(NAN, NAN));
          }
          if (any) f.joints[static_cast<std::size_t>(s)] = std::move(pts);
        }
      } catch (const std::exception& e) {
        failed(f, labelPath, e);
      }
    } else if (!data.isHoloLens(view)) {
      // No label file yet: the masks of the segment stage and MediaPipe's landmarks.
      const auto maskPath = data.maskDir() / cam.serial / "mask" / ("mask_" + io::frameId(frame) + ".png");
      if (fs::exists(maskPath)) {
        try {
          f.labels = toSize(io::readMaskImage(maskPath, cameraSize), size);
          f.labelSource = "masks";
        } catch (const std::exception& e) {
          failed(f, maskPath, e);
        }
      }
      const auto* marks = data.landmarks();
      if (marks && view < static_cast<int>(marks->views.size()) && marks->hasView(view) && frame < marks->frames) {
        for (int s = 0; s < 2; ++s) {
          std::vector<cv::Point2f> pts;
          bool any = false;
          for (int j = 0; j < io::kNumHandJoints; ++j) {
            const auto& p = marks->at(view, s, frame, j);
            any |= p.has_value();
            pts.push_back(p ? reducedPixel((*p)(0), (*p)(1), reduce) : cv::Point2f(NAN, NAN));
          }
          if (any) f.joints[static_cast<std::size_t>(s)] = std::move(pts);
        }
      }
    }
  }

  if ((layers & kDepth) && !data.isHoloLens(view)) {
    const auto depthPath = seq.depthPath(cam.serial, frame);
    try {
      f.depth = toSize(io::readDepthImage(depthPath, cameraSize), size);
    } catch (const std::exception& e) {
      failed(f, depthPath, e);
    }
  }

  if ((layers & kMeshes) && data.meshes()) {
    if (const auto pose = data.worldFromCam(view, frame)) {
      const geometry::PinholeCamera full{cam.K, *pose, cam.width, cam.height};
      geometry::Rasterizer r(geometry::scaledCamera(full, 1.0 / reduce, *pose));
      r.clear();
      data.meshes()->draw(r, data.poses(), frame);
      f.meshLabels = toSize(r.labels(), size);
    }
  }
  return f;
}

namespace {

cv::Vec3b bgr(int value) {
  const cv::Scalar c = exporting::labelColor(value);
  return {static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2])};
}

// Pixels whose 4-neighbourhood holds another value: the outline of every region at once.
cv::Mat boundaries(const cv::Mat& labels) {
  cv::Mat lo, hi;
  cv::erode(labels, lo, cv::Mat());
  cv::dilate(labels, hi, cv::Mat());
  return lo != hi;
}

void drawLabels(cv::Mat& out, const cv::Mat& labels, double alpha, bool fill) {
  if (labels.empty() || labels.size() != out.size()) return;
  cv::Mat lut(1, 256, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 1; v < 256; ++v) lut.at<cv::Vec3b>(0, v) = bgr(v);
  cv::Mat labels3, tint;
  cv::cvtColor(labels, labels3, cv::COLOR_GRAY2BGR);
  cv::LUT(labels3, lut, tint);
  const cv::Mat inside = labels > 0;
  if (fill) {
    cv::Mat blended;
    cv::addWeighted(out, 1.0 - alpha, tint, alpha, 0.0, blended);
    blended.copyTo(out, inside);
  }
  tint.copyTo(out, boundaries(labels) & inside);
}

void drawSkeleton(cv::Mat& out, const std::vector<cv::Point2f>& joints, int side) {
  if (joints.size() != io::kNumHandJoints) return;
  const int line = std::max(1, out.cols / 320);
  const cv::Scalar sideColor = exporting::labelColor(5 + side);
  auto ok = [](const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); };
  for (const auto& b : exporting::kHandBones) {
    const auto& a = joints[static_cast<std::size_t>(b[0])];
    const auto& c = joints[static_cast<std::size_t>(b[1])];
    if (ok(a) && ok(c)) cv::line(out, a, c, cv::Scalar(255, 255, 255), line, cv::LINE_AA);
  }
  for (const auto& p : joints)
    if (ok(p)) cv::circle(out, p, line + 1, sideColor, cv::FILLED, cv::LINE_AA);
}

}  // namespace

cv::Mat composeViewFrame(const ViewFrame& f, Layers layers) {
  cv::Mat out;
  if ((layers & kDepth) && !f.depth.empty()) {
    // Near (0.3 m) to far (2 m) through the turbo map; invalid depth is black.
    cv::Mat scaled;
    f.depth.convertTo(scaled, CV_8U, -255.0 / 1700.0, 255.0 * 2000.0 / 1700.0);
    cv::applyColorMap(scaled, out, cv::COLORMAP_TURBO);
    out.setTo(cv::Scalar(0, 0, 0), f.depth == 0);
  } else if (!f.color.empty()) {
    out = f.color.clone();
  } else {
    return {};
  }
  if (layers & kMasks) drawLabels(out, f.labels, 0.45, true);
  if (layers & kMeshes) drawLabels(out, f.meshLabels, 0.0, false);
  if (layers & kKeypoints)
    for (int s = 0; s < 2; ++s) drawSkeleton(out, f.joints[static_cast<std::size_t>(s)], s);
  return out;
}

}  // namespace hocap::review
