#include "io/sequence.h"

#include <cctype>
#include <cstdio>

#include "io/calibration.h"
#include "io/format_error.h"
#include "io/object_list.h"

namespace hocap::io {
namespace {

void note(Problems& problems, const FormatError& e) { problems.push_back({e.file().string(), e.detail()}); }

std::filesystem::path intrinsicsPath(const Sequence& s, const std::string& serial, int w, int h) {
  const auto dir = s.calibrationDir() / "intrinsics";
  if (s.layout == Layout::V2) return dir / (serial + ".yaml");
  return dir / (serial + "_" + std::to_string(w) + "x" + std::to_string(h) + ".json");
}

std::optional<CameraIntrinsics> readIntrinsics(const Sequence& s, const std::string& serial, int w, int h, Problems& problems) {
  const auto path = intrinsicsPath(s, serial, w, h);
  try {
    if (!std::filesystem::exists(path)) {
      problems.push_back({path.string(), "intrinsics file is missing for camera " + serial + " listed in meta"});
      return std::nullopt;
    }
    return s.layout == Layout::V2 ? readIntrinsicsYaml(path) : readIntrinsicsJson(path);
  } catch (const FormatError& e) {
    note(problems, e);
    return std::nullopt;
  }
}

std::filesystem::path extrinsicsPath(const Sequence& s) {
  const auto dir = s.calibrationDir() / "extrinsics";
  if (s.layout == Layout::V2) return dir / s.meta.extrinsics;
  return dir / s.meta.extrinsics / "extrinsics.json";
}

std::filesystem::path manoPath(const Sequence& s) {
  const auto dir = s.calibrationDir() / "mano";
  std::string subject = s.meta.subject_id;
  if (subject.empty()) subject = s.folder.parent_path().filename().string();  // subject_N/<date>
  if (s.layout == Layout::V2) {
    if (subject.rfind("subject_", 0) != 0 && !subject.empty() && std::isdigit(static_cast<unsigned char>(subject[0])))
      subject = "subject_" + subject;
    return dir / (subject + ".yaml");
  }
  return dir / subject / "mano.json";
}

}  // namespace

std::string frameId(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

std::filesystem::path Sequence::colorPath(const std::string& serial, int frame) const {
  return cameraDir(serial) / ("color_" + frameId(frame) + ".jpg");
}
std::filesystem::path Sequence::depthPath(const std::string& serial, int frame) const {
  return cameraDir(serial) / ("depth_" + frameId(frame) + ".png");
}
std::filesystem::path Sequence::labelPath(const std::string& serial, int frame) const {
  return cameraDir(serial) / ("label_" + frameId(frame) + ".npz");
}

const Camera* Sequence::camera(const std::string& serial) const {
  for (const auto& c : realsense)
    if (c.serial == serial) return &c;
  if (hololens && hololens->serial == serial) return &*hololens;
  return nullptr;
}

SequenceLoad loadSequence(const std::filesystem::path& folderIn) {
  SequenceLoad result;
  auto& problems = result.problems;
  std::error_code ec;
  const auto folder = std::filesystem::weakly_canonical(folderIn, ec);
  if (!std::filesystem::is_directory(folder)) {
    problems.push_back({folderIn.string(), "sequence folder does not exist"});
    return result;
  }
  Sequence s;
  s.folder = folder;
  s.dataset_root = folder.parent_path().parent_path();
  try {
    if (std::filesystem::exists(folder / "meta.yaml")) {
      s.layout = Layout::V2;
      s.meta = readMetaYaml(folder / "meta.yaml");
    } else if (std::filesystem::exists(folder / "meta.json")) {
      s.layout = Layout::V1;
      s.meta = readMetaJson(folder / "meta.json");
    } else {
      problems.push_back({(folder / "meta.yaml").string(), "file is missing (neither meta.yaml nor meta.json found)"});
      return result;
    }
  } catch (const FormatError& e) {
    note(problems, e);
    return result;
  }

  std::optional<Extrinsics> extrinsics;
  try {
    extrinsics = s.layout == Layout::V2 ? readExtrinsicsYaml(extrinsicsPath(s), &problems)
                                        : readExtrinsicsJson(extrinsicsPath(s), &problems);
  } catch (const FormatError& e) {
    note(problems, e);
  }

  for (const auto& serial : s.meta.rs_serials) {
    const auto intr = readIntrinsics(s, serial, s.meta.rs_width, s.meta.rs_height, problems);
    if (!intr) continue;
    Camera cam;
    cam.serial = serial;
    cam.kind = CameraKind::RealSense;
    cam.width = intr->color.width;
    cam.height = intr->color.height;
    cam.K = intr->color.K();
    cam.distortion = intr->color.coeffs;
    if (cam.width != s.meta.rs_width || cam.height != s.meta.rs_height)
      problems.push_back({intrinsicsPath(s, serial, s.meta.rs_width, s.meta.rs_height).string(),
                          "colour size " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                              " differs from meta's " + std::to_string(s.meta.rs_width) + "x" + std::to_string(s.meta.rs_height)});
    if (extrinsics) {
      cam.world_from_cam = extrinsics->worldFromCam(serial);
      if (!cam.world_from_cam && !extrinsics->find(serial))
        problems.push_back({extrinsicsPath(s).string(), "no extrinsics for camera " + serial + " listed in meta"});
    }
    if (!std::filesystem::is_directory(s.cameraDir(serial)))
      problems.push_back({s.cameraDir(serial).string(), "image folder of camera " + serial + " is missing"});
    s.realsense.push_back(std::move(cam));
  }

  if (!s.meta.hl_serial.empty()) {
    if (const auto intr = readIntrinsics(s, s.meta.hl_serial, s.meta.pv_width, s.meta.pv_height, problems)) {
      Camera cam;
      cam.serial = s.meta.hl_serial;
      cam.kind = CameraKind::HoloLens;
      cam.width = s.meta.pv_width > 0 ? s.meta.pv_width : intr->color.width;
      cam.height = s.meta.pv_height > 0 ? s.meta.pv_height : intr->color.height;
      cam.K = intr->color.K();
      cam.distortion = intr->color.coeffs;
      s.hololens = std::move(cam);
    }
  }

  for (const auto& id : s.meta.object_ids) {
    SequenceObject o;
    o.id = id;
    o.name = hocapObjectName(id).value_or("");
    o.textured_mesh = s.modelsDir() / id / "textured_mesh.obj";
    o.cleaned_mesh = s.modelsDir() / id / "cleaned_mesh_10000.obj";
    if (!std::filesystem::exists(o.cleaned_mesh))
      problems.push_back({o.cleaned_mesh.string(), "mesh of object " + id + " is missing"});
    s.objects.push_back(std::move(o));
  }

  try {
    const auto path = manoPath(s);
    s.betas = s.layout == Layout::V2 ? readManoBetasYaml(path) : readManoBetasJson(path);
  } catch (const FormatError& e) {
    note(problems, e);
  }

  result.sequence = std::move(s);
  return result;
}

std::filesystem::path manoShapePath(const Sequence& seq) { return manoPath(seq); }

}  // namespace hocap::io
