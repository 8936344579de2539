// The whole design-card stack in one process: Qt6, VTK, PCL, OpenCV dnn, Ceres, assimp, GLM,
// Eigen. Each library does a small real computation, and test_no_qt5_linked then checks with
// ldd that none of them dragged Qt5 in (the CMake pitfalls of stack-notes.md).
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <ceres/ceres.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkSphereSource.h>

#include <QtTest>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/dnn.hpp>

class TestStackLinks : public QObject {
  Q_OBJECT
 private slots:
  void vtkBuildsASphere();
  void pclDownsamples();
  void ceresSolves();
  void assimpReadsFromMemory();
  void glmAndOpenCvDnn();
};

void TestStackLinks::vtkBuildsASphere() {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(8);
  sphere->Update();
  QCOMPARE(sphere->GetOutput()->GetNumberOfPoints(), vtkIdType{16 * 6 + 2});
}

void TestStackLinks::pclDownsamples() {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 1000; ++i) cloud->push_back({0.001f * static_cast<float>(i % 10), 0.001f * static_cast<float>(i / 10 % 10), 0.001f * static_cast<float>(i / 100)});
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(0.005f, 0.005f, 0.005f);
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  QVERIFY(out.size() >= 8 && out.size() <= 27);  // a 1 cm cube in 5 mm voxels
}

struct SquareResidual {
  template <typename T>
  bool operator()(const T* x, T* r) const {  // r = x - 3
    r[0] = x[0] - T(3);
    return true;
  }
};

void TestStackLinks::ceresSolves() {
  double x = 0;
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SquareResidual, 1, 1>(new SquareResidual), nullptr, &x);
  ceres::Solver::Options options;
  options.function_tolerance = 1e-16;  // LM damps the first step; let it finish
  options.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  QVERIFY2(std::abs(x - 3) < 1e-6, summary.BriefReport().c_str());
}

void TestStackLinks::assimpReadsFromMemory() {
  const char* obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(obj, std::strlen(obj), aiProcess_Triangulate, "obj");
  QVERIFY(scene && scene->mNumMeshes == 1);
  QCOMPARE(scene->mMeshes[0]->mNumFaces, 1u);
}

void TestStackLinks::glmAndOpenCvDnn() {
  const glm::mat4 t = glm::translate(glm::mat4(1.f), glm::vec3(1, 2, 3));
  QCOMPARE((t * glm::vec4(0, 0, 0, 1)).z, 3.f);
  cv::dnn::Net net;
  QVERIFY(net.empty());
}

QTEST_GUILESS_MAIN(TestStackLinks)
#include "test_stack_links.moc"
