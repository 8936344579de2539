#include "quality_report_view.h"

#include <QHeaderView>
#include <QLabel>
#include <QPainter>
#include <QTableWidget>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace hocap::views {
namespace {

constexpr std::array<const char*, 3> kTracks = {"object", "left", "right"};
constexpr std::array<const char*, 3> kTrackLabels = {"Object", "Left hand", "Right hand"};
const std::array<QColor, 3> kTrackColors = {QColor(240, 170, 60), QColor(90, 170, 255), QColor(110, 220, 120)};
constexpr int kWorstImages = 40;

QString meanStd(const std::vector<double>& v) {
  if (v.empty()) return QStringLiteral("–");
  const auto s = eval::statsOf(v);
  return QStringLiteral("%1 (%2)").arg(s.mean, 0, 'f', 2).arg(s.std, 0, 'f', 2);
}

}  // namespace

ErrorHistogram::ErrorHistogram(QWidget* parent) : QWidget(parent) { setMinimumHeight(160); }

void ErrorHistogram::setValues(std::array<std::vector<double>, 3> values, const QString& title) {
  values_ = std::move(values);
  title_ = title;
  update();
}

void ErrorHistogram::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(30, 32, 38));
  p.setRenderHint(QPainter::Antialiasing);
  const QRectF plot = QRectF(rect()).adjusted(40, 46, -12, -28);
  p.setPen(QColor(220, 220, 220));
  p.drawText(QRectF(rect()).adjusted(8, 4, -8, 0), Qt::AlignTop | Qt::AlignLeft, title_);
  // Shared bins up to the 98th percentile of all values, the tail in the last bin.
  std::vector<double> all;
  for (const auto& v : values_) all.insert(all.end(), v.begin(), v.end());
  if (all.empty()) {
    p.drawText(plot, Qt::AlignCenter, QStringLiteral("no labelled points"));
    return;
  }
  std::sort(all.begin(), all.end());
  const double top = std::max(1.0, std::ceil(all[static_cast<std::size_t>(0.98 * static_cast<double>(all.size() - 1))]));
  constexpr int kBins = 30;
  std::array<std::array<int, kBins>, 3> counts{};
  int peak = 1;
  for (std::size_t t = 0; t < 3; ++t)
    for (double x : values_[t]) {
      const int b = std::clamp(static_cast<int>(x / top * kBins), 0, kBins - 1);
      peak = std::max(peak, ++counts[t][static_cast<std::size_t>(b)]);
    }
  p.setPen(QColor(90, 90, 100));
  p.drawLine(plot.bottomLeft(), plot.bottomRight());
  p.drawLine(plot.bottomLeft(), plot.topLeft());
  const double bw = plot.width() / kBins;
  for (std::size_t t = 0; t < 3; ++t) {
    QColor c = kTrackColors[t];
    c.setAlpha(150);
    p.setPen(Qt::NoPen);
    p.setBrush(c);
    for (int b = 0; b < kBins; ++b) {
      const double h = plot.height() * counts[t][static_cast<std::size_t>(b)] / peak;
      // Side by side within a bin, so that none hides another.
      p.drawRect(QRectF(plot.left() + b * bw + static_cast<double>(t) * bw / 3, plot.bottom() - h, bw / 3, h));
    }
  }
  p.setPen(QColor(200, 200, 200));
  for (int i = 0; i <= 5; ++i) {
    const double x = plot.left() + plot.width() * i / 5;
    p.drawText(QRectF(x - 30, plot.bottom() + 4, 60, 18), Qt::AlignHCenter | Qt::AlignTop, QString::number(top * i / 5, 'f', 1));
  }
  p.drawText(QRectF(0, plot.top() - 2, 36, 16), Qt::AlignRight, QString::number(peak));
  // The legend on its own line under the title, with how many points each has.
  double lx = 8;
  for (std::size_t t = 0; t < 3; ++t) {
    p.setBrush(kTrackColors[t]);
    p.setPen(Qt::NoPen);
    p.drawRect(QRectF(lx, 26, 10, 10));
    p.setPen(QColor(220, 220, 220));
    const QString text = QStringLiteral("%1 (%2)").arg(kTrackLabels[t]).arg(values_[t].size());
    p.drawText(QPointF(lx + 14, 35), text);
    lx += 24 + p.fontMetrics().horizontalAdvance(text);
  }
}

QualityReportView::QualityReportView(QWidget* parent) : QWidget(parent) {
  title_ = new QLabel(this);
  title_->setWordWrap(true);
  table_ = new QTableWidget(0, 3, this);
  table_->setHorizontalHeaderLabels({QStringLiteral("Object"), QStringLiteral("Left hand"), QStringLiteral("Right hand")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setToolTip(QStringLiteral("Mean (std) of the pixel distance between the labels and the annotation's projection; pick a row for its histogram and worst images"));
  histogram_ = new ErrorHistogram(this);
  worst_ = new QTreeWidget(this);
  worst_->setHeaderLabels({QStringLiteral("px"), QStringLiteral("What"), QStringLiteral("View"), QStringLiteral("Frame")});
  worst_->setRootIsDecorated(false);
  worst_->setToolTip(QStringLiteral("The images where this stage is furthest from the labels; double-click to see the frame"));
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(title_);
  layout->addWidget(table_);
  layout->addWidget(histogram_, 1);
  auto* worstTitle = new QLabel(QStringLiteral("Worst images (double-click to open the frame)"), this);
  layout->addWidget(worstTitle);
  layout->addWidget(worst_, 1);
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    if (!rows.empty() && rows.front().row() < static_cast<int>(stages_.size())) {
      stage_ = rows.front().row();
      showStage();
    }
  });
  connect(worst_, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
    emit imageActivated(item->data(0, Qt::UserRole).toInt(), item->data(0, Qt::UserRole + 1).toInt());
  });
}

void QualityReportView::setEvaluation(const eval::SequenceEvaluation& evaluation, std::vector<std::string> serials) {
  serials_ = std::move(serials);
  stages_.clear();
  for (const auto& s : evaluation.stages) {
    Stage st;
    st.present = s.present;
    st.label = QString::fromLatin1(eval::stageLabel(s.stage));
    for (std::size_t t = 0; t < 3; ++t)
      if (const auto it = s.errors.tracks.find(kTracks[t]); it != s.errors.tracks.end()) st.values[t] = it->second.values;
    st.images = s.errors.images;
    std::sort(st.images.begin(), st.images.end(), [](const auto& a, const auto& b) { return a.mean_px > b.mean_px; });
    if (st.images.size() > kWorstImages) st.images.resize(kWorstImages);
    stages_.push_back(std::move(st));
  }
  title_->setText(QStringLiteral("<b>Annotation quality</b> against %1<br>mean (std) px between each label and the annotation's projection")
                      .arg(QString::fromStdString(evaluation.reference).toHtmlEscaped()));
  table_->setRowCount(static_cast<int>(stages_.size()) + 1);
  QStringList rows;
  for (std::size_t r = 0; r < stages_.size(); ++r) {
    rows << stages_[r].label;
    for (int t = 0; t < 3; ++t)
      table_->setItem(static_cast<int>(r), t, new QTableWidgetItem(stages_[r].present ? meanStd(stages_[r].values[static_cast<std::size_t>(t)]) : QStringLiteral("not run")));
  }
  // The paper's final figures, so that a lab sees where it stands.
  rows << QStringLiteral("Paper (jointly refined)");
  const int last = static_cast<int>(stages_.size());
  const double paper[3] = {eval::kPaperObjectPx, eval::kPaperLeftPx, eval::kPaperRightPx};
  for (int t = 0; t < 3; ++t) {
    auto* item = new QTableWidgetItem(QString::number(paper[t], 'f', 2));
    item->setFlags(Qt::ItemIsEnabled);
    item->setForeground(QColor(150, 150, 150));
    table_->setItem(last, t, item);
  }
  table_->setVerticalHeaderLabels(rows);
  table_->resizeRowsToContents();
  int show = static_cast<int>(stages_.size()) - 1;
  while (show > 0 && !stages_[static_cast<std::size_t>(show)].present) --show;
  selectStage(std::max(0, show));
}

void QualityReportView::selectStage(int stage) {
  if (stage < 0 || stage >= static_cast<int>(stages_.size())) return;
  stage_ = stage;
  table_->selectRow(stage);
  showStage();
}

void QualityReportView::showStage() {
  const auto& st = stages_[static_cast<std::size_t>(stage_)];
  histogram_->setValues(st.values, QStringLiteral("%1: error per labelled point (px)").arg(st.label));
  worst_->clear();
  for (const auto& img : st.images) {
    const QString serial = img.view >= 0 && img.view < static_cast<int>(serials_.size()) ? QString::fromStdString(serials_[static_cast<std::size_t>(img.view)])
                                                                                       : QString::number(img.view);
    auto* item = new QTreeWidgetItem({QString::number(img.mean_px, 'f', 2), QString::fromStdString(img.track), serial, QString::number(img.frame)});
    item->setData(0, Qt::UserRole, img.view);
    item->setData(0, Qt::UserRole + 1, img.frame);
    worst_->addTopLevelItem(item);
  }
  for (int c = 0; c < 4; ++c) worst_->resizeColumnToContents(c);
}

}  // namespace hocap::views
