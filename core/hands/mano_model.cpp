#include "hands/mano_model.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "hands/mano_forward.h"
#include "io/format_error.h"
#include "io/pickle.h"

namespace hocap::hands {
namespace {

// HO-Cap closes MANO's open wrist with these 14 faces (right hand winding).
constexpr int kWristFaces[14][3] = {
    {92, 38, 234},   {234, 38, 239},  {38, 122, 239},  {239, 122, 279}, {122, 118, 279},
    {279, 118, 215}, {118, 117, 215}, {215, 117, 214}, {117, 119, 214}, {214, 119, 121},
    {119, 120, 121}, {121, 120, 78},  {120, 108, 78},  {78, 108, 79}};

constexpr const char* kKeys =
    "v_template, shapedirs, posedirs, J_regressor, weights, f, kintree_table, hands_components, hands_mean";

std::string shapeText(const std::vector<std::size_t>& shape) {
  io::NpyArray a;
  a.shape = shape;
  return a.shapeString();
}

class ManoReader {
 public:
  ManoReader(const io::Pickle& p, const std::filesystem::path& path) : root_(p.root()), path_(path) {
    if (root_.kind != io::PickleValue::Kind::Dict)
      fail("is not a MANO model file: the pickle holds " + root_.describe() + ", expected a dict with " + kKeys);
  }

  [[noreturn]] void fail(const std::string& what) const { throw io::FormatError(path_, what); }

  const io::PickleValue& get(const std::string& key) const {
    const io::PickleValue* v = root_.find(key);
    if (!v) fail("has no '" + key + "': not a MANO model file (a MANO pickle holds " + std::string(kKeys) + ")");
    return *v;
  }

  void checkShape(const std::string& key, const std::vector<std::size_t>& shape, const std::vector<std::size_t>& expected) const {
    if (shape != expected)
      fail("'" + key + "' has shape " + shapeText(shape) + ", expected " + shapeText(expected) + " as in MANO's model files");
  }

  // Values of a (possibly chumpy-wrapped) array of the expected shape, in C order.
  std::vector<double> array(const std::string& key, const std::vector<std::size_t>& expected) const {
    const io::NpyArray& a = io::pickleArray(get(key), path_, key);
    checkShape(key, a.shape, expected);
    try {
      return a.asDoubles();
    } catch (const std::invalid_argument&) {
      fail("'" + key + "' has dtype " + a.dtypeString() + ", expected numbers");
    }
  }

  // 'bs_type' and 'bs_style' are optional, but if present must be what the forward pass does.
  void expectText(const std::string& key, const std::string& expected) const {
    const io::PickleValue* v = root_.find(key);
    if (!v) return;
    if (!v->isText() || v->text() != expected)
      fail("'" + key + "' is " + (v->isText() ? "'" + v->text() + "'" : v->describe()) + ", but HO-Cap's MANO uses '" + expected + "'");
  }

  const std::filesystem::path& path() const { return path_; }

 private:
  const io::PickleValue& root_;
  const std::filesystem::path& path_;
};

Eigen::MatrixXd rowMajor(const std::vector<double>& v, Eigen::Index rows, Eigen::Index cols) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), rows, cols);
}

}  // namespace

std::string sideName(HandSide side) { return side == HandSide::Right ? "right" : "left"; }

std::array<int, 5> manoFingertipVertices(HandSide side) {
  if (side == HandSide::Right) return {745, 319, 444, 556, 673};
  return {745, 319, 445, 556, 673};
}

ManoModel loadManoModel(const std::filesystem::path& path, HandSide side) {
  const io::Pickle pickle = io::readPickle(path);
  const ManoReader r(pickle, path);
  constexpr std::size_t V = kManoVertices, J = kManoJoints;

  ManoModel m;
  m.side = side;
  m.source = path;
  r.expectText("bs_type", "lrotmin");
  r.expectText("bs_style", "lbs");

  const auto vt = r.array("v_template", {V, 3});
  m.vTemplate = Eigen::Map<const RowMatrixX3<double>>(vt.data(), kManoVertices, 3);
  // shapedirs[v, axis, b] in C order is row 3*v + axis, column b.
  m.shapeDirs = rowMajor(r.array("shapedirs", {V, 3, kManoShapes}), 3 * kManoVertices, kManoShapes);
  m.poseDirs = rowMajor(r.array("posedirs", {V, 3, kManoPoseBlends}), 3 * kManoVertices, kManoPoseBlends);
  m.weights = rowMajor(r.array("weights", {V, J}), kManoVertices, kManoJoints);

  // The shape is checked before the matrix is made dense: its size comes from the file.
  const io::NpyArray jr = io::pickleDenseMatrix(r.get("J_regressor"), path, "J_regressor", {J, V});
  m.jRegressor = rowMajor(jr.values<double>(), kManoJoints, kManoVertices);

  const auto f = r.array("f", {kManoFaces, 3});
  m.faces.resize(kManoClosedFaces, 3);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double x = f[i];
    if (!(x >= 0 && x < kManoVertices) || x != std::floor(x))
      r.fail("'f' has vertex index " + std::to_string(x) + ", outside 0.." + std::to_string(kManoVertices - 1));
    m.faces(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = static_cast<int>(x);
  }
  for (int i = 0; i < 14; ++i) {
    const auto& t = kWristFaces[i];
    // The left hand is the mirror image, so the same triangles wind the other way.
    if (side == HandSide::Right) m.faces.row(kManoFaces + i) << t[0], t[1], t[2];
    else m.faces.row(kManoFaces + i) << t[0], t[2], t[1];
  }

  // kintree_table: row 0 = parent ids (the root's is 2^32 - 1), row 1 = joint ids.
  const auto kt = r.array("kintree_table", {2, J});
  std::array<int, J> column{};
  column.fill(-1);
  for (std::size_t i = 0; i < J; ++i) {
    const double id = kt[J + i];
    if (!(id >= 0 && id < J) || column[static_cast<std::size_t>(id)] >= 0)
      r.fail("'kintree_table' row 1 must list the joint ids 0..15 once each");
    column[static_cast<std::size_t>(id)] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < J; ++i) {
    const double pid = kt[i];
    if (i == 0) {
      if (pid >= 0 && pid < J) r.fail("'kintree_table' gives the wrist (column 0) a parent");
      m.parents[0] = -1;
      continue;
    }
    const int p = pid >= 0 && pid < J ? column[static_cast<std::size_t>(pid)] : -1;
    // The forward pass walks the joints in order, so a parent must come before its child.
    if (p < 0 || static_cast<std::size_t>(p) >= i)
      r.fail("'kintree_table' column " + std::to_string(i) + " has parent " + std::to_string(pid) +
             ", expected an earlier joint of the 16");
    m.parents[i] = p;
  }

  m.handsComponents = rowMajor(r.array("hands_components", {kManoPcaComponents, kManoPcaComponents}),
                               kManoPcaComponents, kManoPcaComponents);
  const auto mean = r.array("hands_mean", {kManoPcaComponents});
  m.handsMean = Eigen::Map<const Eigen::VectorXd>(mean.data(), kManoPcaComponents);
  return m;
}

ManoOutput forward(const ManoModel& model, const Eigen::Matrix<double, 51, 1>& pose51, const std::array<double, 10>& betas) {
  return manoForward<double>(model, pose51.data(), betas.data());
}

}  // namespace hocap::hands
