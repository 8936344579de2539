#include "export/video.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "export/overlay.h"
#include "geometry/pinhole_camera.h"
#include "geometry/rasterizer.h"
#include "io/pose_tracks.h"
#include "io/atomic_write.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/npy.h"
#include "io/layout_paths.h"

namespace hocap::exporting {
namespace {

namespace fs = std::filesystem;

// Per frame: the poses of a file of HO-Cap poses, empty where the file says unset (-1).
using FramePoses = std::vector<std::optional<Eigen::Isometry3d>>;

FramePoses readPv(const fs::path& path, int N) {
  const auto poses = io::readPosesPv(path, N);  // validates dtype and shape
  const auto a = io::readNpy(path).asDoubles();
  FramePoses out(poses.size());
  const bool matrices = a.size() == poses.size() * 16;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const bool set = matrices ? a[f * 16 + 15] == 1.0 : !(a[f * 7] == -1.0 && a[f * 7 + 3] == -1.0);
    if (set) out[f] = poses[f];
  }
  return out;
}

std::vector<FramePoses> readObjects(const fs::path& path, int K, int N) {
  return io::readPoseTracks(path, K, N).toOptional();
}

// The image scaled to fit the tile (aspect kept, centred on black).
cv::Mat fitTile(const cv::Mat& img, const cv::Size& tile, double& scale, cv::Point& offset) {
  scale = std::min(static_cast<double>(tile.width) / img.cols, static_cast<double>(tile.height) / img.rows);
  const cv::Size size(std::max(1, static_cast<int>(std::lround(img.cols * scale))), std::max(1, static_cast<int>(std::lround(img.rows * scale))));
  cv::Mat small;
  cv::resize(img, small, size, 0, 0, cv::INTER_AREA);
  offset = {(tile.width - size.width) / 2, (tile.height - size.height) / 2};
  return small;
}

void caption(cv::Mat& tile, const std::string& text) {
  cv::putText(tile, text, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(tile, text, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

ExportSummary exportVideo(const ExportInput& in, const fs::path& out, const ExportProgress& progress, const VideoOptions& options) {
  const auto& seq = *in.sequence;
  ExportSummary sum;
  sum.format = "video";
  sum.out = out / options.file_name;
  const int N = seq.numFrames();
  const int K = static_cast<int>(seq.objects.size());
  const cv::Size tile(options.tile_width, options.tile_height);

  // Which label belongs to which camera and frame.
  std::vector<int> cameras;
  std::map<std::pair<int, int>, const LabelledImage*> labelled;
  for (const auto& im : in.images) {
    if (cameras.empty() || cameras.back() != im.camera) cameras.push_back(im.camera);
    labelled[{im.camera, im.frame}] = &im;
  }

  // The HoloLens tile's scene: poses_pv.npy and poses_o.npy at the sequence root.
  std::optional<FramePoses> pv;
  std::vector<FramePoses> objects;
  std::vector<io::TriangleMesh> meshes;
  if (seq.hololens) {
    const auto pvPath = seq.folder / io::paths::kPosesPv;
    const auto oPath = seq.folder / io::paths::kPosesO;
    try {
      if (!fs::exists(pvPath)) throw io::FormatError(pvPath, "file is missing");
      pv = readPv(pvPath, N);
      if (fs::exists(oPath)) objects = readObjects(oPath, K, N);
      for (const auto& o : seq.objects) meshes.push_back(io::loadMesh(o.cleaned_mesh));
    } catch (const io::FormatError& e) {
      pv.reset();
      sum.warnings.push_back(std::string(e.what()) + ": HoloLens tile without labels");
    }
  }

  const int views = static_cast<int>(cameras.size()) + (seq.hololens ? 1 : 0);
  const int cols = std::min(options.columns, std::max(1, views));
  const int rows = (views + cols - 1) / cols;
  const cv::Size frameSize(cols * tile.width, rows * tile.height);
  fs::create_directories(out);
  // cv::VideoWriter writes only to a path: a temporary beside the target (same extension, so
  // the same container), renamed over it once the last frame is in.
  const double fps = seq.meta.fps > 0 ? seq.meta.fps : 30.0;
  io::writeViaTemporary(sum.out, [&](const fs::path& tmp) {
    const int fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    cv::VideoWriter writer(tmp.string(), cv::CAP_FFMPEG, fourcc, fps, frameSize);
    if (!writer.isOpened()) writer.open(tmp.string(), cv::CAP_ANY, fourcc, fps, frameSize);
    if (!writer.isOpened()) throw std::runtime_error(tmp.string() + ": OpenCV cannot write an mp4v video here (no FFmpeg backend?)");

    try {
      for (int f = 0; f < N; ++f) {
        cv::Mat grid(frameSize, CV_8UC3, cv::Scalar(0, 0, 0));
        const io::LabelFrame* anyLabel = nullptr;  // for the HoloLens tile's hand joints
        const io::Camera* anyCamera = nullptr;
        std::vector<io::LabelFrame> labels(cameras.size());
        for (std::size_t i = 0; i < cameras.size(); ++i) {
          const auto& cam = seq.realsense[static_cast<std::size_t>(cameras[i])];
          cv::Mat cell = grid(cv::Rect((static_cast<int>(i) % cols) * tile.width, (static_cast<int>(i) / cols) * tile.height, tile.width, tile.height));
          const auto it = labelled.find({cameras[i], f});
          std::string what = cam.serial + "  " + std::to_string(f);
          if (it == labelled.end()) what += "  no label";
          if (fs::exists(seq.colorPath(cam.serial, f))) {
            double s;
            cv::Point at;
            cv::Mat small = fitTile(io::readColorImage(seq.colorPath(cam.serial, f)), tile, s, at);
            if (it != labelled.end()) {
              labels[i] = io::readLabelFrame(it->second->label, cam.height, cam.width);
              small = drawLabelOverlay(small, labels[i]);
              if (!anyLabel) {
                anyLabel = &labels[i];
                anyCamera = &cam;
              }
            }
            small.copyTo(cell(cv::Rect(at, small.size())));
          } else {
            what += "  no image";
          }
          caption(cell, what);
        }
        if (seq.hololens) {
          const auto& cam = *seq.hololens;
          const int i = static_cast<int>(cameras.size());
          cv::Mat cell = grid(cv::Rect((i % cols) * tile.width, (i / cols) * tile.height, tile.width, tile.height));
          const auto path = seq.colorPath(cam.serial, f);
          if (fs::exists(path)) {
            double s;
            cv::Point at;
            cv::Mat small = fitTile(io::readColorImage(path), tile, s, at);
            // The PV label drawn at the tile's size: objects rendered, hand joints projected.
            if (pv && (*pv)[static_cast<std::size_t>(f)]) {
              const geometry::PinholeCamera full{cam.K, *(*pv)[static_cast<std::size_t>(f)], cam.width, cam.height};
              const geometry::PinholeCamera pc = geometry::scaledCamera(full, s, full.world_from_cam);
              geometry::Rasterizer r(geometry::PinholeCamera{pc.K, pc.world_from_cam, small.cols, small.rows});
              r.clear();
              for (std::size_t k = 0; k < objects.size() && k < meshes.size(); ++k)
                if (const auto& p = objects[k][static_cast<std::size_t>(f)]) {
                  geometry::RenderMesh rm;
                  rm.vertices = &meshes[k].vertices;
                  rm.faces = &meshes[k].faces;
                  rm.world_from_object = *p;
                  rm.label = static_cast<std::uint8_t>(k + 1);
                  r.draw(rm);
                }
              io::LabelFrame l;
              l.seg_mask = r.labels().clone();
              l.obj_class_names = in.class_names;
              if (anyLabel) {
                const Eigen::Isometry3d pvFromRs = r.camera().camFromWorld() * *anyCamera->world_from_cam;
                for (int side = 0; side < 2; ++side)
                  for (int j = 0; j < io::kNumHandJoints; ++j) {
                    const Eigen::Vector3f& q = anyLabel->hand_joints_3d[static_cast<std::size_t>(side)][static_cast<std::size_t>(j)];
                    if ((q.array() == -1.0f).all()) continue;
                    const Eigen::Vector3d pcam = pvFromRs * q.cast<double>();
                    if (pcam.z() <= 1e-3) continue;
                    const Eigen::Vector3d uv = r.camera().projectCam(pcam);
                    const long u = std::lround(uv.x()), v = std::lround(uv.y());
                    if (u < 0 || v < 0 || u >= small.cols || v >= small.rows) continue;
                    l.hand_joints_2d[static_cast<std::size_t>(side)][static_cast<std::size_t>(j)] << u, v;
                  }
              }
              small = drawLabelOverlay(small, l);
            }
            small.copyTo(cell(cv::Rect(at, small.size())));
            caption(cell, cam.serial + "  " + std::to_string(f) + (pv ? "" : "  no poses_pv"));
          } else {
            caption(cell, cam.serial + "  " + std::to_string(f) + "  no image");
          }
        }
        writer.write(grid);
        ++sum.images;
        if (progress) progress(f + 1, N, "video");
      }
      writer.release();
    } catch (...) {
      writer.release();
      throw;
    }
  });
  sum.files = 1;
  sum.detail = std::to_string(views) + " views, " + std::to_string(frameSize.width) + "x" + std::to_string(frameSize.height) + " at " +
               std::to_string(static_cast<int>(std::lround(fps))) + " fps";
  return sum;
}

}  // namespace hocap::exporting
