#include "geometry/rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace hocap::geometry {
namespace {

cv::Vec3b sampleTexture(const cv::Mat& tex, double u, double v) {
  // OBJ texture coordinates start at the bottom-left; image rows start at the top.
  const double x = std::clamp(u - std::floor(u), 0.0, 1.0) * (tex.cols - 1);
  const double y = (1.0 - std::clamp(v - std::floor(v), 0.0, 1.0)) * (tex.rows - 1);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, tex.cols - 1), y1 = std::min(y0 + 1, tex.rows - 1);
  const double fx = x - x0, fy = y - y0;
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    const double top = (1 - fx) * tex.at<cv::Vec3b>(y0, x0)[c] + fx * tex.at<cv::Vec3b>(y0, x1)[c];
    const double bottom = (1 - fx) * tex.at<cv::Vec3b>(y1, x0)[c] + fx * tex.at<cv::Vec3b>(y1, x1)[c];
    out[c] = cv::saturate_cast<std::uint8_t>((1 - fy) * top + fy * bottom);
  }
  return out;
}

}  // namespace

Rasterizer::Rasterizer(PinholeCamera camera, double near) : camera_(std::move(camera)), near_(near) { clear(); }

void Rasterizer::clear(const cv::Vec3b& background) {
  depth_ = cv::Mat::zeros(camera_.height, camera_.width, CV_32FC1);
  labels_ = cv::Mat::zeros(camera_.height, camera_.width, CV_8UC1);
  color_ = cv::Mat(camera_.height, camera_.width, CV_8UC3, cv::Scalar(background[0], background[1], background[2]));
}

cv::Mat Rasterizer::depthMillimetres() const {
  cv::Mat mm;
  depth_.convertTo(mm, CV_16UC1, 1000.0);  // rounds to the nearest millimetre; 0 stays 0
  return mm;
}

void Rasterizer::draw(const RenderMesh& mesh) {
  const Eigen::Isometry3d camFromObject = camera_.camFromWorld() * mesh.world_from_object;
  const auto& verts = *mesh.vertices;
  std::vector<Vertex> cam(verts.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    cam[i].cam = camFromObject * verts[i].cast<double>();
    if (mesh.texture && mesh.uvs) cam[i].color = Eigen::Vector3d((*mesh.uvs)[i].x(), (*mesh.uvs)[i].y(), 0);
    else if (mesh.colors) cam[i].color = (*mesh.colors)[i].cast<double>();
    else cam[i].color = mesh.flat_color.cast<double>();
  }
  for (const auto& f : *mesh.faces) drawTriangle(cam[static_cast<std::size_t>(f[0])], cam[static_cast<std::size_t>(f[1])], cam[static_cast<std::size_t>(f[2])], mesh);
}

// Clips against the near plane (a triangle becomes up to two), then fills.
void Rasterizer::drawTriangle(const Vertex& a, const Vertex& b, const Vertex& c, const RenderMesh& mesh) {
  const std::array<const Vertex*, 3> in{&a, &b, &c};
  int behind = 0;
  for (const auto* v : in) behind += v->cam.z() < near_;
  if (behind == 3) return;
  if (behind == 0) {
    fill(a, b, c, mesh);
    return;
  }
  std::vector<Vertex> poly;
  for (int i = 0; i < 3; ++i) {
    const Vertex& p = *in[static_cast<std::size_t>(i)];
    const Vertex& q = *in[static_cast<std::size_t>((i + 1) % 3)];
    const bool pIn = p.cam.z() >= near_, qIn = q.cam.z() >= near_;
    if (pIn) poly.push_back(p);
    if (pIn != qIn) {
      const double t = (near_ - p.cam.z()) / (q.cam.z() - p.cam.z());
      poly.push_back({p.cam + t * (q.cam - p.cam), p.color + t * (q.color - p.color)});
    }
  }
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) fill(poly[0], poly[i], poly[i + 1], mesh);
}

void Rasterizer::fill(const Vertex& a, const Vertex& b, const Vertex& c, const RenderMesh& mesh) {
  const Eigen::Vector3d pa = camera_.projectCam(a.cam), pb = camera_.projectCam(b.cam), pc = camera_.projectCam(c.cam);
  const double area = (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pb.y() - pa.y()) * (pc.x() - pa.x());
  if (std::abs(area) < 1e-12) return;
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.x(), pb.x(), pc.x()}))));
  const int x1 = std::min(camera_.width - 1, static_cast<int>(std::floor(std::max({pa.x(), pb.x(), pc.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.y(), pb.y(), pc.y()}))));
  const int y1 = std::min(camera_.height - 1, static_cast<int>(std::floor(std::max({pa.y(), pb.y(), pc.y()}))));
  if (x0 > x1 || y0 > y1) return;
  const double invArea = 1.0 / area;
  // Perspective-correct interpolation: 1/z and attribute/z are linear in screen space.
  const double iza = 1.0 / a.cam.z(), izb = 1.0 / b.cam.z(), izc = 1.0 / c.cam.z();
  const double eps = -1e-9;
  for (int y = y0; y <= y1; ++y) {
    auto* depthRow = depth_.ptr<float>(y);
    auto* labelRow = labels_.ptr<std::uint8_t>(y);
    auto* colorRow = color_.ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      const double w0 = ((pb.x() - x) * (pc.y() - y) - (pb.y() - y) * (pc.x() - x)) * invArea;
      const double w1 = ((pc.x() - x) * (pa.y() - y) - (pc.y() - y) * (pa.x() - x)) * invArea;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < eps || w1 < eps || w2 < eps) continue;
      const double iz = w0 * iza + w1 * izb + w2 * izc;
      const double z = 1.0 / iz;
      const float current = depthRow[x];
      if (current != 0.f && z >= current) continue;
      depthRow[x] = static_cast<float>(z);
      labelRow[x] = mesh.label;
      const Eigen::Vector3d attr = (w0 * iza * a.color + w1 * izb * b.color + w2 * izc * c.color) * z;
      if (mesh.texture && mesh.uvs) {
        colorRow[x] = sampleTexture(*mesh.texture, attr.x(), attr.y());
      } else {
        colorRow[x] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(attr.x()), cv::saturate_cast<std::uint8_t>(attr.y()),
                                cv::saturate_cast<std::uint8_t>(attr.z()));
      }
    }
  }
}

}  // namespace hocap::geometry
