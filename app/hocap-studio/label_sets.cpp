#include "label_sets.h"

#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QInputDialog>
#include <QLineEdit>
#include <QMessageBox>
#include <QSettings>
#include <algorithm>

#include "eval/label_store.h"
#include "eval/labelling_targets.h"
#include "labelling_window.h"
#include "objects/object_registry.h"

namespace hocap::studio {
namespace {

QString defaultAnnotator() {
  return QSettings().value(QStringLiteral("labelling/annotator"), qEnvironmentVariable("USER", QStringLiteral("annotator"))).toString();
}

}  // namespace

QString newLabelSetFrom(QWidget* parent, const io::Sequence& seq) {
  bool ok = false;
  const QString name = QInputDialog::getText(parent, QStringLiteral("New label set"), QStringLiteral("Name of the set:"), QLineEdit::Normal,
                                             QString::fromStdString(seq.folder.filename().string()) + QStringLiteral("-validation"), &ok);
  if (!ok || name.trimmed().isEmpty()) return {};
  const int most = seq.numFrames() * static_cast<int>(seq.realsense.size());
  const int count = QInputDialog::getInt(parent, QStringLiteral("New label set"), QStringLiteral("Images (the paper labels 800):"), std::min(800, most),
                                         1, std::max(1, most), 1, &ok);
  if (!ok) return {};
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    const std::uint64_t seed = 1;
    eval::LabelStore(reg).createSet(name.trimmed().toStdString(), seed, eval::sampleLabelImages({&seq}, count, seed));
    return QStringLiteral("Label set %1: %2 images drawn from %3 views; Validation > Label images to start")
        .arg(name.trimmed())
        .arg(count)
        .arg(seq.realsense.size());
  } catch (const std::exception& e) {
    QMessageBox::warning(parent, QStringLiteral("New label set"), QString::fromUtf8(e.what()));
    return {};
  }
}

void openLabelling(QWidget* parent) {
  std::vector<eval::LabelSetInfo> sets;
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    sets = eval::LabelStore(reg).sets();
  } catch (const std::exception& e) {
    QMessageBox::warning(parent, QStringLiteral("Label images"), QString::fromUtf8(e.what()));
    return;
  }
  if (sets.empty()) {
    QMessageBox::information(parent, QStringLiteral("Label images"),
                             QStringLiteral("There is no label set yet: Validation > New label set, or hocap labels sample."));
    return;
  }
  QDialog d(parent);
  d.setWindowTitle(QStringLiteral("Label images"));
  auto* form = new QFormLayout(&d);
  auto* setBox = new QComboBox(&d);
  for (const auto& s : sets) setBox->addItem(QStringLiteral("%1  (%2 images)").arg(QString::fromStdString(s.name)).arg(s.images), QString::fromStdString(s.name));
  auto* who = new QLineEdit(defaultAnnotator(), &d);
  form->addRow(QStringLiteral("Label set"), setBox);
  form->addRow(QStringLiteral("Annotator"), who);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &d);
  form->addRow(buttons);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  if (d.exec() != QDialog::Accepted) return;
  QSettings().setValue(QStringLiteral("labelling/annotator"), who->text().trimmed());
  try {
    auto* w = new LabellingWindow(objects::ObjectRegistry::defaultPath(), setBox->currentData().toString(), who->text(), nullptr);
    w->setAttribute(Qt::WA_DeleteOnClose);
    w->show();
  } catch (const std::exception& e) {
    QMessageBox::warning(parent, QStringLiteral("Label images"), QString::fromUtf8(e.what()));
  }
}

}  // namespace hocap::studio
