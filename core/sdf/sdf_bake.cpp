#include "sdf/sdf_bake.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "concurrency/parallel_for.h"
#include "sdf/mesh_distance.h"

namespace hocap::sdf {
namespace {

constexpr int kCoarse = 4;                         // coarse spacing in fine voxels
constexpr std::size_t kMaxNodes = std::size_t{1} << 27;  // 512 MB of floats

// Each slice is computed alone (its own search hints), so which thread takes it never changes
// the result.
void forEachSlice(int n, int threads, const std::function<void(int)>& work) { concurrency::parallelFor(n, threads, work); }

void checkOptions(const BakeOptions& o) {
  if (!(o.voxel > 0) || !std::isfinite(o.voxel)) throw std::invalid_argument("SDF voxel must be positive");
  if (!(o.margin >= 0) || !std::isfinite(o.margin)) throw std::invalid_argument("SDF margin must be >= 0");
  if (std::isnan(o.band)) throw std::invalid_argument("SDF band must be a number");
}

}  // namespace

bool bakesSigned(const io::TriangleMesh& mesh, const BakeOptions& options) {
  if (options.sign != BakeOptions::Sign::Auto) return options.sign == BakeOptions::Sign::Signed;
  return MeshDistance(mesh).openEdgeFraction() <= options.open_limit;
}

SdfGrid bakeSdf(const io::TriangleMesh& mesh, const BakeOptions& options) {
  checkOptions(options);
  const MeshDistance md(mesh);
  const bool signedField = options.sign == BakeOptions::Sign::Signed ||
                           (options.sign == BakeOptions::Sign::Auto && md.openEdgeFraction() <= options.open_limit);
  auto distance = [signedField](const MeshDistance::Result& r) { return signedField ? r.distance : std::abs(r.distance); };
  const double h = options.voxel;
  const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // The mesh box plus the margin, with whole voxels, centred on the mesh box.
  SdfGrid g;
  g.voxel = h;
  g.is_signed = signedField;
  const Eigen::Vector3d centre = 0.5 * (md.boxMin() + md.boxMax());
  const Eigen::Vector3d extent = md.boxMax() - md.boxMin() + Eigen::Vector3d::Constant(2 * options.margin);
  double nodes = 1;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::max(1.0, std::ceil(extent[a] / h - 1e-9));
    nodes *= cells + 1;
    if (nodes > static_cast<double>(kMaxNodes))
      throw std::invalid_argument("SDF grid too large (voxel " + std::to_string(h) + " m for a box of " +
                                  std::to_string(extent.maxCoeff()) + " m)");
    g.dims[a] = static_cast<int>(cells) + 1;
  }
  g.origin = centre - 0.5 * h * (g.dims.cast<double>() - Eigen::Vector3d::Ones());
  g.values.assign(static_cast<std::size_t>(nodes), 0.0f);

  // Exact distances on the coarse grid: node k is fine node kCoarse * k (the last ones may lie
  // beyond the fine grid, so that every fine node falls in a coarse cell).
  Eigen::Vector3i cd;
  for (int a = 0; a < 3; ++a) cd[a] = (g.dims[a] - 1 + kCoarse - 1) / kCoarse + 1;
  std::vector<double> coarse(static_cast<std::size_t>(cd.x()) * static_cast<std::size_t>(cd.y()) *
                             static_cast<std::size_t>(cd.z()));
  auto cidx = [&](int x, int y, int z) {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(cd.x()) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(cd.y()) * static_cast<std::size_t>(z));
  };
  forEachSlice(cd.z(), threads, [&](int z) {
    int hint = -1;
    for (int y = 0; y < cd.y(); ++y)
      for (int x = 0; x < cd.x(); ++x) {
        const auto r = md.query(g.nodePosition(kCoarse * x, kCoarse * y, kCoarse * z), hint);
        hint = r.triangle;
        coarse[cidx(x, y, z)] = distance(r);
      }
  });

  // Coarse cells whose trilinear guess misses the exact value at the cell centre (a fine
  // node, kCoarse being even) by more than half a voxel are computed exactly throughout: the
  // creases of the field (medial surfaces, the cone at a sphere's centre) are not smooth.
  const Eigen::Vector3i cells = cd - Eigen::Vector3i::Ones();
  std::vector<char> refine(static_cast<std::size_t>(cells.prod()), 0);
  forEachSlice(cells.z(), threads, [&](int z) {
    int hint = -1;
    for (int y = 0; y < cells.y(); ++y)
      for (int x = 0; x < cells.x(); ++x) {
        double mean = 0;
        for (int k = 0; k < 8; ++k) mean += coarse[cidx(x + (k & 1), y + (k >> 1 & 1), z + (k >> 2))] / 8;
        const int half = kCoarse / 2;
        const auto r = md.query(g.nodePosition(kCoarse * x + half, kCoarse * y + half, kCoarse * z + half), hint);
        hint = r.triangle;
        refine[static_cast<std::size_t>(x + cells.x() * (y + cells.y() * z))] = std::abs(distance(r) - mean) > 0.5 * h;
      }
  });

  // Fine nodes: trilinear from the coarse cell, unless the distance may be under `band`.
  // |d| is 1-Lipschitz, so |d(p)| >= |d(corner)| - |p - corner| for every corner of the cell.
  forEachSlice(g.dims.z(), threads, [&](int z) {
    int hint = -1;
    const int cz = std::min(z / kCoarse, cd.z() - 2);
    const double fz = (z - kCoarse * cz) / double(kCoarse);
    for (int y = 0; y < g.dims.y(); ++y) {
      const int cy = std::min(y / kCoarse, cd.y() - 2);
      const double fy = (y - kCoarse * cy) / double(kCoarse);
      for (int x = 0; x < g.dims.x(); ++x) {
        const int cx = std::min(x / kCoarse, cd.x() - 2);
        const double fx = (x - kCoarse * cx) / double(kCoarse);
        float& out = g.values[g.index(x, y, z)];
        if (x % kCoarse == 0 && y % kCoarse == 0 && z % kCoarse == 0) {
          out = static_cast<float>(coarse[cidx(x / kCoarse, y / kCoarse, z / kCoarse)]);
          continue;
        }
        double value = 0, lowerBound = -1;
        for (int dz = 0; dz < 2; ++dz)
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const double c = coarse[cidx(cx + dx, cy + dy, cz + dz)];
              value += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) * c;
              const double ex = fx - dx, ey = fy - dy, ez = fz - dz;
              const double away = kCoarse * h * std::sqrt(ex * ex + ey * ey + ez * ez);
              lowerBound = std::max(lowerBound, std::abs(c) - away);
            }
        if (lowerBound < options.band || refine[static_cast<std::size_t>(cx + cells.x() * (cy + cells.y() * cz))]) {
          const auto r = md.query(g.nodePosition(x, y, z), hint);
          hint = r.triangle;
          value = distance(r);
        }
        out = static_cast<float>(value);
      }
    }
  });
  return g;
}

}  // namespace hocap::sdf
