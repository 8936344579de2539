#pragma once
// Bakes an object mesh into a signed distance field once, and caches it on disk by content.
// Distances are exact (point to triangle through a BVH) within `band` of the surface and
// trilinearly upsampled from a 4x coarser exact grid farther away (exact there too in cells
// where that misses the field's creases by over half a voxel); signs come from
// angle-weighted pseudo-normals (Baerentzen and Aanaes 2005), which also give sensible signs
// on meshes with small holes; meshes open over a large part are baked unsigned (BakeOptions).
#include <filesystem>
#include <string>

#include "io/mesh_io.h"
#include "sdf/sdf_grid.h"

namespace hocap::sdf {

struct BakeOptions {
  double voxel = 0.002;   // fine node spacing, metres
  double margin = 0.02;   // grid reaches this far beyond the mesh's bounding box
  double band = 0.01;     // nodes that may lie within this distance of the surface are exact
  int threads = 2;        // worker threads; the result does not depend on it
  // Signed (negative inside) or unsigned. Auto: signed unless more than `open_limit` of the
  // edges are open. A sign guessed across large holes flips from +d to -d between nodes, and
  // the trilinear field then has a zero where there is no surface, with a slope of 2d per
  // voxel: scan points near it hold the tracker there (seen on opencv-doc's parasaurolophus,
  // 28% open edges, where the signed field left the pose 5 deg off and the unsigned one
  // converged).
  enum class Sign { Auto, Signed, Unsigned };
  Sign sign = Sign::Auto;
  double open_limit = 0.02;
};

// Whether bakeSdf with these options gives a signed field for this mesh.
bool bakesSigned(const io::TriangleMesh& mesh, const BakeOptions& options);

// Throws io::FormatError for a mesh without vertices or usable faces or with face indices out
// of range, std::invalid_argument for non-positive voxel or a grid too large to hold.
SdfGrid bakeSdf(const io::TriangleMesh& mesh, const BakeOptions& options = {});

// 64-bit FNV-1a over the vertex and face arrays (with their counts), as 16 hex digits.
std::string meshContentHash(const io::TriangleMesh& mesh);

// The grid from `cacheDir` when a valid file for this mesh and these options is there, else
// baked and written there atomically. A file that fails any check (size, header, key,
// checksum) is rebaked and replaced; a cache that cannot be written only costs a later rebake.
SdfGrid loadOrBakeSdf(const io::TriangleMesh& mesh, const BakeOptions& options,
                      const std::filesystem::path& cacheDir);
// The file loadOrBakeSdf uses, for tools and tests.
std::filesystem::path sdfCachePath(const io::TriangleMesh& mesh, const BakeOptions& options,
                                   const std::filesystem::path& cacheDir);

}  // namespace hocap::sdf
