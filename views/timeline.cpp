// The timeline: the transport row above the painted strips (timeline_canvas.h), the range and
// comparison state, and the frame requests the window follows.
#include "timeline.h"
#include "timeline_canvas.h"

#include <QHBoxLayout>
#include <QHelpEvent>
#include <QImage>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QScrollBar>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QStyle>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <functional>

namespace hocap::views {

namespace {

QToolButton* makeButton(QWidget* parent, const QString& name, const QString& text, const QString& tip) {
  auto* b = new QToolButton(parent);
  b->setObjectName(name);
  b->setText(text);
  b->setToolTip(tip);
  b->setFocusPolicy(Qt::NoFocus);  // space and arrows stay with the main window's shortcuts
  b->setAutoRaise(true);
  return b;
}

}  // namespace

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
  auto* transport = new QHBoxLayout;
  transport->setContentsMargins(0, 0, 0, 0);
  transport->setSpacing(2);

  play_ = makeButton(this, QStringLiteral("play"), tr("Play"), tr("Play / pause"));
  play_->setCheckable(true);
  connect(play_, &QToolButton::toggled, this, [this](bool on) {
    playing_ = on;
    updateTransport();
    emit playToggled(on);
  });
  transport->addWidget(play_);

  auto* home = makeButton(this, QStringLiteral("home"), tr("Home"), tr("First frame"));
  home->setIcon(style()->standardIcon(QStyle::SP_MediaSkipBackward));
  connect(home, &QToolButton::clicked, this, [this] { requestFrame(0); });
  transport->addWidget(home);
  for (const int delta : {-10, -1, 1, 10}) {
    const QString text = (delta > 0 ? QStringLiteral("+") : QStringLiteral("\u2212")) + QString::number(std::abs(delta));
    auto* step = makeButton(this, QStringLiteral("step%1%2").arg(delta > 0 ? "+" : "-").arg(std::abs(delta)), text,
                            tr("Step %1 frame(s)").arg(delta));
    connect(step, &QToolButton::clicked, this, [this, delta] { stepBy(delta); });
    transport->addWidget(step);
  }
  auto* end = makeButton(this, QStringLiteral("end"), tr("End"), tr("Last frame"));
  end->setIcon(style()->standardIcon(QStyle::SP_MediaSkipForward));
  connect(end, &QToolButton::clicked, this, [this] { requestFrame(numFrames_ - 1); });
  transport->addWidget(end);

  spin_ = new QSpinBox(this);
  spin_->setObjectName(QStringLiteral("frame"));
  spin_->setKeyboardTracking(false);  // typing "123" asks for 123, not 1 and 12 on the way
  spin_->setFocusPolicy(Qt::ClickFocus);
  spin_->setToolTip(tr("Frame (from 0) / number of frames"));
  connect(spin_, &QSpinBox::valueChanged, this, [this](int f) { requestFrame(f); });
  transport->addSpacing(8);
  transport->addWidget(spin_);

  nextWorst_ = makeButton(this, QStringLiteral("nextWorst"), tr("Next worst"),
                          tr("Go to the worst frame over all quality tracks; press again for the next bad stretch"));
  nextWorst_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  connect(nextWorst_, &QToolButton::clicked, this, &Timeline::jumpToNextWorst);
  transport->addSpacing(8);
  transport->addWidget(nextWorst_);
  transport->addStretch(1);

  range_ = new QLabel(this);
  range_->setObjectName(QStringLiteral("range"));
  range_->hide();
  clearRange_ = makeButton(this, QStringLiteral("clearRange"), QStringLiteral("\u2715"), tr("Clear the selected frames (Esc)"));
  clearRange_->hide();
  connect(clearRange_, &QToolButton::clicked, this, &Timeline::clearRange);
  transport->addWidget(range_);
  transport->addWidget(clearRange_);
  transport->addSpacing(8);

  problems_ = new QLabel(this);
  problems_->setObjectName(QStringLiteral("qualityProblems"));
  problems_->hide();
  transport->addWidget(problems_);

  canvas_ = new TimelineCanvas(this);
  rowScroll_ = new QScrollBar(Qt::Vertical, this);
  rowScroll_->setFocusPolicy(Qt::NoFocus);
  rowScroll_->hide();
  canvas_->onFrameRequested = [this](int f) { requestFrame(f); };
  canvas_->toolTipAt = [this](const QPoint& pos) { return toolTipAt(pos); };
  canvas_->onRangeSelected = [this](int first, int last) {
    updateRangeLabel();
    emit rangeSelected(first, last);
  };
  canvas_->onRangeCleared = [this] {
    updateRangeLabel();
    emit rangeCleared();
  };
  canvas_->onScrollBy = [this](int rows) {
    rowScroll_->setRange(0, canvas_->maxRowOffset());
    rowScroll_->setPageStep(canvas_->visibleRowCapacity());
    rowScroll_->setVisible(canvas_->maxRowOffset() > 0);
    rowScroll_->setValue(rowScroll_->value() + rows);
  };
  connect(rowScroll_, &QScrollBar::valueChanged, this, [this](int v) { canvas_->setRowOffset(v); });

  auto* area = new QHBoxLayout;
  area->setContentsMargins(0, 0, 0, 0);
  area->setSpacing(0);
  area->addWidget(canvas_, 1);
  area->addWidget(rowScroll_);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 2, 4, 2);
  layout->setSpacing(2);
  layout->addLayout(transport);
  layout->addLayout(area, 1);
  updateTransport();
}

Timeline::~Timeline() = default;

void Timeline::setNumFrames(int n) {
  numFrames_ = std::max(0, n);
  if (canvas_->selectionEnd() > numFrames_) {
    canvas_->setSelection(0, 0);  // a new recording: the old frames mean nothing here
    updateRangeLabel();
  }
  frame_ = std::clamp(frame_, 0, std::max(0, numFrames_ - 1));
  lastWorst_ = -1;
  canvas_->setTracks(tracks_, numFrames_, comparison_ ? &*comparison_ : nullptr);
  canvas_->setFrame(frame_);
  canvas_->onScrollBy(0);
  updateTransport();
}

void Timeline::setTracks(const review::QualityTracks& tracks) {
  tracks_ = tracks;
  hasValues_ = std::any_of(tracks_.tracks.begin(), tracks_.tracks.end(), [](const review::QualityTrack& t) {
    return std::any_of(t.values.begin(), t.values.end(), [](const std::optional<float>& v) { return v.has_value(); });
  });
  if (numFrames_ == 0 && tracks.num_frames > 0) {
    setNumFrames(tracks.num_frames);  // rebuilds the strips
  } else {
    lastWorst_ = -1;
    canvas_->setTracks(tracks_, numFrames_, comparison_ ? &*comparison_ : nullptr);
    canvas_->onScrollBy(0);
    updateTransport();
  }
  QStringList lines;
  for (const auto& p : tracks_.problems) lines << QString::fromStdString(p.file + ": " + p.message);
  problems_->setVisible(!lines.isEmpty());
  problems_->setText(tr("%n quality file problem(s)", nullptr, static_cast<int>(lines.size())));
  problems_->setToolTip(lines.join(QLatin1Char('\n')));
}

int Timeline::frame() const { return frame_; }
bool Timeline::isPlaying() const { return playing_; }
int Timeline::numFrames() const { return numFrames_; }
int Timeline::trackRowCount() const { return static_cast<int>(tracks_.tracks.size()); }
QWidget* Timeline::stripArea() const { return canvas_; }
QRect Timeline::framesRect() const { return canvas_->framesRect(); }

QString Timeline::toolTipAt(const QPoint& pos) const {
  const int row = canvas_->rowAt(pos.y());
  if (row < 0) return {};
  const auto& t = tracks_.tracks[static_cast<std::size_t>(row)];
  if (pos.x() < canvas_->labelWidth()) {
    const QString direction = t.higherIsBetter ? tr("higher is better") : tr("lower is better");
    return trackLabel(t) + QLatin1Char('\n') +
           tr("%1; green at %2, red at %3").arg(direction, formatValue(t.good, t.unit), formatValue(t.bad, t.unit));
  }
  const int f = canvas_->frameAt(pos.x());
  if (f < 0) return {};
  QString text = trackLabel(t) + QLatin1Char('\n') + tr("frame %1: ").arg(f);
  const auto& v = f < static_cast<int>(t.values.size()) ? t.values[static_cast<std::size_t>(f)] : std::nullopt;
  text += v ? formatValue(*v, t.unit) + tr(" (badness %1)").arg(static_cast<double>(*t.badness(f)), 0, 'f', 2) : tr("no value");
  if (comparison_)
    for (const auto& old : comparison_->tracks)
      if (old.stage == t.stage && old.subject == t.subject && old.metric == t.metric) {
        const auto& o = f < static_cast<int>(old.values.size()) ? old.values[static_cast<std::size_t>(f)] : std::nullopt;
        text += QLatin1Char('\n') + tr("before: ") + (o ? formatValue(*o, t.unit) : tr("no value"));
        break;
      }
  return text;
}

bool Timeline::hasRange() const { return canvas_->hasSelection(); }
int Timeline::rangeBegin() const { return canvas_->selectionBegin(); }
int Timeline::rangeEnd() const { return canvas_->selectionEnd(); }

void Timeline::setRange(int begin, int end) {
  begin = std::clamp(begin, 0, numFrames_);
  end = std::clamp(end, begin, numFrames_);
  canvas_->setSelection(begin, end);
  updateRangeLabel();
}

void Timeline::clearRange() {
  if (!canvas_->hasSelection()) return;
  canvas_->clearSelection();  // emits rangeCleared through the canvas's hook
}

void Timeline::setComparison(const review::QualityTracks& before) {
  comparison_ = before;
  canvas_->setTracks(tracks_, numFrames_, &*comparison_);
  canvas_->onScrollBy(0);
}

void Timeline::clearComparison() {
  if (!comparison_) return;
  comparison_.reset();
  canvas_->setTracks(tracks_, numFrames_, nullptr);
  canvas_->onScrollBy(0);
}

void Timeline::updateRangeLabel() {
  const bool on = canvas_->hasSelection();
  range_->setVisible(on);
  clearRange_->setVisible(on);
  if (on)
    range_->setText(tr("Selected %1:%2 (%3 frames)").arg(rangeBegin()).arg(rangeEnd()).arg(rangeEnd() - rangeBegin()));
}

void Timeline::setFrame(int f) {
  frame_ = std::clamp(f, 0, std::max(0, numFrames_ - 1));
  {
    const QSignalBlocker block(spin_);
    spin_->setValue(frame_);
  }
  canvas_->setFrame(frame_);
}

void Timeline::setPlaying(bool on) {
  playing_ = on;
  const QSignalBlocker block(play_);
  play_->setChecked(on);
  updateTransport();
}

void Timeline::stepBy(int delta) { requestFrame(frame_ + delta); }

void Timeline::jumpToNextWorst() {
  // Walk on from the last jump while the reviewer is still there; from anywhere else, the worst.
  const int from = lastWorst_ >= 0 && (frame_ == lastWorst_ || frame_ == frameAtJump_) ? lastWorst_ : -1;
  const int f = review::nextWorstFrame(tracks_, from);
  if (f < 0) return;
  lastWorst_ = f;
  frameAtJump_ = frame_;
  requestFrame(f);
}

void Timeline::requestFrame(int f) {
  if (numFrames_ <= 0) return;
  emit frameRequested(std::clamp(f, 0, numFrames_ - 1));
}

void Timeline::updateTransport() {
  play_->setIcon(style()->standardIcon(playing_ ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  play_->setText(playing_ ? tr("Pause") : tr("Play"));
  const bool hasFrames = numFrames_ > 0;
  for (auto* b : findChildren<QToolButton*>()) b->setEnabled(hasFrames);
  spin_->setEnabled(hasFrames);
  {
    const QSignalBlocker block(spin_);
    spin_->setRange(0, std::max(0, numFrames_ - 1));
    spin_->setSuffix(QStringLiteral(" / %1").arg(numFrames_));
    spin_->setValue(frame_);
  }
  nextWorst_->setEnabled(hasFrames && hasValues_);
}

}  // namespace hocap::views
