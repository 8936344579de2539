#include "add_object_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QProgressBar>
#include <QPromise>
#include <QPushButton>
#include <QRegularExpressionValidator>
#include <QVBoxLayout>
#include <QtConcurrent>

namespace hocap::views {
namespace fs = std::filesystem;

namespace {

// A worker's registry waits less than the CLI's: the user is looking at a progress bar.
constexpr std::chrono::milliseconds kBusyTimeout{3000};

QString sizeText(double metres) {
  if (metres < 1.0) return QStringLiteral("%1 cm").arg(metres * 100, 0, 'f', 1);
  return QStringLiteral("%1 m").arg(metres, 0, 'f', 2);
}

}  // namespace

AddObjectDialog::AddObjectDialog(fs::path registryFile, QWidget* parent)
    : QDialog(parent),
      registryFile_(std::move(registryFile)),
      sdfCacheDir_(objects::defaultSdfCacheDir()),
      inspectWatcher_(new QFutureWatcher<Inspected>(this)),
      workWatcher_(new QFutureWatcher<Outcome>(this)),
      cancel_(std::make_shared<std::atomic<bool>>(false)) {
  setWindowTitle(tr("New object"));
  meshEdit_ = new QLineEdit(this);
  meshEdit_->setObjectName("mesh");
  meshEdit_->setPlaceholderText(tr("OBJ, PLY, STL, OFF, glTF, FBX, ..."));
  auto* browse = new QPushButton(tr("Browse..."), this);
  auto* meshRow = new QHBoxLayout;
  meshRow->addWidget(meshEdit_, 1);
  meshRow->addWidget(browse);
  meshInfo_ = new QLabel(tr("Choose a mesh file."), this);
  meshInfo_->setObjectName("meshInfo");
  meshInfo_->setWordWrap(true);
  meshInfo_->setStyleSheet("color: palette(mid);");
  idEdit_ = new QLineEdit(this);
  idEdit_->setObjectName("id");
  // Ids become folder and file names (models/<id>/, processed/.../<id>/): keep them portable.
  idEdit_->setValidator(new QRegularExpressionValidator(QRegularExpression("[A-Za-z0-9_.-]+"), idEdit_));
  nameEdit_ = new QLineEdit(this);
  nameEdit_->setObjectName("name");
  units_ = new QComboBox(this);
  units_->setObjectName("units");
  units_->addItem(tr("millimetres (mm)"), "mm");
  units_->addItem(tr("metres (m)"), "m");
  // The shapes people register most: pose fusion and the evaluation compare poses up to it.
  symmetry_ = new QComboBox(this);
  symmetry_->setObjectName("symmetry");
  symmetry_->addItem(tr("none"), "none");
  symmetry_->addItem(tr("round about z (bottle, can, bowl)"), "continuous:z");
  symmetry_->addItem(tr("half turn about z (box, spatula)"), "discrete:z:2");
  symmetry_->addItem(tr("quarter turns about z (square prism)"), "discrete:z:4");
  symmetry_->setToolTip(tr("In the mesh's own frame; other axes: hocap objects set ID --symmetry"));
  bake_ = new QCheckBox(tr("Bake its signed distance field now"), this);
  bake_->setChecked(true);
  progress_ = new QProgressBar(this);
  progress_->setObjectName("progress");
  progress_->setTextVisible(false);
  progress_->setVisible(false);
  progressText_ = new QLabel(this);
  progressText_->setObjectName("progressText");
  progressText_->setVisible(false);
  error_ = new QLabel(this);
  error_->setObjectName("error");
  error_->setWordWrap(true);
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  error_->setStyleSheet("color: #b00020;");
  error_->setVisible(false);
  buttons_ = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons_->button(QDialogButtonBox::Ok)->setText(tr("Register"));

  auto* form = new QFormLayout;
  form->addRow(tr("Mesh:"), meshRow);
  form->addRow(QString(), meshInfo_);
  form->addRow(tr("Id:"), idEdit_);
  form->addRow(tr("Name:"), nameEdit_);
  form->addRow(tr("Units:"), units_);
  form->addRow(tr("Symmetry:"), symmetry_);
  form->addRow(QString(), bake_);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(progressText_);
  layout->addWidget(progress_);
  layout->addWidget(error_);
  layout->addStretch(1);
  layout->addWidget(buttons_);
  setMinimumWidth(520);

  connect(browse, &QPushButton::clicked, this, &AddObjectDialog::browse);
  connect(meshEdit_, &QLineEdit::editingFinished, this, [this] {
    if (!inspection_ || QString::fromStdString(inspection_->file.string()) != meshEdit_->text()) setMeshFile(meshEdit_->text());
  });
  connect(idEdit_, &QLineEdit::textChanged, this, &AddObjectDialog::updateOk);
  connect(nameEdit_, &QLineEdit::textChanged, this, &AddObjectDialog::updateOk);
  connect(units_, &QComboBox::currentIndexChanged, this, &AddObjectDialog::showMeshInfo);
  connect(buttons_, &QDialogButtonBox::accepted, this, &AddObjectDialog::accept);
  connect(buttons_, &QDialogButtonBox::rejected, this, &AddObjectDialog::reject);
  connect(inspectWatcher_, &QFutureWatcherBase::finished, this, &AddObjectDialog::inspectionDone);
  connect(workWatcher_, &QFutureWatcherBase::finished, this, &AddObjectDialog::workDone);
  connect(workWatcher_, &QFutureWatcherBase::progressTextChanged, progressText_, &QLabel::setText);
  // Progress 1 means "registered": the chooser can show it while the bake goes on.
  connect(workWatcher_, &QFutureWatcherBase::progressValueChanged, this, [this](int value) {
    if (value >= 1 && !addedEmitted_) {
      addedEmitted_ = true;
      emit objectAdded(idEdit_->text());
    }
  });
  updateOk();
}

AddObjectDialog::~AddObjectDialog() { cancel_->store(true); }

bool AddObjectDialog::busy() const { return inspectWatcher_->isRunning() || workWatcher_->isRunning(); }

std::optional<objects::Units> AddObjectDialog::selectedUnits() const {
  return objects::parseUnits(units_->currentData().toString().toStdString());
}

void AddObjectDialog::browse() {
  const QString file = QFileDialog::getOpenFileName(
      this, tr("Object mesh"), QFileInfo(meshEdit_->text()).absolutePath(),
      tr("Meshes (*.obj *.ply *.stl *.off *.glb *.gltf *.fbx *.dae *.3ds);;All files (*)"));
  if (!file.isEmpty()) setMeshFile(file);
}

void AddObjectDialog::setMeshFile(const QString& file) {
  meshEdit_->setText(file);
  inspection_.reset();
  error_->setVisible(false);
  if (file.isEmpty()) return;
  const QString stem = QFileInfo(file).completeBaseName();
  if (nameEdit_->text().isEmpty()) nameEdit_->setText(stem);
  if (idEdit_->text().isEmpty()) idEdit_->setText(QString(stem).replace(QRegularExpression("[^A-Za-z0-9_.-]"), "_"));
  meshInfo_->setText(tr("Reading %1 ...").arg(QFileInfo(file).fileName()));
  // A scanned mesh can take seconds to read: off the UI thread.
  const fs::path path = file.toStdString();
  inspectWatcher_->setFuture(QtConcurrent::run([path]() -> Inspected {
    try {
      return {objects::inspectMesh(path), {}};
    } catch (const std::exception& e) {
      return {std::nullopt, QString::fromStdString(e.what())};
    }
  }));
  updateOk();
}

void AddObjectDialog::inspectionDone() {
  const Inspected result = inspectWatcher_->result();
  if (!result.mesh || QString::fromStdString(result.mesh->file.string()) != meshEdit_->text()) {
    if (!result.mesh) {
      meshInfo_->setText(tr("Not a mesh this tool can read."));
      showError(result.error);
    }
    updateOk();
    return;
  }
  inspection_ = result.mesh;
  const QSignalBlocker block(units_);
  units_->setCurrentIndex(units_->findData(QString(objects::unitsName(inspection_->proposal.units))));
  showMeshInfo();
  updateOk();
}

// The extent in the file's units with the guess, and what the chosen units make of it: a
// wrong choice shows as an 18 m mug.
void AddObjectDialog::showMeshInfo() {
  if (!inspection_ || !selectedUnits()) return;
  const auto& p = inspection_->proposal;
  const QLocale locale;
  const QString looks = p.units == objects::Units::Millimetres ? tr("looks like mm") : tr("looks like metres");
  meshInfo_->setText(tr("%1 vertices, %2 triangles; largest extent %3: %4.\nIn %5 it is %6 across.")
                         .arg(locale.toString(inspection_->vertices), locale.toString(inspection_->faces))
                         .arg(p.extent, 0, 'g', 4)
                         .arg(looks, units_->currentText(), sizeText(p.extent * objects::unitsScale(*selectedUnits()))));
}

void AddObjectDialog::updateOk() {
  const bool ok = inspection_ && !idEdit_->text().isEmpty() && !nameEdit_->text().trimmed().isEmpty() && !workWatcher_->isRunning();
  buttons_->button(QDialogButtonBox::Ok)->setEnabled(ok);
}

void AddObjectDialog::showError(const QString& text) {
  error_->setText(text);
  error_->setVisible(!text.isEmpty());
}

void AddObjectDialog::setWorking(bool on, const QString& text) {
  progress_->setVisible(on);
  progressText_->setVisible(on);
  progressText_->setText(text);
  // The bake reports no fraction: a moving bar says it is alive.
  progress_->setRange(0, 0);
  for (QWidget* w : std::initializer_list<QWidget*>{meshEdit_, idEdit_, nameEdit_, units_, symmetry_, bake_}) w->setEnabled(!on);
  updateOk();
}

void AddObjectDialog::accept() {
  if (!inspection_ || workWatcher_->isRunning()) return;
  showError({});
  cancel_->store(false);
  auto record = objects::recordForMesh(inspection_->file, idEdit_->text().toStdString(),
                                       nameEdit_->text().trimmed().toStdString(), *selectedUnits());
  record.symmetry = objects::parseSymmetry(symmetry_->currentData().toString().toStdString());
  const fs::path registryFile = registryFile_, cacheDir = sdfCacheDir_;
  const bool bake = bake_->isChecked();
  const auto cancel = cancel_;
  const QString bakingText = tr("Registered. Baking the signed distance field ..."), doneText = tr("Done.");
  const QString bakeFailed = tr("Registered, but its SDF could not be baked: %1");
  addedEmitted_ = false;
  workWatcher_->setFuture(QtConcurrent::run([record, registryFile, cacheDir, bake, cancel, bakingText, doneText, bakeFailed](QPromise<Outcome>& promise) {
    Outcome out;
    out.id = QString::fromStdString(record.id);
    promise.setProgressRange(0, 2);
    try {
      objects::ObjectRegistry registry(registryFile, kBusyTimeout);
      if (cancel->load()) return;
      registry.add(record);
      out.registered = true;
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
      promise.addResult(out);
      return;
    }
    promise.setProgressValueAndText(1, bakingText);
    if (bake) {
      try {
        const auto baked = objects::bakeObjectSdf(record, {}, *cancel, cacheDir);
        out.baked = !baked.cancelled;
        out.cacheFile = QString::fromStdString(baked.cache_file.string());
      } catch (const std::exception& e) {
        out.error = bakeFailed.arg(QString::fromStdString(e.what()));
      }
    }
    promise.setProgressValueAndText(2, doneText);
    promise.addResult(out);
  }));
  setWorking(true, tr("Registering in %1 ...").arg(QString::fromStdString(registryFile_.string())));
}

void AddObjectDialog::workDone() {
  setWorking(false);
  if (workWatcher_->future().resultCount() == 0) return;  // cancelled before registering
  const Outcome out = workWatcher_->result();
  if (out.registered && !addedEmitted_) {
    addedEmitted_ = true;
    emit objectAdded(out.id);
  }
  if (out.baked) emit sdfBaked(out.id, out.cacheFile);
  if (!out.error.isEmpty()) {
    showError(out.error);
    if (out.registered) buttons_->button(QDialogButtonBox::Ok)->setEnabled(false);  // registering again would fail
    return;
  }
  QDialog::accept();
}

void AddObjectDialog::reject() {
  // A bake under way finishes on its own (its grid is cached for the stages); nothing waits.
  cancel_->store(true);
  QDialog::reject();
}

}  // namespace hocap::views
