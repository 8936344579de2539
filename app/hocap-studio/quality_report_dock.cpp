#include "quality_report_dock.h"

#include <QFutureWatcher>
#include <QInputDialog>
#include <QMessageBox>
#include <QPointer>
#include <QProgressDialog>
#include <QTemporaryDir>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>

#include "eval/label_store.h"
#include "eval/object_keypoints.h"
#include "eval/sequence_evaluation.h"
#include "io/atomic_write.h"
#include "io/layout_paths.h"
#include "objects/object_registry.h"
#include "quality_report_view.h"

namespace hocap::studio {
namespace fs = std::filesystem;

QualityReportDock::QualityReportDock(QWidget* parent) : QDockWidget(QStringLiteral("Quality"), parent), view_(new views::QualityReportView(this)) {
  setObjectName(QStringLiteral("qualityDock"));
  setWidget(view_);
  view_->setMinimumWidth(500);
}

void QualityReportDock::choose() {
  if (!data_) {
    QMessageBox::information(parentWidget(), QStringLiteral("Quality report"), QStringLiteral("Open a recording first."));
    return;
  }
  // What to measure against: the ground truth where there is one, each annotator of each set.
  QStringList items;
  std::vector<std::pair<QString, QString>> refs;
  if (fs::exists(data_->sequence().folder / io::paths::kGroundTruth)) items << QStringLiteral("Ground truth"), refs.emplace_back();
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    eval::LabelStore store(reg);
    const std::string here = fs::absolute(data_->sequence().folder).lexically_normal().generic_string();
    for (const auto& s : store.sets()) {
      const auto images = store.images(s.name);
      if (std::none_of(images.begin(), images.end(), [&](const auto& i) { return i.sequence == here; })) continue;  // none of this recording
      for (const auto& a : s.annotators)
        items << QStringLiteral("Label set %1, labels of %2").arg(QString::fromStdString(s.name), QString::fromStdString(a)),
            refs.emplace_back(QString::fromStdString(s.name), QString::fromStdString(a));
    }
  } catch (const std::exception& e) {
    emit message(QString::fromUtf8(e.what()));
  }
  if (items.empty()) {
    QMessageBox::information(parentWidget(), QStringLiteral("Quality report"), QStringLiteral("Nothing to measure against: no ground truth and no labelled set."));
    return;
  }
  bool ok = false;
  const QString pick = QInputDialog::getItem(parentWidget(), QStringLiteral("Quality report"), QStringLiteral("Measure the annotation against:"), items, 0, false, &ok);
  if (!ok) return;
  const auto& ref = refs[static_cast<std::size_t>(items.indexOf(pick))];
  run(ref.first, ref.second);
}

void QualityReportDock::run(const QString& set, const QString& annotator) {
  if (!data_) return;
  auto shown = data_;
  const fs::path registry = objects::ObjectRegistry::defaultPath();
  const std::string s = set.toStdString(), a = annotator.toStdString();
  // evaluateSequence reads every stage's files and renders masks: seconds on a long recording.
  QPointer<QProgressDialog> progress = new QProgressDialog(QStringLiteral("Measuring the annotation..."), QStringLiteral("Hide"), 0, 0, parentWidget());
  progress->setMinimumDuration(500);
  progress->setAttribute(Qt::WA_DeleteOnClose);
  auto* watcher = new QFutureWatcher<std::pair<std::optional<eval::SequenceEvaluation>, QString>>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, progress, shown] {
    if (progress) progress->close();
    auto [evaluation, error] = watcher->result();
    watcher->deleteLater();
    if (shown != data_) return;  // another recording is open now
    if (!evaluation) {
      QMessageBox::warning(parentWidget(), QStringLiteral("Quality report"), error);
      emit ready(false);
      return;
    }
    std::vector<std::string> serials;
    for (const auto& c : shown->sequence().realsense) serials.push_back(c.serial);
    view_->setEvaluation(*evaluation, std::move(serials));
    show();
    raise();
    emit ready(true);
  });
  watcher->setFuture(QtConcurrent::run([shown, registry, s, a]() -> std::pair<std::optional<eval::SequenceEvaluation>, QString> {
    try {
      const auto& seq = shown->sequence();
      eval::EvalOptions o;
      o.root = seq.folder;
      o.registry = registry;
      QTemporaryDir tmp;
      if (!s.empty()) {
        // The label set goes through the documented --labels JSON, as `hocap eval` reads it.
        objects::ObjectRegistry reg(registry);
        const auto json = eval::LabelStore(reg).exportJson(s, seq, a, eval::sequenceKeypoints(seq, registry));
        o.labels = fs::path(tmp.path().toStdString()) / "labels.json";
        // Checked and whole, unlike a bare ofstream: a full disk is said, not read as no labels.
        io::writeFileAtomic(o.labels, json.dump(), io::FileSync::Later);
      }
      auto evaluation = eval::evaluateSequence(seq, o);
      if (!s.empty()) evaluation.reference = "label set " + s + ", " + a + "'s labels";
      return {std::move(evaluation), {}};
    } catch (const std::exception& e) {
      return {std::nullopt, QString::fromUtf8(e.what())};
    }
  }));
}

}  // namespace hocap::studio
