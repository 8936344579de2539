#pragma once
// A CPU z-buffer rasteriser: renders depth, label ids and colour of triangle meshes for any
// pinhole camera. It makes the synthetic sensor images and the seg_mask of label files, and
// needs no GPU (none exists on the machines this runs on). Pixels are sampled at integer
// coordinates, the convention of K (pixel (0,0) is the centre of the first pixel).
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole_camera.h"

namespace hocap::geometry {

struct RenderMesh {
  const std::vector<Eigen::Vector3f>* vertices = nullptr;  // object frame, metres
  const std::vector<Eigen::Vector3i>* faces = nullptr;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  std::uint8_t label = 1;                                  // written into the label image
  const std::vector<Eigen::Vector3f>* colors = nullptr;    // per vertex, BGR 0..255 (optional)
  const std::vector<Eigen::Vector2f>* uvs = nullptr;       // per vertex, with `texture`
  const cv::Mat* texture = nullptr;                        // CV_8UC3 BGR, OBJ convention (v up)
  Eigen::Vector3f flat_color = Eigen::Vector3f(180, 180, 180);  // when neither is given
};

class Rasterizer {
 public:
  explicit Rasterizer(PinholeCamera camera, double near = 0.05);

  void clear(const cv::Vec3b& background = cv::Vec3b(0, 0, 0));
  void draw(const RenderMesh& mesh);

  const cv::Mat& depth() const { return depth_; }   // CV_32FC1, metres along z; 0 = nothing
  const cv::Mat& labels() const { return labels_; } // CV_8UC1; 0 = nothing
  const cv::Mat& color() const { return color_; }   // CV_8UC3 BGR
  cv::Mat depthMillimetres() const;                 // CV_16UC1 rounded, as RealSense depth PNGs
  const PinholeCamera& camera() const { return camera_; }

 private:
  struct Vertex {
    Eigen::Vector3d cam;    // camera frame
    Eigen::Vector3d color;  // BGR, or (u, v, 0) when textured
  };
  void drawTriangle(const Vertex& a, const Vertex& b, const Vertex& c, const RenderMesh& mesh);
  void fill(const Vertex& a, const Vertex& b, const Vertex& c, const RenderMesh& mesh);

  PinholeCamera camera_;
  double near_;
  cv::Mat depth_, labels_, color_;
};

}  // namespace hocap::geometry
