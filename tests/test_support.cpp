#include "test_support.h"

#include <QProcess>
#include <QtTest>
#include <fstream>
#include <sstream>

#include <random>

#include "io/annotation_files.h"
#include "io/calibration.h"
#include "io/npy.h"
#include "io/pose_tracks.h"

namespace hocap::test {

namespace {
ProcessResult run(const QString& program, const QStringList& args) {
  QProcess p;
  p.start(program, args);
  ProcessResult r;
  if (!p.waitForStarted(10000)) {
    r.err = "could not start " + program;
    return r;
  }
  p.waitForFinished(300000);
  r.exitCode = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
  r.out = QString::fromUtf8(p.readAllStandardOutput());
  r.err = QString::fromUtf8(p.readAllStandardError());
  return r;
}
}  // namespace

ProcessResult runPython(const QString& code, const QStringList& args) {
  return run(QStringLiteral(HOCAP_TEST_PYTHON), QStringList{"-c", code} + args);
}

ProcessResult runCli(const QStringList& args) { return run(QStringLiteral(HOCAP_CLI), args); }

TempDir::TempDir(const std::string& name)
    : path_(std::filesystem::path(HOCAP_TEST_DATA) / "tmp" / (name + "-" + std::to_string(QCoreApplication::applicationPid()))) {
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path sharedTree(const std::string& layout) {
  return std::filesystem::path(HOCAP_TEST_DATA) / ("hocap_" + layout);
}

std::filesystem::path sequenceIn(const std::filesystem::path& root) {
  for (const auto& subject : std::filesystem::directory_iterator(root))
    if (subject.path().filename().string().rfind("subject_", 0) == 0)
      for (const auto& seq : std::filesystem::directory_iterator(subject.path()))
        if (seq.is_directory()) return seq.path();
  return {};
}

std::filesystem::path copyTree(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::remove_all(to);
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
  return to;
}

QString qs(const std::filesystem::path& path) { return QString::fromStdString(path.string()); }

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::filesystem::path writeBoxObj(const std::filesystem::path& file, double sx, double sy, double sz) {
  std::ostringstream obj;
  for (int i = 0; i < 8; ++i) obj << "v " << (i & 1 ? sx : 0) << " " << (i & 2 ? sy : 0) << " " << (i & 4 ? sz : 0) << "\n";
  // 1-based corners; outward winding.
  const int f[12][3] = {{1, 3, 2}, {2, 3, 4}, {5, 6, 7}, {6, 8, 7}, {1, 2, 5}, {2, 6, 5},
                        {3, 7, 4}, {4, 7, 8}, {1, 5, 3}, {3, 5, 7}, {2, 4, 6}, {4, 8, 6}};
  for (const auto& t : f) obj << "f " << t[0] << " " << t[1] << " " << t[2] << "\n";
  writeText(file, obj.str());
  return file;
}

void turnCamera(const std::filesystem::path& datasetRoot, const std::string& serial, double degrees) {
  for (const auto& e : std::filesystem::directory_iterator(datasetRoot / "calibration" / "extrinsics")) {
    auto extr = io::readExtrinsicsYaml(e.path());
    for (auto& [key, m] : extr.entries)
      if (key == serial) {
        Eigen::Isometry3d master_from_cam = io::toIsometry(m);
        master_from_cam.linear() = master_from_cam.linear() * Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
        m = io::toRigid34(master_from_cam);
      }
    io::writeExtrinsicsYaml(e.path(), extr);
  }
}

bool jitterObjectPoses(const std::filesystem::path& posesO, int K, int N, int begin, int end, double amplitudeM) {
  auto poses = io::readPoseTracks(posesO, K, N);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jump(-amplitudeM, amplitudeM);
  for (int f = begin; f < end; ++f) {
    auto p = poses.get(0, f);
    if (!p) return false;
    p->translation() += Eigen::Vector3d(jump(rng), jump(rng), jump(rng));
    poses.set(0, f, *p);
  }
  io::writePosesO(posesO, io::NpyArray::from({static_cast<std::size_t>(K), static_cast<std::size_t>(N), 7}, poses.values()));
  return true;
}

}  // namespace hocap::test
