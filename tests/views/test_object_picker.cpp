// The object chooser and the add-object dialog: typing filters the list, double-click and Enter
// choose, the dialog proposes mm for a mesh in mm and shows the extent, OK registers and bakes
// without blocking the window, and a busy registry is a message in the dialog, not a freeze.
#include <QComboBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QLineEdit>
#include <QListView>
#include <QProcess>
#include <QPushButton>
#include <QDialogButtonBox>
#include <QSignalSpy>
#include <QtTest>
#include <sstream>

#include "add_object_dialog.h"
#include "object_list_model.h"
#include "object_picker.h"
#include "test_support.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestObjectPicker : public QObject {
  Q_OBJECT
 private slots:
  void typingFilters();
  void choosingEmitsTheId();
  void dialogProposesMillimetres();
  void dialogRegistersAndBakes();
  void newObjectFromThePickerIsChosen();
  void busyRegistryIsAMessage();
  void screenshots();
};

namespace {

using test::writeBoxObj;

QStringList shownIds(const views::ObjectPicker& picker) {
  QStringList ids;
  for (int r = 0; r < picker.model()->rowCount(); ++r) ids << picker.model()->index(r).data(views::ObjectListModel::IdRole).toString();
  return ids;
}

QPushButton* okButton(QDialog& d) { return d.findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok); }

}  // namespace

void TestObjectPicker::typingFilters() {
  test::TempDir tmp("picker_filter");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  views::ObjectPicker picker(reg);
  picker.show();
  QCOMPARE(picker.model()->rowCount(), 64);
  QCOMPARE(picker.model()->index(0).data().toString(), QString("G01_1  fruit_snacks"));
  auto* search = picker.findChild<QLineEdit*>("search");
  QTest::keyClicks(search, "SPATULA");
  const QStringList ids = shownIds(picker);
  QVERIFY(ids.contains("G19_2") && ids.contains("G22_4"));
  for (int r = 0; r < picker.model()->rowCount(); ++r) QVERIFY(picker.model()->index(r).data().toString().contains("spatula"));
  search->clear();
  QTest::keyClicks(search, "g01_");
  QCOMPARE(shownIds(picker), (QStringList{"G01_1", "G01_2", "G01_3", "G01_4"}));
  QVERIFY(picker.findChild<QLabel*>("status")->text().contains("4 objects"));
}

void TestObjectPicker::choosingEmitsTheId() {
  test::TempDir tmp("picker_choose");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  views::ObjectPicker picker(reg);
  picker.show();
  QVERIFY(QTest::qWaitForWindowExposed(&picker));
  QSignalSpy chosen(&picker, &views::ObjectPicker::objectChosen);
  picker.setFilterText("g20_2");
  QCOMPARE(shownIds(picker), QStringList{"G20_2"});
  QTest::keyClick(picker.findChild<QLineEdit*>("search"), Qt::Key_Return);
  QCOMPARE(chosen.count(), 1);
  QCOMPARE(chosen.takeFirst().at(0).toString(), QString("G20_2"));
  picker.setFilterText("G01");
  auto* list = picker.findChild<QListView*>("objects");
  const QRect rect = list->visualRect(picker.model()->index(3));
  QTest::mouseClick(list->viewport(), Qt::LeftButton, {}, rect.center());  // selects only
  QCOMPARE(chosen.count(), 0);
  QTest::keyClick(list, Qt::Key_Return);
  QCOMPARE(chosen.count(), 1);
  QCOMPARE(chosen.takeFirst().at(0).toString(), QString("G01_4"));
}

void TestObjectPicker::dialogProposesMillimetres() {
  test::TempDir tmp("picker_dialog_mm");
  const auto mm = writeBoxObj(tmp.path() / "drill_case.obj", 182, 60, 40);
  views::AddObjectDialog dialog(tmp.path() / "objects.sqlite");
  dialog.show();
  QVERIFY(!okButton(dialog)->isEnabled());
  dialog.setMeshFile(test::qs(mm));
  QTRY_VERIFY(dialog.inspection().has_value());
  auto* units = dialog.findChild<QComboBox*>("units");
  QCOMPARE(units->currentData().toString(), QString("mm"));
  const QString info = dialog.findChild<QLabel*>("meshInfo")->text();
  QVERIFY2(info.contains("182") && info.contains("looks like mm"), qPrintable(info));
  QVERIFY2(info.contains("18.2 cm"), qPrintable(info));
  QCOMPARE(dialog.findChild<QLineEdit*>("name")->text(), QString("drill_case"));  // from the file name
  QVERIFY(okButton(dialog)->isEnabled());
  // A mesh in metres flips the proposal.
  const auto m = writeBoxObj(tmp.path() / "m.obj", 0.182, 0.06, 0.04);
  dialog.setMeshFile(test::qs(m));
  QTRY_VERIFY(dialog.inspection().has_value());
  QCOMPARE(units->currentData().toString(), QString("m"));
  // An unreadable file is said in the dialog.
  test::writeText(tmp.path() / "junk.obj", "no mesh here\n");
  dialog.setMeshFile(test::qs(tmp.path() / "junk.obj"));
  auto* error = dialog.findChild<QLabel*>("error");
  QTRY_VERIFY(error->isVisible());
  QVERIFY(error->text().contains("junk.obj"));
  QVERIFY(!okButton(dialog)->isEnabled());
}

void TestObjectPicker::dialogRegistersAndBakes() {
  test::TempDir tmp("picker_dialog_add");
  const fs::path file = tmp.path() / "objects.sqlite";
  const auto mm = writeBoxObj(tmp.path() / "case.obj", 120, 60, 40);
  views::AddObjectDialog dialog(file);
  dialog.setSdfCacheDir(tmp.path() / "sdf");
  dialog.show();
  QSignalSpy added(&dialog, &views::AddObjectDialog::objectAdded);
  QSignalSpy baked(&dialog, &views::AddObjectDialog::sdfBaked);
  dialog.setMeshFile(test::qs(mm));
  QTRY_VERIFY(dialog.inspection().has_value());
  dialog.findChild<QLineEdit*>("id")->setText("case_1");
  auto* symmetry = dialog.findChild<QComboBox*>("symmetry");
  symmetry->setCurrentIndex(symmetry->findData("discrete:z:2"));
  QTest::mouseClick(okButton(dialog), Qt::LeftButton);
  QVERIFY(dialog.busy());  // the work left the UI thread
  QTRY_COMPARE_WITH_TIMEOUT(baked.count(), 1, 60000);
  QTRY_COMPARE(dialog.result(), int(QDialog::Accepted));
  QCOMPARE(added.count(), 1);
  QCOMPARE(added.at(0).at(0).toString(), QString("case_1"));
  QVERIFY(fs::is_regular_file(baked.at(0).at(1).toString().toStdString()));
  objects::ObjectRegistry reg(file);
  QCOMPARE(reg.find("case_1")->units_scale, 0.001);
  QCOMPARE(reg.find("case_1")->name, std::string("case"));
  QCOMPARE(objects::describeSymmetry(reg.find("case_1")->symmetry), std::string("discrete:z:2"));
}

void TestObjectPicker::newObjectFromThePickerIsChosen() {
  test::TempDir tmp("picker_new");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  views::ObjectPicker picker(reg);
  picker.setSdfCacheDir(tmp.path() / "sdf");
  picker.show();
  QSignalSpy chosen(&picker, &views::ObjectPicker::objectChosen);
  QTest::mouseClick(picker.findChild<QPushButton*>("newObject"), Qt::LeftButton);
  auto* dialog = picker.findChild<views::AddObjectDialog*>();
  QVERIFY(dialog);
  dialog->setMeshFile(test::qs(writeBoxObj(tmp.path() / "mug.obj", 0.1, 0.1, 0.12)));
  QTRY_VERIFY(dialog->inspection().has_value());
  QTest::mouseClick(okButton(*dialog), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(chosen.count(), 1, 60000);
  QCOMPARE(chosen.at(0).at(0).toString(), QString("mug"));
  QTRY_VERIFY_WITH_TIMEOUT(!picker.findChild<views::AddObjectDialog*>(), 60000);  // closed and deleted
  QCOMPARE(picker.model()->rowCount(), 65);
}

void TestObjectPicker::busyRegistryIsAMessage() {
  test::TempDir tmp("picker_busy");
  const fs::path file = tmp.path() / "objects.sqlite";
  { objects::ObjectRegistry reg(file); }
  QProcess holder;
  holder.start(HOCAP_TEST_PYTHON, {"-c",
                                   "import sqlite3, sys\n"
                                   "con = sqlite3.connect(sys.argv[1], isolation_level=None)\n"
                                   "con.execute('BEGIN IMMEDIATE')\n"
                                   "print('locked', flush=True)\n"
                                   "sys.stdin.readline()\n",
                                   test::qs(file)});
  QVERIFY(holder.waitForReadyRead(20000));
  views::AddObjectDialog dialog(file);
  dialog.show();
  dialog.setMeshFile(test::qs(writeBoxObj(tmp.path() / "b.obj", 0.1, 0.1, 0.1)));
  QTRY_VERIFY(dialog.inspection().has_value());
  QElapsedTimer t;
  t.start();
  QTest::mouseClick(okButton(dialog), Qt::LeftButton);
  QVERIFY(t.elapsed() < 500);  // no waiting on the UI thread
  auto* error = dialog.findChild<QLabel*>("error");
  QTRY_VERIFY_WITH_TIMEOUT(error->isVisible(), 15000);
  QVERIFY2(error->text().contains("another HO-Cap Studio is writing"), qPrintable(error->text()));
  QVERIFY(error->text().contains(test::qs(file)));
  QVERIFY(dialog.isVisible());
  QVERIFY(okButton(dialog)->isEnabled());  // try again once the other writer is done
  holder.write("\n");
  QVERIFY(holder.waitForFinished(10000));
}

// HOCAP_SCREENSHOT_DIR=DIR writes the picker and the dialog as PNGs, to look at them.
void TestObjectPicker::screenshots() {
  const QString dir = qEnvironmentVariable("HOCAP_SCREENSHOT_DIR");
  if (dir.isEmpty()) QSKIP("set HOCAP_SCREENSHOT_DIR to write the screenshots");
  test::TempDir tmp("picker_shots");
  objects::ObjectRegistry reg(tmp.path() / "objects.sqlite");
  views::ObjectPicker picker(reg);
  picker.resize(360, 480);
  picker.show();
  picker.setFilterText("g0");
  QVERIFY(QTest::qWaitForWindowExposed(&picker));
  QVERIFY(picker.grab().save(dir + "/object_picker.png"));
  views::AddObjectDialog dialog(tmp.path() / "objects.sqlite");
  dialog.show();
  dialog.setMeshFile(test::qs(writeBoxObj(tmp.path() / "power_drill_case.obj", 182, 60, 40)));
  QTRY_VERIFY(dialog.inspection().has_value());
  QVERIFY(QTest::qWaitForWindowExposed(&dialog));
  QVERIFY(dialog.grab().save(dir + "/add_object_dialog.png"));
}

QTEST_MAIN(TestObjectPicker)
#include "test_object_picker.moc"
