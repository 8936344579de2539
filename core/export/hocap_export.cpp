#include "concurrency/parallel_for.h"
#include "export/hocap_export.h"

#include <stdexcept>

#include "export/export_files.h"
#include "io/annotation_files.h"
#include "io/calibration.h"
#include "io/format_error.h"
#include "io/sequence_meta.h"
#include "io/layout_paths.h"

namespace hocap::exporting {
namespace {

namespace fs = std::filesystem;

fs::path canonicalOr(const fs::path& p) {
  std::error_code ec;
  auto c = fs::weakly_canonical(p, ec);
  return ec ? fs::absolute(p) : c;
}

}  // namespace

ExportSummary exportHocap(const ExportInput& in, const fs::path& out, const ExportProgress& progress, const HocapExportOptions& options) {
  const auto& seq = *in.sequence;
  ExportSummary sum;
  sum.format = "hocap";
  sum.out = out;
  const std::string subject = seq.folder.parent_path().filename().string();
  const fs::path dst = out / subject / seq.folder.filename();
  if (canonicalOr(dst) == canonicalOr(seq.folder))
    throw std::invalid_argument(out.string() + ": is the sequence's own dataset root; the copy would replace the sequence itself");
  const int N = seq.numFrames();
  const long K = static_cast<long>(seq.objects.size());

  // Root poses: checked as the toolkit reads them, then copied byte for byte.
  const std::string runLabels = "run `hocap run " + seq.folder.string() + " --stages labels` first";
  for (const char* name : {io::paths::kPosesO, io::paths::kPosesM}) {
    const auto p = seq.folder / name;
    if (!fs::exists(p)) throw io::FormatError(p, "file is missing: " + runLabels);
  }
  (void)io::readPosesO(seq.folder / io::paths::kPosesO, K, N);
  (void)io::readPosesM(seq.folder / io::paths::kPosesM, N);
  copyFileAtomic(seq.folder / io::paths::kPosesO, dst / io::paths::kPosesO);
  copyFileAtomic(seq.folder / io::paths::kPosesM, dst / io::paths::kPosesM);
  sum.files += 2;
  if (fs::exists(seq.folder / io::paths::kPosesPv)) {
    (void)io::readPosesPv(seq.folder / io::paths::kPosesPv, N);
    copyFileAtomic(seq.folder / io::paths::kPosesPv, dst / io::paths::kPosesPv);
    ++sum.files;
  } else if (seq.hololens) {
    sum.warnings.push_back((seq.folder / io::paths::kPosesPv).string() + ": missing (run the hololens and labels stages); not exported");
  }

  // Meta and calibration in v2.
  io::SequenceMeta meta = seq.meta;
  const auto calib = seq.calibrationDir();
  const auto outCalib = out / io::paths::kCalibration;
  if (seq.layout == io::Layout::V2) {
    copyFileAtomic(seq.folder / "meta.yaml", dst / "meta.yaml");
    copyFileAtomic(calib / "extrinsics" / meta.extrinsics, outCalib / "extrinsics" / meta.extrinsics);
    for (const auto& cam : seq.realsense) copyFileAtomic(calib / "intrinsics" / (cam.serial + ".yaml"), outCalib / "intrinsics" / (cam.serial + ".yaml"));
    if (seq.hololens) copyFileAtomic(calib / "intrinsics" / (seq.hololens->serial + ".yaml"), outCalib / "intrinsics" / (seq.hololens->serial + ".yaml"));
    const auto mano = io::manoShapePath(seq);
    if (fs::exists(mano)) {
      copyFileAtomic(mano, outCalib / "mano" / mano.filename());
      ++sum.files;
    } else sum.warnings.push_back(mano.string() + ": MANO shape missing, not exported");
  } else {
    const auto extrinsics = io::readExtrinsicsJson(calib / "extrinsics" / meta.extrinsics / "extrinsics.json");
    meta.extrinsics = meta.extrinsics + ".yaml";
    io::writeExtrinsicsYaml(outCalib / "extrinsics" / meta.extrinsics, extrinsics);
    const auto v1Intrinsics = [&](const std::string& serial, int w, int h) {
      auto intr = io::readIntrinsicsJson(calib / "intrinsics" / (serial + "_" + std::to_string(w) + "x" + std::to_string(h) + ".json"));
      intr.serial = serial;
      io::writeIntrinsicsYaml(outCalib / "intrinsics" / (serial + ".yaml"), intr);
    };
    for (const auto& cam : seq.realsense) v1Intrinsics(cam.serial, meta.rs_width, meta.rs_height);
    if (seq.hololens) v1Intrinsics(seq.hololens->serial, meta.pv_width, meta.pv_height);
    if (meta.subject_id.rfind("subject_", 0) != 0) meta.subject_id = subject;
    if (seq.betas.size() == 10) {
      io::writeManoBetasYaml(outCalib / "mano" / (meta.subject_id + ".yaml"), seq.betas);
      ++sum.files;
    } else sum.warnings.push_back(io::manoShapePath(seq).string() + ": MANO shape unreadable, not exported");
    io::writeMetaYaml(dst / "meta.yaml", meta);
  }
  sum.files += 2 + static_cast<int>(seq.realsense.size()) + (seq.hololens ? 1 : 0);  // meta, extrinsics, intrinsics

  // The objects' models, whole folders.
  for (const auto& o : seq.objects) {
    const auto dir = seq.modelsDir() / o.id;
    if (!fs::is_directory(dir)) throw io::FormatError(dir, "model folder of object " + o.id + " is missing");
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file()) {
        copyFileAtomic(e.path(), out / "models" / o.id / fs::relative(e.path(), dir));
        ++sum.files;
      }
  }

  // The label files, each read as the toolkit would before it is copied.
  SharedProgress labels(progress, static_cast<int>(in.images.size()));
  concurrency::parallelFor(static_cast<int>(in.images.size()), options.threads, [&](std::size_t i) {
    const auto& im = in.images[i];
    const auto& cam = in.camera(im);
    (void)io::readLabelFrame(im.label, cam.height, cam.width);
    copyFileAtomic(im.label, dst / cam.serial / im.label.filename());
    labels.step("hocap labels");
  });
  sum.files += static_cast<int>(in.images.size());
  sum.images = static_cast<int>(in.images.size());

  if (options.images) {
    std::vector<std::pair<fs::path, fs::path>> copies;
    std::vector<const io::Camera*> cams;
    for (const auto& c : seq.realsense) cams.push_back(&c);
    if (seq.hololens) cams.push_back(&*seq.hololens);
    for (const auto* c : cams)
      for (int f = 0; f < N; ++f)
        for (const auto& p : {seq.colorPath(c->serial, f), seq.depthPath(c->serial, f)})
          if (fs::exists(p)) copies.emplace_back(p, dst / c->serial / p.filename());
    SharedProgress images(progress, static_cast<int>(copies.size()));
    concurrency::parallelFor(static_cast<int>(copies.size()), options.threads, [&](std::size_t i) {
      copyFileAtomic(copies[i].first, copies[i].second);
      images.step("hocap images");
    });
    sum.files += static_cast<int>(copies.size());
    sum.detail = std::to_string(copies.size()) + " images copied";
  } else {
    sum.detail = "images left in " + seq.folder.string();
  }
  sum.instances = 0;
  return sum;
}

}  // namespace hocap::exporting
