// `hocap info SEQ [--json]`: what a recording holds and every problem in it. The only strict
// command: it exits 2 when anything is wrong, so scripts can gate on it.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/sequence.h"
#include "io/sequence_check.h"
#include "io/layout_paths.h"

namespace hocap::cli {
namespace {

struct InfoOptions {
  std::string sequence;
  bool json = false;
  bool quick = false;
  bool deep = false;
};

nlohmann::json matrixJson(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

// The HoloLens moves: its centre is taken from the first annotated PV pose, when there is one.
nlohmann::json hololensCenter(const io::Sequence& seq) {
  for (const char* rel : {io::paths::kPosesPv, io::paths::kRefinedPvPoses, io::paths::kPvRawPoses}) {
    const auto path = seq.folder / rel;
    if (!std::filesystem::exists(path)) continue;
    try {
      const auto poses = io::readPosesPv(path, seq.numFrames());
      if (!poses.empty()) {
        const auto c = poses.front().translation();
        return {c.x(), c.y(), c.z()};
      }
    } catch (const io::FormatError&) {
      // the survey reports it
    }
  }
  return nullptr;
}

nlohmann::json cameraJson(const io::Sequence& seq, const io::Camera& cam) {
  nlohmann::json c{{"serial", cam.serial},
                   {"kind", cam.kind == io::CameraKind::RealSense ? "realsense" : "hololens"},
                   {"width", cam.width},
                   {"height", cam.height},
                   {"K", matrixJson(cam.K)}};
  if (cam.world_from_cam) {
    const auto t = cam.world_from_cam->translation();
    c["center"] = {t.x(), t.y(), t.z()};
  } else {
    c["center"] = cam.kind == io::CameraKind::HoloLens ? hololensCenter(seq) : nlohmann::json(nullptr);
  }
  return c;
}

nlohmann::json problemsJson(const io::Problems& problems) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : problems) {
    nlohmann::json j{{"file", p.file}, {"message", p.message}};
    if (p.frame >= 0) j["frame"] = p.frame;
    out.push_back(j);
  }
  return out;
}

void printText(const nlohmann::json& info) {
  std::cout << "sequence   " << info["sequence"].get<std::string>() << "\n";
  if (info.contains("num_frames")) {
    std::cout << "layout     " << info["layout"].get<std::string>() << "\n"
              << "frames     " << info["num_frames"] << "\n"
              << "mano sides " << info["mano_sides"].dump() << "\n"
              << "cameras    " << info["cameras"].size() << "\n";
    for (const auto& c : info["cameras"]) {
      std::cout << "  " << std::left << std::setw(16) << c["serial"].get<std::string>() << std::setw(10)
                << c["kind"].get<std::string>() << c["width"] << "x" << c["height"] << "  fx " << c["K"][0][0] << "  fy "
                << c["K"][1][1] << "  centre " << c["center"].dump() << "\n";
    }
    std::cout << "objects    " << info["objects"].size() << "\n";
    for (const auto& o : info["objects"]) std::cout << "  " << o["id"].get<std::string>() << "  " << o["name"].get<std::string>() << "\n";
    std::cout << "annotations\n";
    for (const auto& [file, shape] : info["annotations"].items()) std::cout << "  " << file << "  " << shape.dump() << "\n";
    for (const auto& [serial, count] : info["labels"].items()) std::cout << "  " << serial << "/label_*.npz  " << count << " files\n";
  }
  const auto& problems = info["problems"];
  if (problems.empty()) {
    std::cout << "no problems found\n";
    return;
  }
  std::cout << problems.size() << " problem" << (problems.size() == 1 ? "" : "s") << ":\n";
  for (const auto& p : problems) std::cout << "  " << p["file"].get<std::string>() << ": " << p["message"].get<std::string>() << "\n";
}

int runInfo(const InfoOptions& opt) {
  const auto depth = opt.deep ? io::CheckDepth::Decode : opt.quick ? io::CheckDepth::Quick : io::CheckDepth::Headers;
  io::SequenceLoad load = io::loadSequence(opt.sequence);
  nlohmann::json info{{"sequence", opt.sequence}};
  io::Problems problems = load.problems;
  if (load.sequence) {
    const io::Sequence& seq = *load.sequence;
    info["sequence"] = seq.folder.string();
    info["layout"] = seq.layout == io::Layout::V2 ? "v2" : "v1";
    info["num_frames"] = seq.numFrames();
    info["fps"] = seq.meta.fps;
    info["cameras"] = nlohmann::json::array();
    for (const auto& cam : seq.realsense) info["cameras"].push_back(cameraJson(seq, cam));
    if (seq.hololens) info["cameras"].push_back(cameraJson(seq, *seq.hololens));
    info["objects"] = nlohmann::json::array();
    for (const auto& o : seq.objects) info["objects"].push_back({{"id", o.id}, {"name", o.name}});
    info["mano_sides"] = seq.meta.mano_sides;
    info["subject_id"] = seq.meta.subject_id;
    info["betas"] = seq.betas;
    const auto frames = io::checkFrames(seq, depth);
    problems.insert(problems.end(), frames.begin(), frames.end());
    const auto survey = io::surveyAnnotations(seq, depth);
    info["annotations"] = nlohmann::json::object();
    for (const auto& [file, shape] : survey.shapes) info["annotations"][file] = shape;
    info["labels"] = survey.labelCounts;
    problems.insert(problems.end(), survey.problems.begin(), survey.problems.end());
  }
  info["problems"] = problemsJson(problems);
  if (opt.json) std::cout << info.dump(2) << "\n";
  else printText(info);
  if (opt.json)  // text mode already listed them on stdout
    for (const auto& p : problems) std::cerr << "problem: " << p.file << ": " << p.message << "\n";
  return problems.empty() ? 0 : 2;
}

}  // namespace

CommandRunner addInfoCommand(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand("info", "List what a sequence holds and every problem in it (exit 2 if any)");
  cmd->add_option("SEQ", opt->sequence, "sequence folder (<root>/subject_N/<date>)")->required();
  cmd->add_flag("--json", opt->json, "print one JSON document on stdout");
  cmd->add_flag("--quick", opt->quick, "check image headers of the first and last frame only");
  cmd->add_flag("--deep", opt->deep, "decode every image and read every label file");
  return [opt] { return runInfo(*opt); };
}

}  // namespace hocap::cli
