// `hocap import-bag` as a user runs it: the summary on stderr, --json on stdout, exit codes of
// the contract, a result that `hocap info` accepts, and Ctrl+C leaving a resumable import.
#include <signal.h>

#include <QProcess>
#include <QtTest>
#include <nlohmann/json.hpp>

#include "capture/rig_bag.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestImportBag : public QObject {
  Q_OBJECT
 private slots:
  void importsAndReports() {
    test::TempDir dir("cli_import_bag");
    capture::RigBagSpec spec;
    spec.bag = dir.path() / "rig.bag";
    spec.calibration = dir.path() / "rig_calibration";
    spec.seconds = 1.0;
    spec.width = 320, spec.height = 240, spec.pv_width = 320, spec.pv_height = 180;
    spec.compressed_color = true;
    spec.dropped = {{6, 3}};
    capture::writeRigBag(spec);
    fs::copy_file(spec.calibration / "mano" / "subject_1.yaml", spec.calibration / "mano" / "subject_2.yaml");

    const auto r = test::runCli({"import-bag", test::qs(spec.bag), "--out", test::qs(dir.path() / "data"), "--calibration",
                                 test::qs(spec.calibration), "--subject", "subject_2", "--hands", "right", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["num_frames"].get<int>(), 29);
    QCOMPARE(j["dropped"].get<int>(), 1);
    QVERIFY(j["finished"].get<bool>());
    QVERIFY(j["real_time_ratio"].get<double>() > 0);
    QCOMPARE(j["streams"].size(), std::size_t{17});  // 8 colour + 8 depth + PV
    const fs::path seq = j["sequence"].get<std::string>();
    QCOMPARE(seq.parent_path().filename().string(), std::string("subject_2"));
    // The table on stderr names every stream; the last line says how fast it went.
    QVERIFY(r.err.contains("synchronised 29 frames"));
    QVERIFY(r.err.contains("/046122250168/color/image_raw/compressed"));
    QVERIFY(r.err.contains("x the bag's"));
    // --list: the bag's topics with types and rates, for writing a topic map.
    const auto list = test::runCli({"import-bag", test::qs(spec.bag), "--list", "--json"});
    QVERIFY2(list.exitCode == 0, qPrintable(list.err));
    const auto topics = nlohmann::json::parse(list.out.toStdString())["topics"];
    QCOMPARE(topics.size(), std::size_t{18});  // 16 RealSense, PV, pose
    for (const auto& t : topics) {
      if (t["topic"] == "/hololens/pv/pose") QVERIFY(std::abs(t["rate_hz"].get<double>() - 60) < 2);
      if (t["topic"] == "/hololens/pv/image_raw/compressed") QCOMPARE(t["datatype"].get<std::string>(), std::string("sensor_msgs/CompressedImage"));
    }
    const auto meta = test::readText(seq / "meta.yaml");
    QVERIFY(meta.find("subject_2") != std::string::npos);
    QVERIFY(meta.find("mano_sides: [right]") != std::string::npos || meta.find("- right") != std::string::npos);
    // A recording hocap info accepts (there is no object, so no mesh to miss).
    const auto info = test::runCli({"info", test::qs(seq), "--json"});
    QVERIFY2(info.exitCode == 0, (nlohmann::json::parse(info.out.toStdString()).value("problems", nlohmann::json()).dump() + info.err.toStdString()).c_str());
    QCOMPARE(nlohmann::json::parse(info.out.toStdString())["num_frames"].get<int>(), 29);
    // Again: refused, exit 2, naming the file.
    const auto again = test::runCli({"import-bag", test::qs(spec.bag), "--out", test::qs(dir.path() / "data"), "--calibration",
                                     test::qs(spec.calibration), "--subject", "subject_2"});
    QCOMPARE(again.exitCode, 2);
    QVERIFY(again.err.contains("meta.yaml: a finished recording is already here"));
  }

  void badInputExitsTwoWithTheFile() {
    test::TempDir dir("cli_import_bag_bad");
    const auto missing = test::runCli({"import-bag", test::qs(dir.path() / "none.bag"), "--out", test::qs(dir.path() / "o"), "--calibration",
                                       test::qs(dir.path())});
    QCOMPARE(missing.exitCode, 2);
    QVERIFY2(missing.err.contains("extrinsics: missing"), qPrintable(missing.err));
    capture::RigBagSpec spec;
    spec.bag = dir.path() / "rig.bag";
    spec.calibration = dir.path() / "calib";
    spec.seconds = 0.3;
    spec.width = 160, spec.height = 120;
    spec.hololens = false;
    capture::writeRigBag(spec);
    const auto noBag = test::runCli({"import-bag", test::qs(dir.path() / "none.bag"), "--out", test::qs(dir.path() / "o"), "--calibration",
                                     test::qs(spec.calibration)});
    QCOMPARE(noBag.exitCode, 2);
    QVERIFY(noBag.err.contains("none.bag: file is missing"));
    // The HoloLens named in a map must be in the bag.
    test::writeText(dir.path() / "map.yaml", "hololens:\n  color: /hl/pv\n  pose: /hl/pose\n");
    const auto noHl = test::runCli({"import-bag", test::qs(spec.bag), "--out", test::qs(dir.path() / "o"), "--calibration",
                                    test::qs(spec.calibration), "--topics", test::qs(dir.path() / "map.yaml")});
    QCOMPARE(noHl.exitCode, 2);
    QVERIFY2(noHl.err.contains("topic /hl/pv (pv of hololens_kv5h72) is not in the bag"), qPrintable(noHl.err));
    // Without a map, a bag with no HoloLens imports the RealSense cameras and says so.
    const auto ok = test::runCli({"import-bag", test::qs(spec.bag), "--out", test::qs(dir.path() / "o"), "--calibration",
                                  test::qs(spec.calibration)});
    QVERIFY2(ok.exitCode == 0, qPrintable(ok.err));
    QVERIFY(ok.err.contains("no HoloLens topics"));
  }

  void interruptLeavesAResumableImport() {
    test::TempDir dir("cli_import_bag_sigint");
    capture::RigBagSpec spec;
    spec.bag = dir.path() / "rig.bag";
    spec.calibration = dir.path() / "calib";
    spec.seconds = 8.0;  // long enough to be interrupted mid-way
    spec.width = 320, spec.height = 240, spec.pv_width = 320, spec.pv_height = 180;
    capture::writeRigBag(spec);
    QProcess p;
    const QStringList args{"import-bag", test::qs(spec.bag), "--out", test::qs(dir.path() / "o"), "--calibration", test::qs(spec.calibration),
                           "--threads", "1"};
    p.start(HOCAP_CLI, args);
    QVERIFY(p.waitForStarted());
    // Interrupt once it is writing frames.
    QString err;
    QElapsedTimer t;
    t.start();
    while (!err.contains("writing frames") && t.elapsed() < 60000 && p.state() == QProcess::Running) {
      p.waitForReadyRead(100);
      err += p.readAllStandardError();
    }
    QVERIFY2(p.state() == QProcess::Running, qPrintable(err));
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(60000));
    err += p.readAllStandardError();
    QCOMPARE(p.exitCode(), 1);
    QVERIFY2(err.contains("Run the same command again to resume"), qPrintable(err));
    const auto resumed = test::runCli(args);
    QVERIFY2(resumed.exitCode == 0, qPrintable(resumed.err));
    QVERIFY2(resumed.err.contains("resuming an interrupted import at frame") && resumed.err.contains("(resumed)"), qPrintable(resumed.err));
  }
};

QTEST_GUILESS_MAIN(TestImportBag)
#include "test_import_bag.moc"
