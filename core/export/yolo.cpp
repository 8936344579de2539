#include "concurrency/parallel_for.h"
#include "export/yolo.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "export/export_files.h"
#include "export/mask_stats.h"
#include "io/annotation_files.h"
#include "io/atomic_write.h"

namespace hocap::exporting {

namespace fs = std::filesystem;

ExportSummary exportYolo(const ExportInput& in, const fs::path& out, const ExportProgress& progress, int threads) {
  const auto& seq = *in.sequence;
  ExportSummary sum;
  sum.format = "yolo";
  sum.out = out;
  const int K = static_cast<int>(std::min<std::size_t>(seq.objects.size(), 4));  // seg_mask tells objects 1..4 apart
  if (seq.objects.size() > 4) sum.warnings.push_back("more than 4 objects: only objects 1..4 have seg_mask pixels, the others are not classes");
  requireColorImages(in);
  std::vector<std::string> names;
  for (int k = 0; k < K; ++k) names.push_back(in.class_names[static_cast<std::size_t>(k)]);
  names.push_back("right_hand");
  names.push_back("left_hand");
  // class of a seg_mask value: objects 1..K -> 0..K-1, 5 right -> K, 6 left -> K+1.
  const auto classOf = [K](int value) { return value <= K ? value - 1 : K + (value - 5); };
  std::vector<int> values;
  for (int v = 1; v <= K; ++v) values.push_back(v);
  values.push_back(5);
  values.push_back(6);

  // Per image, in parallel: each writes only its own files; the counts are summed after.
  struct ImageResult {
    int instances = -1;  // -1: left out
    fs::path missingColor;
  };
  auto results = forEachImage<ImageResult>(in, threads, progress, [&](const LabelledImage& im, const io::Camera& cam, ImageResult& r,
                                                                             SharedProgress& shared) {
    shared.step("yolo");
    if (!fs::exists(im.color)) {
      r.missingColor = im.color;
      return;
    }
    const auto label = io::readLabelFrame(im.label, cam.height, cam.width);
    const std::string stem = cam.serial + "_" + io::frameId(im.frame);
    copyFileAtomic(im.color, out / "images" / (stem + ".jpg"));
    const auto stats = labelStats(label.seg_mask);
    std::string text;
    int n = 0;
    for (int v : values) {
      const MaskStats& s = stats[static_cast<std::size_t>(v)];
      if (s.empty()) continue;
      // Pixel i covers [i, i + 1): the box's edges are min and max + 1.
      const double W = cam.width, H = cam.height;
      const double x0 = s.min_x, x1 = s.max_x + 1.0, y0 = s.min_y, y1 = s.max_y + 1.0;
      char line[128];
      std::snprintf(line, sizeof line, "%d %.6f %.6f %.6f %.6f\n", classOf(v), (x0 + x1) / (2 * W), (y0 + y1) / (2 * H), (x1 - x0) / W, (y1 - y0) / H);
      text += line;
      ++n;
    }
    io::writeFileAtomic(out / "labels" / (stem + ".txt"), text);
    r.instances = n;
  });
  std::vector<fs::path> missingColor;
  for (const auto& r : results) {
    if (!r.missingColor.empty()) missingColor.push_back(r.missingColor);
    if (r.instances < 0) continue;
    sum.instances += r.instances;
    sum.files += 2;
    ++sum.images;
  }
  if (!missingColor.empty()) sum.warnings.push_back(countedWarning(missingColor, "colour images missing, left out"));

  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "path" << YAML::Value << fs::absolute(out).string();
  y << YAML::Key << "train" << YAML::Value << "images";
  y << YAML::Key << "val" << YAML::Value << "images";
  y << YAML::Key << "nc" << YAML::Value << static_cast<int>(names.size());
  y << YAML::Key << "names" << YAML::Value << YAML::BeginMap;
  for (std::size_t i = 0; i < names.size(); ++i) y << YAML::Key << static_cast<int>(i) << YAML::Value << YAML::DoubleQuoted << names[i];
  y << YAML::EndMap << YAML::EndMap;
  io::writeFileAtomic(out / "data.yaml", "# YOLO export of the HO-Cap sequence " + seq.folder.string() + "\n" + std::string(y.c_str()) + "\n");
  ++sum.files;
  sum.detail = std::to_string(names.size()) + " classes";
  return sum;
}

}  // namespace hocap::exporting
