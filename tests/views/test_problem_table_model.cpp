// The problem table shows what `hocap info` lists, one row per problem.
#include <QtTest>

#include "problem_table_model.h"

using namespace hocap;

class TestProblemTableModel : public QObject {
  Q_OBJECT
 private slots:
  void showsProblems();
};

void TestProblemTableModel::showsProblems() {
  views::ProblemTableModel model;
  QSignalSpy reset(&model, &QAbstractItemModel::modelReset);
  model.setProblems({{"/seq/043422252387/color_000004.jpg", "JPEG is truncated", 4}, {"/calib/e.yaml", "missing", -1}});
  QCOMPARE(reset.count(), 1);
  QCOMPARE(model.rowCount(), 2);
  QCOMPARE(model.columnCount(), 3);
  QCOMPARE(model.data(model.index(0, views::ProblemTableModel::Frame), Qt::DisplayRole).toInt(), 4);
  QCOMPARE(model.data(model.index(1, views::ProblemTableModel::Frame), Qt::DisplayRole).toString(), QStringLiteral("all"));
  QVERIFY(model.data(model.index(0, views::ProblemTableModel::Message), Qt::DisplayRole).toString().contains("truncated"));
  QCOMPARE(model.headerData(2, Qt::Horizontal, Qt::DisplayRole).toString(), QStringLiteral("Problem"));
  QVERIFY(!model.data(model.index(5, 0), Qt::DisplayRole).isValid());
}

QTEST_MAIN(TestProblemTableModel)
#include "test_problem_table_model.moc"
