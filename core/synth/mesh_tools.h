#pragma once
// Mesh preparation for the synthetic world: normals, UVs, simplification, procedural shapes.
#include <Eigen/Geometry>

#include "io/mesh_io.h"

namespace hocap::synth {

// Area-weighted vertex normals.
void computeNormals(io::TriangleMesh& mesh);
// Spherical texture coordinates about the mesh's bounding-box centre.
void sphericalUvs(io::TriangleMesh& mesh);
// Vertex clustering until at most `maxVertices` remain (HO-Cap's cleaned_mesh_10000).
io::TriangleMesh simplify(const io::TriangleMesh& mesh, std::size_t maxVertices);
// Applies `t` to vertices (and rotates normals).
void transform(io::TriangleMesh& mesh, const Eigen::Affine3d& t);
Eigen::AlignedBox3d bounds(const io::TriangleMesh& mesh);

// A box of the given size centred at the origin, each face a grid of `n` x `n` quads.
io::TriangleMesh makeBox(const Eigen::Vector3d& size, int n = 10);
// A closed cylinder along z centred at the origin.
io::TriangleMesh makeCylinder(double radius, double height, int segments = 48, int rings = 12);

}  // namespace hocap::synth
