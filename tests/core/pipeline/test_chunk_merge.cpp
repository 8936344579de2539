// Cutting a recording into chunks and putting the chunks' results back: cores tile the frames,
// groups keep pipeline order, arrays are spliced along their frame axis and per-frame files by
// their frame, a chunk that never finished is reported as missing frames and its frames keep
// the earlier result, and the old files go to backup.
#include <QtTest>

#include "io/format_error.h"
#include "io/npy.h"
#include "io/sequence.h"
#include "pipeline/chunk_merge.h"
#include "pipeline/chunk_plan.h"
#include "pipeline/quality.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestChunkMerge : public QObject {
  Q_OBJECT
 private slots:
  void chunksTileTheFrames();
  void mergeSplicesCoresAndReportsMissingChunks();
  void hostileChunksRefused();
};

void TestChunkMerge::chunksTileTheFrames() {
  const auto c = pipeline::planChunks(30, 8, 3);
  QCOMPARE(c.size(), std::size_t{4});
  QCOMPARE(c[0].core, (pipeline::FrameRange{0, 8}));
  QCOMPARE(c[0].frames, (pipeline::FrameRange{0, 11}));
  QCOMPARE(c[1].frames, (pipeline::FrameRange{5, 19}));
  QCOMPARE(c[3].core, (pipeline::FrameRange{24, 30}));
  QCOMPARE(c[3].frames, (pipeline::FrameRange{21, 30}));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, pipeline::planChunks(30, 0, 3));
  const auto g = pipeline::groupStages({"segment", "hand-detect", "object-init", "object-track", "hand-fit", "joint", "labels"});
  QCOMPARE(g.size(), std::size_t{3});
  QCOMPARE(g[0].stages, (std::vector<std::string>{"segment", "hand-detect"}));
  QVERIFY(!g[0].chunked && g[1].chunked && !g[2].chunked);
  QCOMPARE(g[2].stages, (std::vector<std::string>{"hand-fit", "joint", "labels"}));
  QCOMPARE(pipeline::chunkFromJson(pipeline::toJson(c[2])).frames, c[2].frames);
}

void TestChunkMerge::mergeSplicesCoresAndReportsMissingChunks() {
  QTemporaryDir tmp;
  const fs::path root(tmp.path().toStdString());
  io::Sequence seq;
  seq.folder = root / "seq";
  seq.meta.num_frames = 12;
  const auto chunks = pipeline::planChunks(12, 4, 2);  // cores 0:4, 4:8, 8:12
  // The earlier result: every value 7.
  const fs::path poses = seq.folder / "processed" / "object_pose_solver" / "poses_o.npy";
  fs::create_directories(poses.parent_path());
  io::writeNpy(poses, io::NpyArray::from<float>({1, 12, 7}, std::vector<float>(84, 7.f)));
  // Each chunk writes its index + 1 on the frames it computed, and per-frame files.
  std::vector<pipeline::ChunkResult> finished;
  for (const auto& c : chunks) {
    if (c.index == 1) continue;  // this one never finished
    const fs::path ws = root / ("chunk_" + std::to_string(c.index));
    std::vector<float> v(84, -1.f);
    for (int f = c.frames.begin; f < c.frames.end; ++f)
      for (int i = 0; i < 7; ++i) v[static_cast<std::size_t>(f * 7 + i)] = static_cast<float>(c.index + 1);
    fs::create_directories(ws / "processed" / "object_pose_solver");
    io::writeNpy(ws / "processed" / "object_pose_solver" / "poses_o.npy", io::NpyArray::from<float>({1, 12, 7}, v));
    for (int f = c.frames.begin; f < c.frames.end; ++f)
      test::writeText(ws / "processed" / "fd_pose_solver" / "A" / "ob_in_world" / (io::frameId(f) + ".txt"), std::to_string(c.index));
    pipeline::QualityTable q("object-track", 12);
    for (int f = c.frames.begin; f < c.frames.end; ++f) q.set("A", "err", f, c.index + 1);
    test::writeText(ws / "processed" / "object_pose_solver" / "quality.json", q.toJson().dump());
    test::writeText(ws / "processed" / "object_pose_solver" / "run.json", R"({"stage": "object-track", "seconds": 1.5, "failures": [{"frame": 9, "track": "A", "reason": "x"}, {"frame": 2, "track": "A", "reason": "y"}]})");
    finished.push_back({c, ws});
  }
  // As many objects as frames: the frame axis is still the second.
  for (auto& r : finished) {
    std::vector<float> v(12 * 12, -1.f);
    for (int k = 0; k < 12; ++k)
      for (int f = r.chunk.frames.begin; f < r.chunk.frames.end; ++f) v[static_cast<std::size_t>(k * 12 + f)] = static_cast<float>(100 * k + f);
    io::writeNpy(r.workspace / "processed" / "object_pose_solver" / "square.npy", io::NpyArray::from<float>({12, 12, 1}, v));
  }
  const auto report = pipeline::mergeChunks(seq, chunks, finished, "t");
  const auto square = io::readNpy(seq.folder / "processed" / "object_pose_solver" / "square.npy").values<float>();
  QCOMPARE(square[3 * 12 + 10], 310.f);
  QCOMPARE(square[3 * 12 + 5], -1.f);  // the missing chunk's frames, no earlier file: unset
  QCOMPARE(report.missing.size(), std::size_t{1});
  QCOMPARE(report.missing[0], (pipeline::FrameRange{4, 8}));
  QVERIFY(!report.backup.empty() && fs::exists(report.backup));  // the old poses_o.npy is kept
  const auto merged = io::readNpy(poses).values<float>();
  for (int f = 0; f < 12; ++f) {
    const float want = f < 4 ? 1.f : f < 8 ? 7.f : 3.f;  // the missing chunk's frames keep the earlier result
    QCOMPARE(merged[static_cast<std::size_t>(f * 7)], want);
  }
  // Per-frame files from the chunk whose core holds the frame; none for the missing core.
  QCOMPARE(test::readText(seq.folder / "processed" / "fd_pose_solver" / "A" / "ob_in_world" / "000002.txt"), std::string("0"));
  QCOMPARE(test::readText(seq.folder / "processed" / "fd_pose_solver" / "A" / "ob_in_world" / "000009.txt"), std::string("2"));
  QVERIFY(!fs::exists(seq.folder / "processed" / "fd_pose_solver" / "A" / "ob_in_world" / "000005.txt"));
  const auto q = pipeline::QualityTable::fromJson(nlohmann::json::parse(test::readText(seq.folder / "processed" / "object_pose_solver" / "quality.json")));
  QCOMPARE(q.get("A", "err", 3).value(), 1.0);
  QCOMPARE(q.get("A", "err", 10).value(), 3.0);
  QVERIFY(!q.get("A", "err", 5));
  const auto run = nlohmann::json::parse(test::readText(seq.folder / "processed" / "object_pose_solver" / "run.json"));
  QCOMPARE(run["chunks"].size(), std::size_t{2});
  QCOMPARE(run["missing_frames"][0], (nlohmann::json{4, 8}));
  QCOMPARE(run["failures"].size(), std::size_t{2});  // each chunk keeps only the failures inside its core: 2 of 4
}

// The chunks' files and the plan's ranges are read from disk: an array whose header makes its
// byte count wrap to 0, or a core past the frames, used to make the splice copy out of (or into)
// an empty or short buffer. Both are a FormatError naming the chunk's file now.
void TestChunkMerge::hostileChunksRefused() {
  QTemporaryDir tmp;
  const fs::path root(tmp.path().toStdString());
  io::Sequence seq;
  seq.folder = root / "seq";
  seq.meta.num_frames = 2;
  const fs::path ws = root / "chunk_0";
  const fs::path names = ws / "processed" / "object_pose_solver" / "names.npy";
  std::string header = "{'descr': '<U2305843009213693952', 'fortran_order': False, 'shape': (2,), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  test::writeText(names, std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(header.size() + 1) + '\0' + header + '\n');
  const pipeline::Chunk all{0, {0, 2}, {0, 2}};
  try {
    pipeline::mergeChunks(seq, {all}, {{all, ws}}, "t");
    QFAIL("an array of 2^63-byte strings was merged");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("names.npy"), e.what());
  }
  fs::remove(names);

  seq.meta.num_frames = 12;
  const fs::path poses = ws / "processed" / "object_pose_solver" / "poses_o.npy";
  io::writeNpy(poses, io::NpyArray::from<float>({1, 12, 7}, std::vector<float>(84, 1.f)));
  const pipeline::Chunk past{0, {8, 4000}, {8, 4000}};  // a plan edited by hand: frames 12.. do not exist
  try {
    pipeline::mergeChunks(seq, {past}, {{past, ws}}, "t");
    QFAIL("a core past the frames was spliced");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("poses_o.npy") && QString(e.what()).contains("8:4000"), e.what());
  }
}

QTEST_MAIN(TestChunkMerge)
#include "test_chunk_merge.moc"
