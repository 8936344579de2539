#pragma once
// The objects of the synthetic world: real scanned meshes that Debian packages ship (the
// Stanford bunny and the parasaurolophus of opencv-doc, the armadillo and the Chinese dragon of
// libcgal-demo) and procedural ones (a box, a cylinder), scaled to hand-held sizes, resting on
// the table in their object frame (origin at the bounding-box centre, z up), with a texture.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "io/mesh_io.h"

namespace hocap::synth {

struct SynthObject {
  std::string id;          // S01_1 ... : a group outside HO-Cap's G01..G22
  std::string name;        // bunny, box, ...
  io::TriangleMesh mesh;   // metres, object frame; at most 10,000 vertices
  cv::Mat texture;         // CV_8UC3 BGR, mapped through mesh.uvs
  double half_height = 0;  // resting on the table, the centre sits this far above it
};

// Every kind this machine can make, in catalog order (real meshes only where the package is installed).
std::vector<std::string> availableObjectKinds();
// Throws FormatError naming the package file when a real mesh is missing or unreadable.
SynthObject makeSynthObject(const std::string& kind, int index);

}  // namespace hocap::synth
