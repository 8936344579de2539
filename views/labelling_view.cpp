#include "labelling_view.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QShortcut>
#include <QTimer>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <array>
#include <cmath>

#include "camera_tile.h"
#include "export/overlay.h"

namespace hocap::views {
namespace {

constexpr double kGrabRadiusPx = 10;  // widget pixels: a press this near a placed label may drag it
constexpr double kDragStartPx = 3;    // and does once the mouse moves this far
constexpr int kListIcon = 44, kCardPicture = 132;

// An image prepared off the UI thread: what its readers throw becomes the image's error
// (QFuture::result() would rethrow it into the slot that adopts the image, aborting the window).
eval::PreparedImage prepareGuarded(eval::LabellingSource& source, const eval::LabelImage& image) {
  eval::PreparedImage out;
  out.image = image;
  try {
    return source.prepare(image);
  } catch (const std::exception& e) {
    out.error = e.what();
  } catch (...) {
    out.error = "cannot be prepared: an unknown error";
  }
  return out;
}

QColor colorOf(const eval::LabelTarget& t) {
  const cv::Scalar c = exporting::labelColor(t.object >= 0 ? t.object + 1 : 5 + t.side);
  return {static_cast<int>(c[2]), static_cast<int>(c[1]), static_cast<int>(c[0])};
}

QString shortName(const eval::LabelTarget& t) {
  if (t.object >= 0) return QStringLiteral("K%1").arg(t.keypoint + 1);
  return QStringLiteral("%1%2").arg(t.side == 0 ? 'R' : 'L').arg(t.joint);
}

// A right hand seen from its back, wrist at the bottom, in MediaPipe's joint order (unit box);
// the left hand is its mirror. Enough to tell "index pip" from "middle dip" at a glance.
constexpr std::array<std::array<double, 2>, 21> kHandDiagram = {{{0.50, 0.94}, {0.34, 0.82}, {0.24, 0.70}, {0.16, 0.58}, {0.10, 0.47},
                                                                {0.38, 0.52}, {0.35, 0.36}, {0.34, 0.25}, {0.33, 0.14}, {0.50, 0.50},
                                                                {0.50, 0.33}, {0.50, 0.20}, {0.50, 0.08}, {0.62, 0.52}, {0.64, 0.37},
                                                                {0.65, 0.26}, {0.66, 0.16}, {0.73, 0.57}, {0.77, 0.46}, {0.79, 0.38},
                                                                {0.81, 0.30}}};

QPixmap handPicture(int side, int joint, int size, const QColor& color) {
  QPixmap pm(size, size);
  pm.fill(QColor(36, 40, 48));
  QPainter p(&pm);
  p.setRenderHint(QPainter::Antialiasing);
  const auto at = [&](int j) {
    const auto& d = kHandDiagram[static_cast<std::size_t>(j)];
    const double x = side == 0 ? d[0] : 1.0 - d[0];
    return QPointF(x * size, d[1] * size);
  };
  p.setPen(QPen(QColor(150, 150, 160), std::max(1.0, size / 30.0)));
  for (const auto& b : exporting::kHandBones) p.drawLine(at(b[0]), at(b[1]));
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(190, 190, 200));
  for (int j = 0; j < 21; ++j) p.drawEllipse(at(j), size / 40.0 + 0.8, size / 40.0 + 0.8);
  p.setBrush(color);
  p.setPen(QPen(Qt::white, std::max(1.0, size / 40.0)));
  p.drawEllipse(at(joint), size / 11.0, size / 11.0);
  return pm;
}

QPixmap fromBgr(const cv::Mat& bgr) {
  if (bgr.empty()) return {};
  QImage img(bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step), QImage::Format_BGR888);
  return QPixmap::fromImage(img.copy());
}

}  // namespace

LabellingView::LabellingView(eval::LabellingSession& session, eval::LabellingSource& source, QWidget* parent)
    : QWidget(parent), session_(session), source_(source) {
  canvas_ = new CameraTile(0, QString(), QStringLiteral("realsense"), this);
  canvas_->setEnlarged(true);
  canvas_->setEditing(true);
  canvas_->setToolTip(QStringLiteral("Click where the current target is; drag a placed label to move it; the wheel zooms"));

  header_ = new QLabel(this);
  header_->setTextFormat(Qt::RichText);
  progress_ = new QProgressBar(this);
  progress_->setFormat(QStringLiteral("%v / %m images"));
  timing_ = new QLabel(this);
  timing_->setWordWrap(true);

  currentPicture_ = new QLabel(this);
  currentPicture_->setFixedSize(kCardPicture, kCardPicture);
  currentPicture_->setAlignment(Qt::AlignCenter);
  currentName_ = new QLabel(this);
  currentName_->setWordWrap(true);
  QFont big = currentName_->font();
  big.setPointSizeF(big.pointSizeF() * 1.35);
  big.setBold(true);
  currentName_->setFont(big);

  list_ = new QListWidget(this);
  list_->setIconSize(QSize(kListIcon, kListIcon));
  list_->setObjectName(QStringLiteral("labelling:targets"));
  compareBox_ = new QCheckBox(QStringLiteral("Compare with the annotation (C)"), this);
  showAllBox_ = new QCheckBox(QStringLiteral("Offer every target (A)"), this);
  showAllBox_->setToolTip(QStringLiteral("Only the targets the annotation expects in this image are offered; this offers the others too"));
  notVisibleButton_ = new QPushButton(QStringLiteral("Not visible  (Space)"), this);
  auto* prev = new QPushButton(QStringLiteral("Previous  (PgUp)"), this);
  auto* nextButton = new QPushButton(QStringLiteral("Finish, next  (Enter)"), this);
  nextButton->setDefault(true);
  // The keys are the view's: no child takes the focus (a list would eat Space and Enter).
  for (QWidget* w : std::initializer_list<QWidget*>{notVisibleButton_, prev, nextButton, list_, compareBox_, showAllBox_, canvas_})
    w->setFocusPolicy(Qt::NoFocus);

  auto* side = new QVBoxLayout;
  side->addWidget(header_);
  side->addWidget(progress_);
  side->addWidget(timing_);
  auto* card = new QHBoxLayout;
  card->addWidget(currentPicture_);
  card->addWidget(currentName_, 1);
  side->addLayout(card);
  side->addWidget(notVisibleButton_);
  side->addWidget(list_, 1);
  side->addWidget(showAllBox_);
  side->addWidget(compareBox_);
  auto* nav = new QHBoxLayout;
  nav->addWidget(prev);
  nav->addWidget(nextButton);
  side->addLayout(nav);
  auto* sideWidget = new QWidget(this);
  sideWidget->setLayout(side);
  sideWidget->setFixedWidth(340);
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(canvas_, 1);
  layout->addWidget(sideWidget);

  connect(canvas_, &CameraTile::pointerPressed, this, &LabellingView::onPressed);
  connect(canvas_, &CameraTile::pointerMoved, this, &LabellingView::onMoved);
  connect(canvas_, &CameraTile::pointerReleased, this, &LabellingView::onReleased);
  connect(notVisibleButton_, &QPushButton::clicked, this, &LabellingView::markNotVisible);
  connect(prev, &QPushButton::clicked, this, &LabellingView::previous);
  connect(nextButton, &QPushButton::clicked, this, &LabellingView::next);
  connect(compareBox_, &QCheckBox::toggled, this, &LabellingView::setCompare);
  connect(showAllBox_, &QCheckBox::toggled, this, &LabellingView::setShowAll);
  connect(list_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
    if (!prepared_ || loading()) return;
    act([&] { session_.select(static_cast<std::size_t>(item->data(Qt::UserRole).toInt())); });
  });

  // No auto-repeat: a held Enter must not finish the images behind this one unseen.
  const auto key = [this](QKeySequence k, auto slot) {
    auto* s = new QShortcut(k, this, slot);
    s->setContext(Qt::WidgetWithChildrenShortcut);
    s->setAutoRepeat(false);
  };
  key(Qt::Key_Space, [this] { markNotVisible(); });
  key(Qt::Key_Return, [this] { next(); });
  key(Qt::Key_Enter, [this] { next(); });
  // Going through images without finishing them (to look back, or ahead).
  key(Qt::Key_PageDown, [this] { stepTo(shown_ + 1); });
  key(Qt::Key_Right, [this] { stepTo(shown_ + 1); });
  key(Qt::Key_PageUp, [this] { previous(); });
  key(Qt::Key_Left, [this] { previous(); });
  key(Qt::Key_C, [this] { compareBox_->toggle(); });
  key(Qt::Key_A, [this] { showAllBox_->toggle(); });
  key(Qt::Key_Z, [this] { canvas_->resetZoom(); });
  setFocusPolicy(Qt::StrongFocus);

  loader_ = new QFutureWatcher<eval::PreparedImage>(this);
  connect(loader_, &QFutureWatcher<eval::PreparedImage>::finished, this, [this] {
    if (loader_->isCanceled()) return;
    auto image = loader_->result();
    loading_ = -1;
    adopt(std::move(image));
  });
  prefetcher_ = new QFutureWatcher<eval::PreparedImage>(this);
  connect(prefetcher_, &QFutureWatcher<eval::PreparedImage>::finished, this, [this] {
    if (prefetcher_->isCanceled()) return;
    auto image = prefetcher_->result();
    const int index = prefetching_;
    prefetching_ = -1;
    if (index == loading_) {  // asked for while it was being prefetched
      loading_ = -1;
      adopt(std::move(image));
      return;
    }
    ahead_[index] = std::move(image);
  });
  // The seconds on the image tick on screen, so an annotator sees a slow image as it happens.
  tick_ = new QTimer(this);
  tick_->setInterval(500);
  connect(tick_, &QTimer::timeout, this, [this] {
    if (!prepared_) return;
    try {
      updateTiming();
    } catch (const std::exception& e) {
      tick_->stop();  // said once, not every half second
      emit failed(QString::fromUtf8(e.what()));
    }
  });
  tick_->start();
  progress_->setRange(0, static_cast<int>(session_.images().size()));
}

LabellingView::~LabellingView() {
  loader_->waitForFinished();
  prefetcher_->waitForFinished();
}

double LabellingView::secondsOnImage() const { return secondsBefore_ + (clock_.isValid() ? static_cast<double>(clock_.elapsed()) / 1000.0 : 0.0); }

void LabellingView::resume() {
  const auto first = session_.firstUnfinished(0);
  showImage(first ? *first : 0);
}

void LabellingView::showImage(int index) {
  const int n = static_cast<int>(session_.images().size());
  if (index < 0 || index >= n) return;
  if (const auto it = ahead_.find(index); it != ahead_.end()) {
    auto image = std::move(it->second);
    ahead_.erase(it);
    adopt(std::move(image));
    return;
  }
  loading_ = index;
  header_->setText(QStringLiteral("<b>Image %1 / %2</b>  loading…").arg(index + 1).arg(n));
  if (prefetching_ == index) return;  // the prefetch brings it
  const auto image = session_.images()[static_cast<std::size_t>(index)];
  loader_->setFuture(QtConcurrent::run([this, image] { return prepareGuarded(source_, image); }));
}

void LabellingView::prefetch(int index) {
  if (index < 0 || index >= static_cast<int>(session_.images().size()) || ahead_.count(index) || prefetching_ >= 0) return;
  prefetching_ = index;
  const auto image = session_.images()[static_cast<std::size_t>(index)];
  prefetcher_->setFuture(QtConcurrent::run([this, image] { return prepareGuarded(source_, image); }));
}

void LabellingView::adopt(eval::PreparedImage image) {
  const int index = image.image.index;
  std::vector<std::string> ids;
  std::vector<bool> offered;
  for (std::size_t i = 0; i < image.targets.size(); ++i) {
    ids.push_back(image.targets[i].id);
    // Without an annotation to say what is seen, everything is offered.
    offered.push_back(image.annotation.empty() || image.predicted[i].has_value());
  }
  pressedOn_.reset();
  dragging_.reset();
  session_.begin(index, std::move(ids), std::move(offered));
  session_.setShowAll(showAllBox_->isChecked());
  secondsBefore_ = session_.secondsBefore();
  prepared_ = std::move(image);
  shown_ = index;
  QImage img;
  if (!prepared_->bgr.empty())
    img = QImage(prepared_->bgr.data, prepared_->bgr.cols, prepared_->bgr.rows, static_cast<int>(prepared_->bgr.step), QImage::Format_BGR888).copy();
  canvas_->setTitle(QString::fromStdString(prepared_->image.serial));
  canvas_->setImage(img, QString::fromStdString(prepared_->error), prepared_->image.frame);
  canvas_->resetZoom();
  clock_.restart();
  icons_.clear();
  refreshList();
  refresh();
  prefetch(index + 1);
  emit imageShown(index);
}

Eigen::Vector2d LabellingView::toPixels(QPointF at) const {
  const QImage& img = canvas_->image();
  return {at.x() * img.width(), at.y() * img.height()};
}

QPointF LabellingView::toUnit(const Eigen::Vector2d& px) const {
  const QImage& img = canvas_->image();
  if (img.isNull()) return {-1, -1};
  return {px.x() / img.width(), px.y() / img.height()};
}

QIcon LabellingView::iconFor(std::size_t i, int size) {
  const auto& t = prepared_->targets[i];
  const std::string key = t.id + "@" + std::to_string(size);
  if (const auto it = icons_.find(key); it != icons_.end()) return it->second;
  QPixmap pm = t.object >= 0 ? fromBgr(prepared_->thumbnails[i]).scaled(size, size, Qt::KeepAspectRatio, Qt::SmoothTransformation)
                             : handPicture(t.side, t.joint, size, colorOf(t));
  return icons_[key] = QIcon(pm);
}

void LabellingView::refreshList() {
  list_->clear();
  if (!prepared_) return;
  for (std::size_t i = 0; i < prepared_->targets.size(); ++i) {
    auto* item = new QListWidgetItem(iconFor(i, kListIcon), QString::fromStdString(prepared_->targets[i].name));
    item->setData(Qt::UserRole, static_cast<int>(i));
    list_->addItem(item);
  }
}

void LabellingView::refresh() {
  if (!prepared_) return;
  const auto& img = session_.images()[static_cast<std::size_t>(shown_)];
  const int n = static_cast<int>(session_.images().size());
  const int finished = session_.finishedImages();
  const QString where = QString::fromStdString(std::filesystem::path(img.sequence).filename().string());
  header_->setText(QStringLiteral("<b>Image %1 / %2</b>%3<br>%4 · %5 · frame %6")
                       .arg(shown_ + 1)
                       .arg(n)
                       .arg(session_.finished() ? QStringLiteral("  <span style='color:#6c6'>finished</span>") : QString())
                       .arg(where.toHtmlEscaped(), QString::fromStdString(img.serial))
                       .arg(img.frame));
  progress_->setValue(finished);

  // The list: offered targets only (unless all are), their state, the current one selected.
  int offeredCount = 0, placed = 0;
  for (int row = 0; row < list_->count(); ++row) {
    auto* item = list_->item(row);
    const auto i = static_cast<std::size_t>(item->data(Qt::UserRole).toInt());
    const bool show = session_.offered(i);
    item->setHidden(!show);
    offeredCount += show;
    QString text = QString::fromStdString(prepared_->targets[i].name);
    switch (session_.state(i)) {
      case eval::TargetState::Placed: text += QStringLiteral("   ✓"), placed += show; break;
      case eval::TargetState::NotVisible: text += QStringLiteral("   not visible"); break;
      case eval::TargetState::Open: break;
    }
    item->setText(text);
    item->setForeground(session_.state(i) == eval::TargetState::Open ? palette().text() : QBrush(QColor(120, 170, 120)));
  }
  if (const auto cur = session_.current()) {
    list_->setCurrentRow(static_cast<int>(*cur));
    list_->scrollToItem(list_->item(static_cast<int>(*cur)));
    const auto& t = prepared_->targets[*cur];
    currentName_->setText(QString::fromStdString(t.name));
    currentPicture_->setPixmap(iconFor(*cur, kCardPicture).pixmap(kCardPicture, kCardPicture));
    notVisibleButton_->setEnabled(true);
  } else {
    list_->clearSelection();
    currentName_->setText(offeredCount ? QStringLiteral("All offered targets done: Enter for the next image")
                                       : QStringLiteral("Nothing expected in this image: Enter for the next, A to offer every target"));
    currentPicture_->clear();
    notVisibleButton_->setEnabled(false);
  }
  placed_ = placed, offeredCount_ = offeredCount;
  updateTiming();

  std::vector<TileMarker> markers;
  for (std::size_t i = 0; i < prepared_->targets.size(); ++i) {
    const auto& t = prepared_->targets[i];
    if (const auto& uv = session_.point(i)) {
      const Eigen::Vector2d at = dragging_ && *dragging_ == i ? dragAt_ : *uv;
      markers.push_back({toUnit(at), TileMarker::Label, colorOf(t), shortName(t)});
    }
    // Compare: where the annotation puts it, after the fact.
    if (compare_ && prepared_->predicted[i]) markers.push_back({toUnit(*prepared_->predicted[i]), TileMarker::Carried, colorOf(t), QString()});
  }
  canvas_->setAnnotation(QImage(), std::move(markers));
}

void LabellingView::updateTiming() {
  timing_->setText(QStringLiteral("%1 s on this image  ·  %2 s per finished image\n%3 of %4 offered targets placed")
                       .arg(secondsOnImage(), 0, 'f', 1)
                       .arg(session_.meanSecondsPerImage(), 0, 'f', 1)
                       .arg(placed_)
                       .arg(offeredCount_));
}

void LabellingView::onPressed(int, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers) {
  if (!prepared_ || prepared_->bgr.empty() || loading() || button != Qt::LeftButton) return;
  if (at.x() < 0 || at.y() < 0 || at.x() > 1 || at.y() > 1) return;
  // A press on a placed label picks it up if the mouse then moves; released where it was, it
  // places the current target there as any click does (joints sit close together).
  const QPointF w = canvas_->toWidget(at);
  double best = kGrabRadiusPx;
  pressedOn_.reset();
  dragging_.reset();
  for (std::size_t i = 0; i < prepared_->targets.size(); ++i)
    if (const auto& uv = session_.point(i)) {
      const double d = QLineF(w, canvas_->toWidget(toUnit(*uv))).length();
      if (d < best) best = d, pressedOn_ = i;
    }
  if (pressedOn_) {
    pressAt_ = at;
    return;
  }
  act([&] { session_.place(toPixels(at), secondsOnImage()); });
}

void LabellingView::onMoved(int, QPointF at, Qt::MouseButtons buttons) {
  if (!(buttons & Qt::LeftButton) || !pressedOn_ || !session_.point(*pressedOn_)) return;
  if (!dragging_ && QLineF(canvas_->toWidget(at), canvas_->toWidget(pressAt_)).length() >= kDragStartPx) {
    dragging_ = pressedOn_;
    dragAt_ = *session_.point(*dragging_);
  }
  if (!dragging_) return;
  // The label keeps its offset from the cursor, so that grabbing it off-centre does not jump.
  const Eigen::Vector2d offset = *session_.point(*dragging_) - toPixels(pressAt_);
  dragAt_ = toPixels(QPointF(std::clamp(at.x(), 0.0, 1.0), std::clamp(at.y(), 0.0, 1.0))) + offset;
  refresh();
}

void LabellingView::onReleased(int view, QPointF at, Qt::MouseButton button) {
  if (button != Qt::LeftButton || !pressedOn_) return;
  if (!dragging_) {
    pressedOn_.reset();
    act([&] { session_.place(toPixels(pressAt_), secondsOnImage()); });
    return;
  }
  onMoved(view, at, Qt::LeftButton);
  const std::size_t i = *dragging_;
  pressedOn_.reset();
  dragging_.reset();
  act([&] { session_.move(i, dragAt_, secondsOnImage()); });
}

// A failed write (a registry busy past its timeout, read-only, a full disk) is said, and the
// screen shows what is stored.
void LabellingView::act(const std::function<void()>& change) {
  try {
    change();
  } catch (const std::exception& e) {
    emit failed(QString::fromUtf8(e.what()));
  }
  refresh();
}

void LabellingView::markNotVisible() {
  if (!prepared_ || loading() || !session_.current()) return;
  pressedOn_.reset();
  dragging_.reset();
  act([&] { session_.notVisible(secondsOnImage()); });
}

void LabellingView::stepTo(int index) {
  if (!prepared_ || loading()) return;
  showImage(index);
}

void LabellingView::next() {
  if (!prepared_ || loading()) return;
  pressedOn_.reset();
  dragging_.reset();
  // An image nobody could see is not finished: it stays open for when it can be read.
  if (prepared_->bgr.empty()) {
    stepTo(shown_ + 1);
    return;
  }
  bool ok = true;
  try {
    session_.finish(secondsOnImage());
  } catch (const std::exception& e) {
    ok = false;
    emit failed(QString::fromUtf8(e.what()));
  }
  if (!ok) {
    refresh();
    return;
  }
  const auto following = session_.firstUnfinished(shown_ + 1);
  if (!following) {
    refresh();
    emit allFinished();
    return;
  }
  showImage(*following);
}

void LabellingView::previous() {
  if (!prepared_ || loading() || shown_ <= 0) return;
  showImage(shown_ - 1);
}

void LabellingView::setCompare(bool on) {
  compare_ = on;
  if (compareBox_->isChecked() != on) compareBox_->setChecked(on);
  refresh();
}

void LabellingView::setShowAll(bool on) {
  if (showAllBox_->isChecked() != on) showAllBox_->setChecked(on);
  if (!prepared_) return;
  session_.setShowAll(on);
  refresh();
}

}  // namespace hocap::views
