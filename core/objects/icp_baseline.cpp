// PCL's registration templates stay in this one translation unit (slow to compile).
#include "objects/icp_baseline.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>

namespace hocap::objects {

IcpResult pointToPlaneIcp(const std::vector<Eigen::Vector3f>& worldPoints, const io::TriangleMesh& model, const Eigen::Isometry3d& init,
                          int maxIterations, double maxCorrespondence) {
  using Cloud = pcl::PointCloud<pcl::PointNormal>;
  Cloud::Ptr source(new Cloud), target(new Cloud);
  // Scene points into the object frame of the initial guess; ICP then finds the correction.
  const Eigen::Isometry3d objectFromWorld = init.inverse();
  for (const auto& p : worldPoints) {
    const Eigen::Vector3f q = (objectFromWorld * p.cast<double>()).cast<float>();
    pcl::PointNormal pn;
    pn.x = q.x(); pn.y = q.y(); pn.z = q.z();
    pn.normal_x = pn.normal_y = pn.normal_z = 0;
    source->push_back(pn);
  }
  for (std::size_t i = 0; i < model.vertices.size(); ++i) {
    pcl::PointNormal pn;
    pn.x = model.vertices[i].x(); pn.y = model.vertices[i].y(); pn.z = model.vertices[i].z();
    pn.normal_x = model.normals[i].x(); pn.normal_y = model.normals[i].y(); pn.normal_z = model.normals[i].z();
    target->push_back(pn);
  }
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  icp.setInputSource(source);
  icp.setInputTarget(target);
  icp.setMaximumIterations(maxIterations);
  icp.setMaxCorrespondenceDistance(maxCorrespondence);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-12);
  Cloud aligned;
  icp.align(aligned);
  IcpResult r;
  r.converged = icp.hasConverged();
  r.fitness = icp.getFitnessScore();
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  correction.matrix() = icp.getFinalTransformation().cast<double>();
  // correction maps scene (in the guessed object frame) onto the model: object_from_world.
  r.world_from_object = (correction * objectFromWorld).inverse();
  return r;
}

}  // namespace hocap::objects
