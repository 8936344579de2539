#include "annotation_controller.h"

#include <QFutureWatcher>
#include <QtConcurrent>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "camera_grid.h"
#include "camera_tile.h"
#include "export/overlay.h"
#include "geometry/se3.h"
#include "hands/mano_model.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/sequence.h"
#include "pipeline/segmentation_source.h"
#include "problem_guard.h"
#include "review/fixes.h"
#include "io/layout_paths.h"

namespace hocap::studio {
namespace fs = std::filesystem;
namespace {

constexpr double kPickRadiusPx = 12;  // full-resolution pixels: a click this near a point takes it

QColor objectColor(int label) {
  const cv::Scalar c = exporting::labelColor(label);
  return QColor(static_cast<int>(c[2]), static_cast<int>(c[1]), static_cast<int>(c[0]));
}

// A label image as a translucent ARGB overlay, each object in its label colour.
QImage labelsOverlay(const cv::Mat& labels, int highlight) {
  QImage img(labels.cols, labels.rows, QImage::Format_ARGB32_Premultiplied);
  img.fill(Qt::transparent);
  std::array<QRgb, 256> lut{};
  for (int v = 1; v < 256; ++v) {
    const QColor c = objectColor(v);
    const int a = v == highlight ? 150 : 90;
    lut[static_cast<std::size_t>(v)] = qPremultiply(qRgba(c.red(), c.green(), c.blue(), a));
  }
  for (int y = 0; y < labels.rows; ++y) {
    const auto* in = labels.ptr<std::uint8_t>(y);
    auto* out = reinterpret_cast<QRgb*>(img.scanLine(y));
    for (int x = 0; x < labels.cols; ++x)
      if (in[x]) out[x] = lut[in[x]];
  }
  return img;
}

QString modeName(AnnotationController::Mode m) {
  switch (m) {
    case AnnotationController::Mode::Review: return QStringLiteral("review");
    case AnnotationController::Mode::Prompt: return QStringLiteral("prompt");
    case AnnotationController::Mode::Brush: return QStringLiteral("brush");
    case AnnotationController::Mode::Erase: return QStringLiteral("erase");
    case AnnotationController::Mode::Joints: return QStringLiteral("joints");
  }
  return {};
}

// Prompts, fixes and painted masks are drawn from their files; anything else a step changed is a
// stage result (a segment run's quality.json too) that the window must read again.
// The session's problems are "<file>: <what>" (a FormatError's text): listed under that file
// when it is one, else under the session's folder.
io::Problem sessionProblem(const std::string& text, const fs::path& studioDir) {
  const auto colon = text.find(": ");
  if (colon != std::string::npos && colon > 0 && text[0] == '/') return {text.substr(0, colon), text.substr(colon + 2), -1};
  return {studioDir.string(), text, -1};
}

bool touchesResults(const std::vector<fs::path>& files) {
  for (const auto& f : files) {
    const std::string s = f.generic_string();
    const bool mask = s.rfind(std::string(io::paths::kProcessed) + "/" + io::paths::kSegmentationFolder + "/", 0) == 0 && f.extension() == ".png";
    if (s.rfind(std::string(io::paths::kStudioFolder) + "/", 0) != 0 && !mask) return true;
  }
  return false;
}

}  // namespace

AnnotationController::AnnotationController(views::CameraGrid* grid, QObject* parent) : QObject(parent), grid_(grid) {
  autosave_.setInterval(30000);
  connect(&autosave_, &QTimer::timeout, this, &AnnotationController::autosaveNow);
}

AnnotationController::~AnnotationController() = default;  // the window autosaves on close

void AnnotationController::setAutosaveInterval(int ms) { autosave_.setInterval(std::max(100, ms)); }

void AnnotationController::setData(std::shared_ptr<const review::ReviewData> data) {
  autosaveNow();  // the last sequence's state, before it goes
  data_ = std::move(data);
  session_.reset();
  preview_ = {};
  ++previewSerial_;  // a preview still being made belongs to the last sequence
  maskOverlays_.clear();
  radii_.clear();
  object_ = 0;
  if (!data_) return;
  session_ = std::make_unique<review::StudioSession>(data_->sequence(), data_->sequence().folder);
  for (const auto& p : session_->problems()) {
    emit message(QString::fromStdString(p));
    views::ProblemReporter::instance().report(sessionProblem(p, session_->studioDir()));
  }
  try {
    radii_ = pipeline::objectRadii(data_->sequence());
  } catch (const io::FormatError& e) {
    emit message(QStringLiteral("masks previewed without the mesh bound: ") + QString::fromUtf8(e.what()));
  }
  const auto& st = session_->state();
  object_ = std::clamp(st.value("object", 0), 0, std::max(0, static_cast<int>(data_->sequence().objects.size()) - 1));
  hand_ = std::clamp(st.value("hand", 0), 0, 1);
  connectTiles();
  setMode(mode_);
  autosave_.start();
  emit objectChanged(object_);
  emit historyChanged();
}

void AnnotationController::refreshData(std::shared_ptr<const review::ReviewData> data) {
  data_ = std::move(data);
  maskOverlays_.clear();
  connectTiles();  // the grid made its tiles again
  setMode(mode_);
}

// The mouse reads and paints masks, prompts and poses from files: each event is behind the
// GUI's one catch (a cv::Exception escaping a slot aborts the window), its failure listed.
// The tiles are connected once each (a refresh keeps the grid's tiles when their count holds).
void AnnotationController::connectTiles() {
  for (int t = 0; t < grid_->tileCount(); ++t) {
    auto* tile = grid_->tile(t);
    if (connectedTiles_.count(tile)) continue;
    connectedTiles_.insert(tile);
    connect(tile, &QObject::destroyed, this, [this, tile] { connectedTiles_.erase(tile); });
    auto where = [this] { return data_ ? data_->sequence().folder.string() : std::string(); };
    connect(tile, &views::CameraTile::pointerPressed, this, [this, where](int view, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers m) {
      views::guarded(where(), [&] { onPressed(view, at, button, m); }, frame_);
    });
    connect(tile, &views::CameraTile::pointerMoved, this, [this, where](int view, QPointF at, Qt::MouseButtons buttons) {
      views::guarded(where(), [&] { onMoved(view, at, buttons); }, frame_);
    });
    connect(tile, &views::CameraTile::pointerReleased, this, [this, where](int view, QPointF at, Qt::MouseButton button) {
      views::guarded(where(), [&] { onReleased(view, at, button); }, frame_);
    });
    connect(tile, &views::CameraTile::pointerDoubleClicked, this, [this, where](int view, QPointF at) {
      views::guarded(where(), [&] { onDoubleClicked(view, at); }, frame_);
    });
  }
}

void AnnotationController::setMode(Mode mode) {
  mode_ = mode;
  for (int t = 0; t < grid_->tileCount(); ++t) {
    grid_->tile(t)->setEditing(mode != Mode::Review);
    grid_->tile(t)->setBrush(mode == Mode::Brush || mode == Mode::Erase ? brushRadius_ : 0);
  }
  if (session_) session_->state()["mode"] = modeName(mode).toStdString();
  if (mode == Mode::Prompt && session_ && preview_.frame != frame_) requestPreview();
  refreshOverlays();
  emit modeChanged(mode);
}

void AnnotationController::setObject(int k) {
  if (!data_ || k < 0 || k >= static_cast<int>(data_->sequence().objects.size())) return;
  object_ = k;
  if (session_) session_->state()["object"] = k;
  refreshOverlays();
  emit objectChanged(k);
}

void AnnotationController::setHand(int side) {
  hand_ = std::clamp(side, 0, 1);
  if (session_) session_->state()["hand"] = hand_;
  refreshOverlays();
}

void AnnotationController::onFrameShown(int frame) {
  if (frame == frame_ && !grid_->tileCount()) return;
  const bool moved = frame != frame_;
  frame_ = frame;
  if (session_) session_->state()["frame"] = frame;
  if (moved) {
    stroke_.release();
    dragging_.reset();
    dragJoint_ = -1;
  }
  if (mode_ == Mode::Prompt && moved) requestPreview();
  refreshOverlays();
}

std::string AnnotationController::serial(int view) const { return data_->camera(view).serial; }

bool AnnotationController::isRealSense(int view) const { return data_ && view >= 0 && view < static_cast<int>(data_->sequence().realsense.size()); }

Eigen::Vector2d AnnotationController::toPixels(int view, QPointF at) const {
  const auto& c = data_->camera(view);
  return {at.x() * c.width, at.y() * c.height};
}

// --- edits ----------------------------------------------------------------------------------

// Every edit goes through here: none while a run reads the files (its undo step would swallow
// the edit), and a file that cannot be written (a read-only dataset, a full disk) is said in
// the status bar rather than taking the window down.
bool AnnotationController::editable() {
  if (!session_) return false;
  if (busy_) {
    emit message(QStringLiteral("A run is going: edits wait until it ends (or cancel it)"));
    return false;
  }
  return true;
}

bool AnnotationController::tryEdit(const std::function<void()>& edit) {
  if (!editable()) return false;
  try {
    edit();
    return true;
  } catch (const std::exception& e) {
    emit message(QStringLiteral("Not saved: ") + QString::fromUtf8(e.what()));
    return false;
  }
}

bool AnnotationController::editPrompts(const std::string& description, const std::function<void(pipeline::PromptSet&)>& change) {
  return tryEdit([&] { session_->editPrompts(description, change); });
}

bool AnnotationController::editConstraints(const std::string& description, const std::function<void(pipeline::Constraints&)>& change) {
  return tryEdit([&] { session_->editConstraints(description, change); });
}

void AnnotationController::setBusy(bool on) {
  busy_ = on;
  if (on) {
    stroke_.release();
    dragging_.reset();
    dragJoint_ = -1;
  }
}

// --- mouse -----------------------------------------------------------------------------------

void AnnotationController::onPressed(int view, QPointF at, Qt::MouseButton button, Qt::KeyboardModifiers) {
  if (!session_ || mode_ == Mode::Review || !editable()) return;
  if (!isRealSense(view)) {
    emit message(QStringLiteral("Prompts, masks and joints are edited in the RealSense feeds (1-8)"));
    return;
  }
  if (at.x() < 0 || at.y() < 0 || at.x() > 1 || at.y() > 1) return;
  const Eigen::Vector2d px = toPixels(view, at);
  const auto& objects = data_->sequence().objects;
  if (objects.empty()) return;  // nothing to prompt, paint or fix
  if (mode_ == Mode::Prompt) {
    if (button == Qt::LeftButton) {
      if (auto near = session_->prompts().pointNear(serial(view), frame_, px.x(), px.y(), kPickRadiusPx)) {
        dragging_ = near;  // moved on release, as one step
        dragView_ = view;
        return;
      }
    }
    if (button != Qt::LeftButton && button != Qt::RightButton) return;
    const bool positive = button == Qt::LeftButton;
    const std::string id = objects[static_cast<std::size_t>(object_)].id;
    editPrompts(QStringLiteral("%1 click on %2").arg(positive ? "positive" : "negative", QString::fromStdString(id)).toStdString(),
                          [&](pipeline::PromptSet& p) { p.addPoint(id, serial(view), frame_, {px.x(), px.y(), positive}); });
    emit historyChanged();
    requestPreview();
    refreshOverlays();
    return;
  }
  if ((mode_ == Mode::Brush || mode_ == Mode::Erase) && button == Qt::LeftButton) {
    const auto file = maskFile(view, frame_);
    const auto& cam = data_->camera(view);
    try {
      stroke_ = fs::exists(file) ? io::readMaskImage(file, cv::Size(cam.width, cam.height)) : cv::Mat::zeros(cam.height, cam.width, CV_8U);
    } catch (const io::FormatError& e) {
      emit message(QString::fromUtf8(e.what()));
      views::ProblemReporter::instance().report(views::problemOf(e, file.string(), frame_));
      stroke_ = cv::Mat::zeros(cam.height, cam.width, CV_8U);
    }
    if (stroke_.cols != cam.width || stroke_.rows != cam.height) stroke_ = cv::Mat::zeros(cam.height, cam.width, CV_8U);
    strokeView_ = view;
    paintAt(view, at);
    return;
  }
  if (mode_ == Mode::Joints && button == Qt::LeftButton) {
    const auto& cam = data_->sequence().realsense[static_cast<std::size_t>(view)];
    dragJoint_ = cam.world_from_cam ? review::nearestJoint(pipeline::pinhole(cam), handJoints(hand_, frame_), px, kPickRadiusPx) : -1;
    dragView_ = view;
    jointAt_ = at;
    if (dragJoint_ < 0) emit message(QStringLiteral("No %1 hand joint under the mouse").arg(hand_ == 0 ? "right" : "left"));
  }
}

void AnnotationController::onMoved(int view, QPointF at, Qt::MouseButtons buttons) {
  if (!session_ || !(buttons & Qt::LeftButton)) return;
  if ((mode_ == Mode::Brush || mode_ == Mode::Erase) && view == strokeView_ && !stroke_.empty()) paintAt(view, at);
  else if ((dragging_ || dragJoint_ >= 0) && view == dragView_) {
    jointAt_ = at;
    refreshOverlays();
  }
}

void AnnotationController::onReleased(int view, QPointF at, Qt::MouseButton button) {
  if (!session_ || button != Qt::LeftButton) return;
  if (dragging_ && view == dragView_) {
    const auto [id, index] = *dragging_;
    dragging_.reset();
    const Eigen::Vector2d px = toPixels(view, at);
    const auto* e = session_->prompts().entry(id, serial(view), frame_);
    if (e && index < static_cast<int>(e->points.size()) &&
        std::hypot(e->points[static_cast<std::size_t>(index)].u - px.x(), e->points[static_cast<std::size_t>(index)].v - px.y()) > 1.0) {
      editPrompts("move click on " + id, [&](pipeline::PromptSet& p) { p.movePoint(id, serial(view), frame_, index, px.x(), px.y()); });
      emit historyChanged();
      requestPreview();
    }
    refreshOverlays();
    return;
  }
  if (!stroke_.empty() && view == strokeView_) {
    const auto file = maskFile(view, frame_);
    const QString what = QStringLiteral("%1 %2 in %3 frame %4")
                             .arg(mode_ == Mode::Erase ? "erase" : "paint", QString::fromStdString(data_->sequence().objects[static_cast<std::size_t>(object_)].id),
                                  QString::fromStdString(serial(view)))
                             .arg(frame_);
    try {
      session_->editMask(what.toStdString(), file, stroke_);
    } catch (const std::exception& e) {
      emit message(QStringLiteral("Mask not saved: ") + QString::fromUtf8(e.what()));
    }
    stroke_.release();
    strokeView_ = -1;
    maskOverlays_.clear();
    emit historyChanged();
    emit filesChanged(false);
    refreshOverlays();
    return;
  }
  if (dragJoint_ >= 0 && view == dragView_) {
    const int j = dragJoint_;
    dragJoint_ = -1;
    const auto joints = handJoints(hand_, frame_);
    const auto& cam = data_->sequence().realsense[static_cast<std::size_t>(view)];
    if (!joints[static_cast<std::size_t>(j)] || !cam.world_from_cam) return;
    const auto world = review::dragTarget(pipeline::pinhole(cam), *joints[static_cast<std::size_t>(j)], toPixels(view, at));
    if (!world) return;
    const std::string side = review::sideName(hand_);
    editConstraints("hold " + side + " joint " + std::to_string(j) + " at frame " + std::to_string(frame_),
                    [&](pipeline::Constraints& c) { review::holdJoint(c, hand_, frame_, j, *world); });
    emit historyChanged();
    emit message(QStringLiteral("%1 joint %2 held at frame %3: re-run hand-fit around it to fit the hand to it").arg(QString::fromStdString(side)).arg(j).arg(frame_));
    refreshOverlays();
  }
}

void AnnotationController::onDoubleClicked(int view, QPointF at) {
  if (!session_ || mode_ != Mode::Prompt || !isRealSense(view)) return;
  const Eigen::Vector2d px = toPixels(view, at);
  // The first press of the double click added a point: the one under the mouse goes, whatever
  // its object, so a misplaced click is undone by double-clicking it.
  if (auto near = session_->prompts().pointNear(serial(view), frame_, px.x(), px.y(), kPickRadiusPx)) {
    const auto [id, index] = *near;
    editPrompts("remove click on " + id, [&](pipeline::PromptSet& p) { p.removePoint(id, serial(view), frame_, index); });
    emit historyChanged();
    requestPreview();
    refreshOverlays();
  }
}

void AnnotationController::paintAt(int view, QPointF at) {
  const Eigen::Vector2d px = toPixels(view, at);
  const int r = std::max(1, static_cast<int>(std::lround(brushRadius_ * data_->camera(view).width)));
  const int label = object_ + 1;
  if (mode_ == Mode::Brush) {
    cv::circle(stroke_, cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y())), r, cv::Scalar(label), cv::FILLED);
  } else {
    // The eraser takes away the current object only, so a stroke near another object spares it.
    cv::Mat disc = cv::Mat::zeros(stroke_.size(), CV_8U);
    cv::circle(disc, cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y())), r, cv::Scalar(255), cv::FILLED);
    stroke_.setTo(0, disc & (stroke_ == label));
  }
  // Only the painted feed changes while the mouse moves: the others keep their overlays.
  grid_->tile(view)->setAnnotation(labelsOverlay(stroke_, label), {});
}

fs::path AnnotationController::maskFile(int view, int frame) const {
  fs::path dir = data_->maskDir();
  if (dir.empty() || !fs::exists(dir)) dir = data_->sequence().folder / io::paths::kStudioMasks;
  return dir / serial(view) / "mask" / ("mask_" + io::frameId(frame) + ".png");
}

// --- preview -----------------------------------------------------------------------------------

void AnnotationController::requestPreview() {
  if (!session_ || !data_) return;
  if (previewRunning_) {
    previewAgain_ = true;  // the newest prompts are previewed once the running one ends
    return;
  }
  previewRunning_ = true;
  previewAgain_ = false;
  const int serialNo = ++previewSerial_;
  auto* watcher = new QFutureWatcher<review::PromptPreview>(this);
  connect(watcher, &QFutureWatcher<review::PromptPreview>::finished, this, [this, watcher, serialNo] {
    watcher->deleteLater();
    previewRunning_ = false;
    if (serialNo == previewSerial_) {
      preview_ = watcher->result();
      refreshOverlays();
      emit previewReady(preview_.frame);
    }
    if (previewAgain_) requestPreview();
  });
  // Nothing may escape the task: result() would rethrow it into the slot above.
  watcher->setFuture(QtConcurrent::run([data = data_, prompts = session_->prompts(), frame = frame_, radii = radii_] {
    review::PromptPreview p;
    p.frame = frame;
    try {
      return review::previewPromptMasks(data->sequence(), prompts, frame, radii, 2);
    } catch (const std::exception& e) {
      p.problems.push_back(e.what());
    } catch (...) {
      p.problems.push_back("the preview failed: an unknown error");
    }
    return p;
  }));
}

// --- fixes ---------------------------------------------------------------------------------

void AnnotationController::markAbsent(int begin, int end, bool remove) {
  if (!session_ || data_->sequence().objects.empty() || end <= begin) return;
  const std::string id = data_->sequence().objects[static_cast<std::size_t>(object_)].id;
  editPrompts((remove ? "present again " : "absent ") + id + " " + pipeline::FrameRange{begin, end}.text(),
                        [&](pipeline::PromptSet& p) { p.markAbsent(id, {begin, end}, remove); });
  emit historyChanged();
  refreshOverlays();
}

void AnnotationController::swapHands(int begin, int end) {
  if (!session_ || end <= begin) return;
  editConstraints("swap hands " + pipeline::FrameRange{begin, end}.text(), [&](pipeline::Constraints& c) { review::swapHands(c, {begin, end}); });
  emit historyChanged();
  emit message(QStringLiteral("Left and right swapped in %1:%2: re-run from hand-triangulate on that range").arg(begin).arg(end));
}

std::optional<Eigen::Isometry3d> AnnotationController::shownObjectPose(int k, int frame) const {
  std::optional<Eigen::Isometry3d> computed;
  const auto& poses = data_->poses().objects;
  if (k < static_cast<int>(poses.size()) && frame < static_cast<int>(poses[static_cast<std::size_t>(k)].size()))
    computed = poses[static_cast<std::size_t>(k)][static_cast<std::size_t>(frame)];
  if (!session_) return computed;
  return review::shownObjectPose(session_->constraints(), data_->sequence().objects[static_cast<std::size_t>(k)].id, frame, computed);
}

void AnnotationController::nudgeObject(double dx, double dy, double dz, double degrees) {
  if (!session_ || data_->sequence().objects.empty()) return;
  const auto start = shownObjectPose(object_, frame_);
  if (!start) {
    emit message(QStringLiteral("No pose of this object at this frame to start from: run object-track first"));
    return;
  }
  const Eigen::Isometry3d next = review::nudged(*start, Eigen::Vector3d(dx, dy, dz), degrees);
  const std::string id = data_->sequence().objects[static_cast<std::size_t>(object_)].id;
  editConstraints("hold " + id + " pose at frame " + std::to_string(frame_),
                  [&](pipeline::Constraints& c) { review::holdObjectPose(c, id, frame_, next); });
  emit historyChanged();
  refreshOverlays();
}

void AnnotationController::releaseHeld() {
  if (!session_ || data_->sequence().objects.empty()) return;
  const std::string id = data_->sequence().objects[static_cast<std::size_t>(object_)].id;
  editConstraints("release fixes at frame " + std::to_string(frame_),
                  [&](pipeline::Constraints& c) { review::releaseFixes(c, frame_, id, hand_); });
  emit historyChanged();
  refreshOverlays();
}

std::array<std::optional<Eigen::Vector3d>, 21> AnnotationController::handJoints(int side, int frame) const {
  review::HandJoints out;
  const auto& hands = data_->poses().hands[static_cast<std::size_t>(side)];
  const auto* meshes = data_->meshes();
  if (meshes && meshes->mano(side) && frame < static_cast<int>(hands.size()) && hands[static_cast<std::size_t>(frame)]) {
    const auto o = hands::forward(*meshes->mano(side), *hands[static_cast<std::size_t>(frame)], data_->poses().betas);
    for (int j = 0; j < 21; ++j) out[static_cast<std::size_t>(j)] = o.joints21.row(j).transpose();
  }
  return session_ ? review::shownHandJoints(session_->constraints(), side, frame, out) : out;
}

// --- undo, autosave ----------------------------------------------------------------------------

void AnnotationController::undo() { step(false); }
void AnnotationController::redo() { step(true); }

// Undo (forward false) or redo one step; the window then reads again what the step touched.
void AnnotationController::step(bool forward) {
  if (!session_ || !(forward ? session_->canRedo() : session_->canUndo()) || !editable()) return;
  const QString what = QString::fromStdString(forward ? session_->redoText() : session_->undoText());
  std::vector<fs::path> files;
  try {
    files = forward ? session_->redo() : session_->undo();
  } catch (const std::exception& e) {
    emit message((forward ? QStringLiteral("Redo failed: ") : QStringLiteral("Undo failed: ")) + QString::fromUtf8(e.what()));
    return;
  }
  emit message((forward ? QStringLiteral("Redone: ") : QStringLiteral("Undone: ")) + what);
  maskOverlays_.clear();
  emit historyChanged();
  emit filesChanged(touchesResults(files));
  if (mode_ == Mode::Prompt) requestPreview();
  refreshOverlays();
}

void AnnotationController::autosaveNow() {
  // Only looking at a sequence writes nothing into it (a dataset may be read-only).
  if (!session_ || (session_->history().size() == 0 && !fs::exists(session_->studioDir() / "session.json"))) return;
  try {
    session_->autosave();
  } catch (const std::exception& e) {
    emit message(QStringLiteral("Autosave failed: ") + QString::fromUtf8(e.what()));
  }
}

// --- drawing -------------------------------------------------------------------------------

QImage AnnotationController::overlayFor(int view) const {
  if (!isRealSense(view)) return {};
  if ((mode_ == Mode::Brush || mode_ == Mode::Erase)) {
    if (!stroke_.empty() && view == strokeView_) return labelsOverlay(stroke_, object_ + 1);
    // Each feed's mask is read once per frame, not on every redraw.
    if (const auto it = maskOverlays_.find(view); it != maskOverlays_.end()) return it->second;
    QImage img;
    const auto file = maskFile(view, frame_);
    const auto& cam = data_->camera(view);
    if (fs::exists(file))
      views::guarded(file.string(), [&] { img = labelsOverlay(io::readMaskImage(file, cv::Size(cam.width, cam.height)), object_ + 1); }, frame_);
    maskOverlays_[view] = img;  // a broken mask is listed once, not on every redraw
    return img;
  }
  if (mode_ == Mode::Prompt && preview_.frame == frame_ && view < static_cast<int>(preview_.labels.size()) &&
      !preview_.labels[static_cast<std::size_t>(view)].empty())
    return labelsOverlay(preview_.labels[static_cast<std::size_t>(view)], object_ + 1);
  return {};
}

void AnnotationController::refreshOverlays() {
  // Called from every slot that changes what is drawn: the drawing is behind the one catch.
  views::guarded(data_ ? data_->sequence().folder.string() : std::string(), [this] { drawOverlays(); }, frame_);
}

void AnnotationController::drawOverlays() {
  if (maskOverlays_.size() && (maskOverlaysFrame_ != frame_ || maskOverlaysObject_ != object_)) maskOverlays_.clear();
  maskOverlaysFrame_ = frame_;
  maskOverlaysObject_ = object_;
  if (!data_ || !session_) {
    for (int t = 0; t < grid_->tileCount(); ++t) grid_->tile(t)->setAnnotation({}, {});
    return;
  }
  const auto& seq = data_->sequence();
  for (int t = 0; t < grid_->tileCount(); ++t) {
    std::vector<views::TileMarker> markers;
    if (!isRealSense(t) || mode_ == Mode::Review) {
      grid_->tile(t)->setAnnotation({}, {});
      continue;
    }
    const auto& cam = data_->camera(t);
    auto norm = [&](double u, double v) { return QPointF(u / cam.width, v / cam.height); };
    if (mode_ == Mode::Prompt) {
      for (std::size_t k = 0; k < seq.objects.size(); ++k) {
        const auto* e = session_->prompts().entry(seq.objects[k].id, cam.serial, frame_);
        if (!e) continue;
        for (std::size_t i = 0; i < e->points.size(); ++i) {
          QPointF at = norm(e->points[i].u, e->points[i].v);
          if (dragging_ && dragView_ == t && dragging_->first == seq.objects[k].id && dragging_->second == static_cast<int>(i)) at = jointAt_;
          markers.push_back({at, e->points[i].positive ? views::TileMarker::Positive : views::TileMarker::Negative, objectColor(static_cast<int>(k) + 1),
                             QString::fromStdString(seq.objects[k].id)});
        }
      }
      if (preview_.frame == frame_ && t < static_cast<int>(preview_.seeds.size())) {
        // Where the other views' clicks land here, carried with their depth.
        const auto& seeds = preview_.seeds[static_cast<std::size_t>(t)];
        for (std::size_t k = 0; k < seeds.size() && k < seq.objects.size(); ++k) {
          if (session_->prompts().entry(seq.objects[k].id, cam.serial, frame_)) continue;
          for (const auto& s : seeds[k]) markers.push_back({norm(s.x(), s.y()), views::TileMarker::Carried, objectColor(static_cast<int>(k) + 1), {}});
        }
      }
    }
    if (mode_ == Mode::Joints) {
      const auto joints = handJoints(hand_, frame_);
      const auto pin = pipeline::pinhole(seq.realsense[static_cast<std::size_t>(t)]);
      std::set<int> held;
      if (const auto it = session_->constraints().hands.find(hand_ == 0 ? "right" : "left"); it != session_->constraints().hands.end())
        for (const auto& h : it->second)
          if (h.frame == frame_) held.insert(h.joint);
      for (int j = 0; j < 21; ++j) {
        if (!joints[static_cast<std::size_t>(j)]) continue;
        const auto p = pin.projectWorld(*joints[static_cast<std::size_t>(j)]);
        if (!p) continue;
        QPointF at = norm(p->x(), p->y());
        if (dragJoint_ == j && dragView_ == t) at = jointAt_;
        markers.push_back({at, views::TileMarker::Joint, held.count(j) ? QColor(255, 60, 200) : QColor(255, 220, 0),
                           held.count(j) || dragJoint_ == j ? QString::number(j) : QString()});
      }
    }
    // A held object pose, drawn as its mesh's vertices, so a nudge is seen in every feed at once.
    QImage overlay = overlayFor(t);
    if (const auto& held = session_->constraints().objects; !seq.objects.empty() && data_->meshes()) {
      const auto it = held.find(seq.objects[static_cast<std::size_t>(object_)].id);
      if (it != held.end())
        for (const auto& h : it->second) {
          if (h.frame != frame_) continue;
          if (overlay.isNull()) {
            overlay = QImage(cam.width, cam.height, QImage::Format_ARGB32_Premultiplied);
            overlay.fill(Qt::transparent);
          }
          const auto& mesh = data_->meshes()->object(object_);
          const auto pin = pipeline::pinhole(cam);
          const std::size_t step = std::max<std::size_t>(1, mesh.vertices.size() / 1500);
          for (std::size_t i = 0; i < mesh.vertices.size(); i += step) {
            const auto p = pin.projectWorld(h.world_from_object * mesh.vertices[i].cast<double>());
            if (!p) continue;
            const int u = static_cast<int>(p->x()), v = static_cast<int>(p->y());
            if (u >= 0 && v >= 0 && u < overlay.width() && v < overlay.height()) overlay.setPixel(u, v, qRgba(255, 60, 200, 255));
          }
        }
    }
    grid_->tile(t)->setAnnotation(overlay, std::move(markers));
  }
}

}  // namespace hocap::studio
