#pragma once
// meta.yaml (v2) and meta.json (v1): what a recording holds, before any file is resolved.
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::io {

struct SequenceMeta {
  int num_frames = 0;
  std::vector<std::string> object_ids;  // up to 4, e.g. G01_1
  std::vector<std::string> mano_sides;  // "right" and/or "left"
  std::string task_id;
  std::string subject_id;               // "subject_1"; names calibration/mano/<subject_id>.yaml
  std::vector<std::string> rs_serials;
  int rs_width = 640;
  int rs_height = 480;
  std::string hl_serial;                // empty: no HoloLens
  int pv_width = 0;
  int pv_height = 0;
  std::string extrinsics;               // v2: "extrinsics_20231014.yaml"; v1: the folder name
  double fps = 30.0;                    // HO-Cap stores none (its issue #22); 30 is the capture rate
};

// Throws FormatError naming the file and the field.
SequenceMeta readMetaYaml(const std::filesystem::path& path);
SequenceMeta readMetaJson(const std::filesystem::path& path);
void writeMetaYaml(const std::filesystem::path& path, const SequenceMeta& meta);
// meta.yaml with only its object_ids changed, every other byte as it was (a recording's own
// file, read by HO-Cap's toolkit too: no re-emitted keys, no lost quoting). Flow ([a, b]) and
// block (- a) lists; checked by reading the result back. Atomic. Throws FormatError naming the
// file when it holds object_ids in another form.
void rewriteObjectIds(const std::filesystem::path& path, const std::vector<std::string>& ids);

}  // namespace hocap::io
