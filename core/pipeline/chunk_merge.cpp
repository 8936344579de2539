#include "pipeline/chunk_merge.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "io/format_error.h"
#include "io/npy.h"
#include "io/yaml_fields.h"
#include "pipeline/quality.h"
#include "pipeline/stage_outputs.h"
#include "io/layout_paths.h"
#include "io/safe_path.h"

namespace hocap::pipeline {
namespace fs = std::filesystem;

namespace {

std::vector<std::byte> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw io::FormatError(p, "cannot be read");
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(chars.size());
  if (!chars.empty()) std::memcpy(out.data(), chars.data(), chars.size());
  return out;
}

// Bounded (size, nesting, numbers) and every nlohmann error a FormatError naming the file.
nlohmann::json readJson(const fs::path& p) { return io::loadJsonFile(p); }

// The axis that counts frames. Every per-frame array of the layout has it second when it has
// three or more axes ((objects|sides, N, ...), even when there are as many objects as frames),
// first when it has two (poses_pv (N, 7)); -1: not a per-frame array.
int frameAxis(const std::vector<std::size_t>& shape, int numFrames) {
  const auto n = static_cast<std::size_t>(numFrames);
  if (shape.size() >= 3) return shape[1] == n ? 1 : -1;
  if (shape.size() == 2) return shape[0] == n ? 0 : shape[1] == n ? 1 : -1;
  if (shape.size() == 1) return shape[0] == n ? 0 : -1;
  return -1;
}

// An array like `like` with every value -1, the layout's "not set": frames no chunk brought.
io::NpyArray unset(const io::NpyArray& like) {
  io::NpyArray a = like;
  if (a.dtype == io::DType::Float32) {
    std::vector<float> v(a.size(), -1.f);
    std::memcpy(a.data.data(), v.data(), std::min(a.data.size(), v.size() * sizeof(float)));
  } else if (a.dtype == io::DType::Float64) {
    std::vector<double> v(a.size(), -1.0);
    std::memcpy(a.data.data(), v.data(), std::min(a.data.size(), v.size() * sizeof(double)));
  } else {
    std::fill(a.data.begin(), a.data.end(), std::byte{0});
  }
  return a;
}

// True when `a.data` holds exactly the items of its shape, as the copies below assume.
bool holdsItsShape(const io::NpyArray& a) {
  return a.itemsize != 0 && a.data.size() % a.itemsize == 0 && a.data.size() / a.itemsize == a.size();
}

// Frames [range) of `from` (read from `file`) copied into `into`. The range comes from the job's
// plan and the arrays from chunk files: both are checked, so a bad one cannot copy past a buffer.
void splice(io::NpyArray& into, const io::NpyArray& from, int axis, FrameRange range, const fs::path& file) {
  if (into.shape != from.shape || into.itemsize != from.itemsize || !holdsItsShape(into) || !holdsItsShape(from) ||
      axis < 0 || static_cast<std::size_t>(axis) >= from.shape.size())
    throw io::FormatError(file, "array " + from.shapeString() + " does not match the merged result " + into.shapeString());
  const std::size_t frames = from.shape[static_cast<std::size_t>(axis)];
  if (range.begin < 0 || range.end < range.begin || static_cast<std::size_t>(range.end) > frames)
    throw io::FormatError(file, "chunk frames " + range.text() + " lie outside the array's " + std::to_string(frames) + " frames");
  std::size_t outer = 1, inner = from.itemsize;
  for (int a = 0; a < axis; ++a) outer *= from.shape[static_cast<std::size_t>(a)];
  for (std::size_t a = static_cast<std::size_t>(axis) + 1; a < from.shape.size(); ++a) inner *= from.shape[a];
  for (std::size_t o = 0; o < outer; ++o) {
    const std::size_t at = (o * frames + static_cast<std::size_t>(range.begin)) * inner;
    std::memcpy(into.data.data() + at, from.data.data() + at, static_cast<std::size_t>(range.size()) * inner);
  }
}

// The layout's per-frame names: 000012.txt, mask_000012.png, label_000012.npz (io::frameId).
const std::regex kFrameInName(R"(^(?:[A-Za-z]+_)?([0-9]{6})\.[A-Za-z0-9]+$)");

}  // namespace

MergeReport mergeChunks(const io::Sequence& seq, const std::vector<Chunk>& all, const std::vector<ChunkResult>& finished,
                        const std::string& jobName) {
  MergeReport report;
  const int N = seq.numFrames();
  const fs::path processed = seq.folder / io::paths::kProcessed;
  std::set<int> done;
  for (const auto& r : finished) done.insert(r.chunk.index);
  for (const auto& c : all)
    if (!done.count(c.index)) report.missing.push_back(c.core);

  // Every result file any finished chunk wrote, relative to processed/.
  std::set<fs::path> files;
  for (const auto& r : finished) {
    const fs::path root = r.workspace / io::paths::kProcessed;
    if (!fs::exists(root)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file()) continue;
      const fs::path rel = fs::relative(e.path(), root);
      if (*rel.begin() == "backup") continue;
      files.insert(rel);
    }
  }

  StageOutputs outputs;
  std::map<fs::path, nlohmann::json> runs;  // the merged run.json of each stage folder
  for (const auto& rel : files) {
    const fs::path target = processed / rel;
    const std::string name = rel.filename().string();
    if (name == io::paths::kRunRecord) {
      auto& merged = runs[rel];
      for (const auto& r : finished) {
        const fs::path p = r.workspace / io::paths::kProcessed / rel;
        if (!fs::exists(p)) continue;
        const auto j = readJson(p);
        // A chunk's run.json of another shape (a list, a string for a number): said, naming it.
        io::readJsonFields(p, [&] {
          if (merged.is_null()) {
            merged = j;
            merged["frames"] = {0, N};
            merged["failures"] = nlohmann::json::array();
            merged["chunks"] = nlohmann::json::array();
            merged["job"] = jobName;
            merged["outputs"] = nlohmann::json::array();
          }
          // Where the merge puts them, not the chunk's scratch workspace: run.json says where a
          // stage's results are, and a clustered run's are where a local run's would be.
          for (const auto& o : j.value("outputs", nlohmann::json::array())) {
            if (!o.is_string()) continue;
            const fs::path out(o.get<std::string>());
            const fs::path placed = io::isInside(r.workspace, out) ? seq.folder / fs::relative(out, r.workspace) : out;
            if (std::find(merged["outputs"].begin(), merged["outputs"].end(), placed.string()) == merged["outputs"].end())
              merged["outputs"].push_back(placed.string());
          }
          merged["chunks"].push_back({{"chunk", r.chunk.index}, {"frames", {r.chunk.frames.begin, r.chunk.frames.end}},
                                      {"core", {r.chunk.core.begin, r.chunk.core.end}}, {"seconds", j.value("seconds", 0.0)}});
          for (const auto& f : j.value("failures", nlohmann::json::array()))
            if (r.chunk.core.contains(f.value("frame", -1)) || f.value("frame", -1) < 0) merged["failures"].push_back(f);
        });
      }
      continue;
    }
    if (name == io::paths::kQualityRecord) {
      std::optional<QualityTable> q;
      if (fs::exists(target)) {
        try {
          q = QualityTable::fromJson(readJson(target), target, N);
        } catch (const std::exception&) {
          q.reset();  // unreadable: replaced, as an unreadable array is; the old file goes to backup
        }
      }
      for (const auto& r : finished) {
        const fs::path p = r.workspace / io::paths::kProcessed / rel;
        if (!fs::exists(p)) continue;
        const auto part = QualityTable::fromJson(readJson(p), p, N);
        q = q ? part.mergedOver(*q, r.chunk.core) : part.mergedOver(QualityTable(part.stage(), part.numFrames()), r.chunk.core);
      }
      if (q) outputs.add(target, q->toJson().dump(1) + "\n");
      continue;
    }
    std::smatch m;
    if (std::regex_match(name, m, kFrameInName)) {
      // A per-frame file: from the chunk whose core holds its frame.
      const int f = std::stoi(m[1].str());
      bool taken = false;
      for (const auto& r : finished) {
        const fs::path p = r.workspace / io::paths::kProcessed / rel;
        if (r.chunk.core.contains(f) && fs::exists(p)) {
          outputs.add(target, readBytes(p));
          taken = true;
          break;
        }
      }
      if (!taken && f >= N) report.notes.push_back(rel.string() + ": frame " + std::to_string(f) + " is past the recording's " + std::to_string(N));
      continue;
    }
    if (rel.extension() == ".npy") {
      std::optional<io::NpyArray> merged;
      if (fs::exists(target)) {
        try {
          merged = io::readNpy(target);
        } catch (const std::exception&) {
          merged.reset();  // unreadable: replaced below, and the old file goes to backup
        }
      }
      bool perFrame = true, spliced = false;
      for (const auto& r : finished) {
        const fs::path p = r.workspace / io::paths::kProcessed / rel;
        if (!fs::exists(p)) continue;
        const auto part = io::readNpy(p);
        const int axis = frameAxis(part.shape, N);
        if (axis < 0) {
          report.notes.push_back(rel.string() + ": shape " + part.shapeString() + " has no axis of " + std::to_string(N) + " frames; not merged");
          perFrame = false;
          break;
        }
        // The earlier result where it fits, else "unset": a missing chunk's frames stay as they were or unset.
        const bool fits = merged && merged->shape == part.shape && merged->dtype == part.dtype && merged->itemsize == part.itemsize;
        if (!fits) {
          if (spliced) throw io::FormatError(p, "shape " + part.shapeString() + " differs from the other chunks' " + merged->shapeString());
          merged = unset(part);
        }
        splice(*merged, part, axis, r.chunk.core, p);
        spliced = true;
      }
      if (merged && perFrame) outputs.add(target, io::serializeNpy(*merged));
      continue;
    }
    report.notes.push_back(rel.string() + ": not a per-frame result; not merged");
  }
  for (auto& [rel, j] : runs) {
    j["missing_frames"] = nlohmann::json::array();
    for (const auto& r : report.missing) j["missing_frames"].push_back({r.begin, r.end});
    outputs.add(processed / rel, j.dump(1) + "\n");
  }
  report.files = static_cast<int>(outputs.paths().size());
  if (!outputs.empty()) report.backup = outputs.commit(processed, "merge-" + jobName);
  return report;
}

}  // namespace hocap::pipeline
