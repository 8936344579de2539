#pragma once
// Shared helpers of the test suites: temporary folders, the shared HO-Cap trees, and running
// Debian's python3 (numpy) or the hocap CLI as a separate process, as a user would.
#include <QString>
#include <QStringList>
#include <filesystem>
#include <string>

namespace hocap::test {

struct ProcessResult {
  int exitCode = -1;
  QString out;
  QString err;
};

// Runs /usr/bin/python3 with `code` as the script and `args` as sys.argv[1:].
ProcessResult runPython(const QString& code, const QStringList& args = {});
// Runs the built `hocap` with `args`.
ProcessResult runCli(const QStringList& args);

// A fresh folder under the build's test-data, removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The trees written by fixtures/make_hocap_trees.py (ctest fixture "hocap_trees").
std::filesystem::path sharedTree(const std::string& layout = "v2");  // dataset root
std::filesystem::path sequenceIn(const std::filesystem::path& root);  // root/subject_1/<date>
// A private copy of a shared tree that a test may damage.
std::filesystem::path copyTree(const std::filesystem::path& from, const std::filesystem::path& to);

// The rig of a dataset root with camera `serial` turned by `degrees` about its x axis after
// calibration: its extrinsics no longer match its depth (the calibration fault of hocap qa).
void turnCamera(const std::filesystem::path& datasetRoot, const std::string& serial, double degrees);

// Object 0's poses in a poses_o file (K objects, N frames) moved by up to `amplitudeM` a
// coordinate, uniformly at random (seed 5), over frames [begin, end): the jitter fault of hocap
// qa. False if a frame there has no pose.
bool jitterObjectPoses(const std::filesystem::path& posesO, int K, int N, int begin, int end, double amplitudeM);

QString qs(const std::filesystem::path& path);  // a path for QProcess arguments
std::string readText(const std::filesystem::path& path);
// An OBJ box sx x sy x sz (in whatever unit the numbers are) with outward-wound triangles.
std::filesystem::path writeBoxObj(const std::filesystem::path& file, double sx, double sy, double sz);
void writeText(const std::filesystem::path& path, const std::string& text);

}  // namespace hocap::test
