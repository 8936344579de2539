#pragma once
// The posed MANO surface for the surface pass of the hand fit (HO-Cap eq. 7's SDF term): posed
// vertices with their analytic derivatives through linear blend skinning and the pose blend
// shapes, the closest point of the posed mesh to a hand point, and the isolation of the hand's
// points from a fused cloud. The paper evaluates the SDF of the posed mesh at the isolated hand
// points; here each point is matched to its closest triangle once per round and the residual is
// its distance along that triangle's normal (point-to-plane), re-matched until it settles.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "hands/mano_model.h"

namespace ceres {
class CostFunction;
}

namespace hocap::hands {

using PoseJacobian = Eigen::Matrix<double, Eigen::Dynamic, kManoPoseSize, Eigen::RowMajor>;

// The parts of a model the surface pass reads vertex by vertex, laid out for that.
struct ManoSurfaceModel {
  explicit ManoSurfaceModel(const ManoModel& model);
  const ManoModel* model;
  Eigen::Matrix<double, Eigen::Dynamic, kManoPoseBlends, Eigen::RowMajor> poseDirs;  // row 3v + axis
  std::vector<std::vector<std::pair<int, double>>> weights;  // non-zero skinning weights per vertex
  std::vector<std::vector<int>> vertexFaces;                 // faces (of the closed mesh) at each vertex
};

// T(beta) and J(beta) for fixed betas (MANO eq. 2): constants of a per-frame pose fit.
struct ShapedMano {
  RowMatrixX3<double> vertices;  // 778 x 3
  std::array<Eigen::Vector3d, kManoJoints> restJoints;
};
ShapedMano shapeMano(const ManoModel& model, const std::array<double, 10>& betas);

// Posed positions of the vertices `ids` (rows of `values`), and if `jacobian` is given their
// derivatives with respect to pose51 (row 3i + axis for ids[i]). Matches hands::forward().
void posedVertices(const ManoSurfaceModel& surface, const ShapedMano& shaped, const double* pose51,
                   const std::vector<int>& ids, RowMatrixX3<double>& values, PoseJacobian* jacobian);

// The vertices of a posed mesh in a uniform grid of `cell`-sized cubes, for nearest-vertex
// queries within one cell's reach.
class VertexGrid {
 public:
  VertexGrid(const RowMatrixX3<double>& vertices, double cell);
  static constexpr int kNearest = 6;
  // Up to kNearest nearest vertices among the 27 cells around p (-1 where fewer), nearest first.
  std::array<int, kNearest> nearest(const Eigen::Vector3d& p) const;
  bool anyWithin(const Eigen::Vector3d& p, double radius) const;  // radius <= cell

 private:
  template <typename F>
  void forNeighbours(const Eigen::Vector3d& p, F&& f) const;
  const RowMatrixX3<double>& vertices_;
  double cell_;
  Eigen::Vector3d origin_;
  Eigen::Vector3i dims_;
  std::vector<int> cellStart_;  // counting sort of the vertices by cell
  std::vector<int> cellVertices_;
};

// The 21 joints (rows, MediaPipe order as ManoOutput::joints21) and, if `jacobian` is given,
// their derivatives with respect to pose51 (row 3i + axis): the keypoint pass's analytic
// counterpart of manoJoints (hands/mano_joints.h).
void posedJoints(const ManoSurfaceModel& surface, const ShapedMano& shaped, const double* pose51, RowMatrixX3<double>& joints21,
                 PoseJacobian* jacobian);

// Closest points of a posed mesh, searched among the triangles around the 6 nearest vertices
// (the nearest alone can miss the closest triangle where faces are long and thin):
// exact for points near the surface, which is all the fit uses. Keeps a reference to `vertices`.
class PosedSurface {
 public:
  PosedSurface(const ManoSurfaceModel& surface, const RowMatrixX3<double>& vertices, double cell = 0.01);
  struct Hit {
    bool found = false;
    int face = -1;
    std::array<int, 3> vertex{};
    Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
    Eigen::Vector3d closest = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // of the face
    double distance = 0;                               // unsigned
  };
  // Nothing found when no vertex lies within one grid cell's reach of p.
  Hit closest(const Eigen::Vector3d& p) const;

 private:
  const ManoSurfaceModel& surface_;
  const RowMatrixX3<double>& vertices_;
  VertexGrid grid_;
};

// One hand point matched to a triangle of the posed mesh (for SurfacePointsCost).
struct SurfaceMatch {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  std::array<int, 3> vertex{};
  Eigen::Vector3d barycentric;
  double weight = 1;  // the residual is sqrt(weight) * 1000 * normal . (point - surface) (mm)
};

// The points matched to their closest triangles of the posed mesh, those within `maxDistance`
// kept. Robust weights of iteratively reweighted least squares (a loss on one block would act
// on the sum): 1 within `huber`, huber / distance beyond; then scaled so that they sum to
// `total` (the term is a mean). `sumSquared`: of the kept points' distances (m^2).
std::vector<SurfaceMatch> matchSurfacePoints(const ManoSurfaceModel& surface, const RowMatrixX3<double>& posed,
                                             const std::vector<Eigen::Vector3d>& points, double maxDistance, double huber, double total,
                                             double* sumSquared = nullptr);

// One residual per match: the point's distance (mm) along the matched triangle's normal to the
// triangle as it moves with pose51 (one parameter block of 51). Analytic derivatives.
ceres::CostFunction* makeSurfacePointsCost(const ManoSurfaceModel& surface, const ShapedMano& shaped,
                                           std::vector<SurfaceMatch> matches);

// The points of a fused cloud within `radius` of the posed hand (the reference's 1 cm). With
// `faces` (the model's), the distance to the closest triangle around the nearest vertices;
// without, to the nearest posed vertex (MANO's lie a few mm apart, well inside the radius).
std::vector<Eigen::Vector3f> isolateHandPoints(const std::vector<Eigen::Vector3f>& cloud, const ManoOutput& posed,
                                               double radius = 0.01, const RowMatrixX3<int>* faces = nullptr);

}  // namespace hocap::hands
