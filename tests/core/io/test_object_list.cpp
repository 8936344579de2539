// The compiled-in HO-Cap object list: 64 objects then the two hand classes.
#include <QtTest>

#include "io/object_list.h"

using namespace hocap;

class TestObjectList : public QObject {
  Q_OBJECT
 private slots:
  void holdsHocapObjects();
  void parsesUserLists();
};

void TestObjectList::holdsHocapObjects() {
  const auto& c = io::hocapObjectClasses();
  QCOMPARE(c.size(), std::size_t{66});
  QCOMPARE(QString::fromStdString(c.front().id), QStringLiteral("G01_1"));
  QCOMPARE(io::hocapObjectName("G01_4").value(), std::string("hammer"));
  QCOMPARE(io::hocapObjectName("G19_2").value(), std::string("blue_spatula"));
  QCOMPARE(io::hocapObjectName("G22_4").value(), std::string("gray_spatula"));
  QCOMPARE(io::hocapClassIndex("G20_2").value(), 53);
  QCOMPARE(io::hocapClassIndex("RIGHT_HAND").value(), 64);
  QCOMPARE(io::hocapClassIndex("LEFT_HAND").value(), 65);
  QVERIFY(!io::hocapObjectName("G99_9"));
  // Names repeat (two toilet cleaners): the id is the key.
  QCOMPARE(io::hocapObjectName("G16_1").value(), io::hocapObjectName("G20_3").value());
}

void TestObjectList::parsesUserLists() {
  const auto c = io::parseObjectClassesTsv("id\tname\r\nX1\tmug\n\nX2\tbowl\n");
  QCOMPARE(c.size(), std::size_t{2});
  QCOMPARE(QString::fromStdString(c[0].name), QStringLiteral("mug"));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, io::parseObjectClassesTsv("id\tname\nbroken line\n"));
}

QTEST_GUILESS_MAIN(TestObjectList)
#include "test_object_list.moc"
