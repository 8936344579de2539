#include "pipeline_panel.h"
#include "pipeline/stage_names.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFontDatabase>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPainter>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QSplitter>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <thread>

#include "io/sequence.h"
#include "pipeline/runner.h"
#include "pipeline/stage_params.h"

namespace hocap::views {
namespace {

enum Column { kStage, kState, kProgress, kElapsed, kRemaining, kColumns };

// A small filled dot: state colours read faster than a style's icons, and look the same on
// every platform theme.
QIcon dot(const QColor& colour) {
  QPixmap pm(12, 12);
  pm.fill(Qt::transparent);
  QPainter p(&pm);
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(colour.darker(130));
  p.setBrush(colour);
  p.drawEllipse(QRectF(1.5, 1.5, 9, 9));
  return QIcon(pm);
}

QColor stateColour(pipeline::StageState s) {
  switch (s) {
    case pipeline::StageState::Waiting: return {190, 190, 190};
    case pipeline::StageState::Running: return {40, 120, 230};
    case pipeline::StageState::Done: return {46, 160, 80};
    case pipeline::StageState::Failed: return {210, 45, 40};
    case pipeline::StageState::Cancelled: return {235, 150, 30};
    case pipeline::StageState::Skipped: return {225, 225, 225};
  }
  return Qt::gray;
}

QString duration(double s) {
  if (s < 60) return QStringLiteral("%1 s").arg(s, 0, 'f', 1);
  const auto total = static_cast<long long>(std::lround(s));
  return QStringLiteral("%1:%2").arg(total / 60).arg(total % 60, 2, 10, QLatin1Char('0'));
}

// Numbers in their shortest form (0.001, not 0.001000): the defaults are small weights in
// metres, and a fixed number of decimals either hides them or pads them with zeros.
class CompactDoubleSpinBox : public QDoubleSpinBox {
 public:
  using QDoubleSpinBox::QDoubleSpinBox;
  QString textFromValue(double v) const override { return QString::number(v, 'g', 7); }
  double valueFromText(const QString& text) const override { return locale().toDouble(text.trimmed().remove(suffix())); }
  QValidator::State validate(QString& text, int&) const override {
    bool ok = false;
    QString t = text.trimmed();
    t.remove(suffix());
    if (t.isEmpty() || t == QLatin1String("-") || t.endsWith(QLatin1Char('e'))) return QValidator::Intermediate;
    locale().toDouble(t, &ok);
    return ok ? QValidator::Acceptable : QValidator::Invalid;
  }
};

QString fieldName(const pipeline::ParamSpec& s) { return QString::fromStdString("param:" + s.stage + "." + s.key); }

// A field's value as the stage would get it; null for a widget that is not a parameter field.
nlohmann::json fieldValue(const QWidget* field) {
  if (auto* c = qobject_cast<const QComboBox*>(field)) return c->currentText().toStdString();
  if (auto* i = qobject_cast<const QSpinBox*>(field)) return i->value();
  if (auto* d = qobject_cast<const QDoubleSpinBox*>(field)) return d->value();
  return nullptr;
}

bool isDefault(const pipeline::ParamSpec& spec, const nlohmann::json& v) {
  if (!v.is_number()) return v == spec.value;
  return std::abs(v.get<double>() - spec.value.get<double>()) <= 1e-12 * std::max(1.0, std::abs(spec.value.get<double>()));
}

}  // namespace

PipelinePanel::PipelinePanel(QWidget* parent) : QWidget(parent) {
  title_ = new QLabel(tr("No sequence"), this);
  QFont bold = title_->font();
  bold.setBold(true);
  title_->setFont(bold);

  stages_ = new QTreeWidget(this);
  stages_->setObjectName(QStringLiteral("stages"));
  stages_->setColumnCount(kColumns);
  stages_->setHeaderLabels({tr("Stage"), tr("State"), tr("Progress"), tr("Elapsed"), tr("Remaining")});
  stages_->setRootIsDecorated(false);
  stages_->setUniformRowHeights(true);
  stages_->setSelectionMode(QAbstractItemView::SingleSelection);
  stages_->header()->setStretchLastSection(false);
  stages_->header()->setSectionResizeMode(kProgress, QHeaderView::Stretch);
  for (const int c : {kStage, kState, kElapsed, kRemaining}) stages_->header()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  buildStageRows();
  connect(stages_, &QTreeWidget::currentItemChanged, this, [this] { updateButtons(); });

  range_ = new QLabel(this);
  range_->setObjectName(QStringLiteral("range"));
  range_->setWordWrap(true);

  runAll_ = new QPushButton(tr("Run all"), this);
  runAll_->setObjectName(QStringLiteral("runAll"));
  runAll_->setToolTip(tr("Run the checked stages on every frame"));
  runFrom_ = new QPushButton(tr("Run from selected stage"), this);
  runFrom_->setObjectName(QStringLiteral("runFrom"));
  runFrom_->setToolTip(tr("Run the selected stage and the checked stages after it, on every frame"));
  runRange_ = new QPushButton(tr("Run on range"), this);
  runRange_->setObjectName(QStringLiteral("runRange"));
  runRange_->setToolTip(tr("Run the checked stages on the frames selected on the timeline only"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("cancel"));
  cancel_->setToolTip(tr("Stop the running stage at its next frame; nothing of it is written, earlier results stay"));
  connect(runAll_, &QPushButton::clicked, this, &PipelinePanel::runAll);
  connect(runFrom_, &QPushButton::clicked, this, &PipelinePanel::runFromSelected);
  connect(runRange_, &QPushButton::clicked, this, &PipelinePanel::runOnRange);
  connect(cancel_, &QPushButton::clicked, this, &PipelinePanel::cancel);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(runAll_);
  buttons->addWidget(runFrom_);
  buttons->addWidget(runRange_);
  buttons->addStretch(1);
  buttons->addWidget(cancel_);

  // Parameters: one section per stage, in pipeline order, scrolled when the dock is short.
  auto* paramsGroup = new QGroupBox(tr("Parameters"), this);
  auto* paramsLayout = new QVBoxLayout(paramsGroup);
  auto* scroll = new QScrollArea(paramsGroup);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  paramsBox_ = new QWidget(scroll);
  auto* form = new QFormLayout(paramsBox_);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  buildParamFields(form);
  scroll->setWidget(paramsBox_);
  paramsLayout->addWidget(scroll);
  reset_ = new QPushButton(tr("Reset to defaults"), paramsGroup);
  reset_->setObjectName(QStringLiteral("resetParams"));
  connect(reset_, &QPushButton::clicked, this, &PipelinePanel::resetParams);
  auto* resetRow = new QHBoxLayout;
  resetRow->addStretch(1);
  resetRow->addWidget(reset_);
  paramsLayout->addLayout(resetRow);

  auto* settingsBox = buildSettingsBox();

  log_ = new QPlainTextEdit(this);
  log_->setObjectName(QStringLiteral("log"));
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  log_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  log_->setPlaceholderText(tr("The run's log: stage starts and ends, per-frame failures, errors"));

  auto* top = new QWidget(this);
  auto* topLayout = new QVBoxLayout(top);
  topLayout->setContentsMargins(0, 0, 0, 0);
  topLayout->addWidget(title_);
  topLayout->addWidget(stages_, 1);
  topLayout->addWidget(range_);
  topLayout->addLayout(buttons);

  auto* split = new QSplitter(Qt::Vertical, this);
  // The run settings in a pane of their own: the stage list keeps its height above them.
  split->addWidget(top);
  split->addWidget(settingsBox);
  split->addWidget(paramsGroup);
  split->addWidget(log_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 0);
  split->setStretchFactor(2, 2);
  split->setStretchFactor(3, 2);
  split->setChildrenCollapsible(false);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(split);

  poll_ = new QTimer(this);
  poll_->setInterval(100);  // ~10 Hz: smooth enough for a bar, nothing for the UI thread
  connect(poll_, &QTimer::timeout, this, &PipelinePanel::poll);
  updateRangeLabel();
  updateButtons();
}

PipelinePanel::~PipelinePanel() = default;

void PipelinePanel::buildStageRows() {
  const auto all = pipeline::parseStageList("all");
  for (const auto& name : pipeline::stageOrder()) {
    if (!pipeline::makeStage(name)) continue;  // not built in this version
    auto* item = new QTreeWidgetItem(stages_);
    item->setText(kStage, QString::fromStdString(name));
    item->setData(kStage, Qt::UserRole, QString::fromStdString(name));
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    const bool inAll = std::find(all.begin(), all.end(), name) != all.end();
    item->setCheckState(kStage, inAll ? Qt::Checked : Qt::Unchecked);
    item->setIcon(kState, dot(stateColour(pipeline::StageState::Waiting)));
    item->setText(kState, QStringLiteral("\u2014"));
    auto* bar = new QProgressBar(stages_);
    bar->setRange(0, 1000);
    bar->setValue(0);
    bar->setTextVisible(true);
    bar->setFormat(QString());
    bar->setMaximumHeight(16);
    bar->setMinimumWidth(90);
    bar->setObjectName(QString::fromStdString("progress:" + name));
    stages_->setItemWidget(item, kProgress, bar);
  }
}

void PipelinePanel::buildParamFields(QFormLayout* form) {
  std::string lastStage;
  for (const auto& spec : pipeline::stageParamSpecs()) {
    if (spec.stage != lastStage) {
      auto* header = new QLabel(QStringLiteral("<b>%1</b>").arg(QString::fromStdString(spec.stage)), paramsBox_);
      header->setContentsMargins(0, lastStage.empty() ? 0 : 6, 0, 0);
      form->addRow(header);
      lastStage = spec.stage;
    }
    const QString unit = spec.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(spec.unit);
    QWidget* field = nullptr;
    if (!spec.choices.empty()) {
      auto* combo = new QComboBox(paramsBox_);
      for (const auto& c : spec.choices) combo->addItem(QString::fromStdString(c));
      combo->setCurrentText(QString::fromStdString(spec.value.get<std::string>()));
      field = combo;
    } else if (spec.value.is_number_integer()) {
      auto* box = new QSpinBox(paramsBox_);
      box->setRange(static_cast<int>(spec.min), static_cast<int>(spec.max));
      box->setValue(spec.value.get<int>());
      box->setSuffix(unit);
      field = box;
    } else {
      auto* box = new CompactDoubleSpinBox(paramsBox_);
      box->setDecimals(8);
      box->setRange(spec.min, spec.max);
      box->setStepType(QAbstractSpinBox::AdaptiveDecimalStepType);
      box->setValue(spec.value.get<double>());
      box->setSuffix(unit);
      field = box;
    }
    field->setObjectName(fieldName(spec));
    field->setToolTip(QString::fromStdString(spec.help + "\n" + spec.stage + "." + spec.key + ", default " + spec.value.dump()));
    auto* label = new QLabel(QString::fromStdString(spec.label), paramsBox_);
    label->setObjectName(QStringLiteral("label:") + fieldName(spec));
    label->setToolTip(field->toolTip());
    form->addRow(label, field);
    // A changed parameter shows as such (bold, with the default beside it), so that a range
    // re-run with a stronger smoothing is not silently carried into the next run all.
    const auto mark = [label, field, spec] {
      const bool changed = !isDefault(spec, fieldValue(field));
      label->setProperty("changed", changed);
      label->setText(changed ? QStringLiteral("<b>%1</b> <span style='color:gray'>(default %2)</span>")
                                   .arg(QString::fromStdString(spec.label).toHtmlEscaped(), QString::fromStdString(spec.value.dump()))
                             : QString::fromStdString(spec.label));
    };
    if (auto* c = qobject_cast<QComboBox*>(field)) connect(c, &QComboBox::currentTextChanged, label, mark);
    else if (auto* i = qobject_cast<QSpinBox*>(field)) connect(i, &QSpinBox::valueChanged, label, mark);
    else if (auto* d = qobject_cast<QDoubleSpinBox*>(field)) connect(d, &QDoubleSpinBox::valueChanged, label, mark);
  }
  if (lastStage.empty()) form->addRow(new QLabel(tr("No stage has parameters to change."), paramsBox_));
}

void PipelinePanel::setSequence(const io::Sequence* sequence, const std::filesystem::path& root) {
  if (isRunning()) cancel();
  job_.reset();  // the old job read the old sequence
  sequence_ = sequence;
  root_ = root;
  rangeBegin_ = rangeEnd_ = 0;
  if (sequence_) {
    title_->setText(tr("%1 \u00b7 %2 frames").arg(QString::fromStdString(sequence_->folder.filename().string())).arg(sequence_->numFrames()));
    // A recording without a HoloLens has nothing for its stage to refine (as `hocap run all`).
    if (!sequence_->hololens) setStageChecked(pipeline::stage::kHololens, false);
  } else {
    title_->setText(tr("No sequence"));
  }
  updateRangeLabel();
  updateButtons();
}

void PipelinePanel::setManoDir(const std::filesystem::path& dir) { settings_.mano_dir = dir; }
void PipelinePanel::setCacheDir(const std::filesystem::path& dir) { settings_.cache_dir = dir; }

QWidget* PipelinePanel::buildSettingsBox() {
  auto* box = new QGroupBox(tr("Run settings"), this);
  auto* form = new QFormLayout(box);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  masks_ = new QComboBox(box);
  masks_->setObjectName(QStringLiteral("masks"));
  masks_->addItems({QStringLiteral("auto"), QStringLiteral("sam2"), QStringLiteral("studio")});
  masks_->setToolTip(tr("Masks the stages after segment read: auto (sam2/ if it exists, else studio/), sam2 or studio (as --masks)"));
  redetect_ = new QCheckBox(tr("Detect again where imported results exist"), box);
  redetect_->setObjectName(QStringLiteral("redetect"));
  overwrite_ = new QCheckBox(tr("Labels may replace existing annotations (old ones backed up)"), box);
  overwrite_->setObjectName(QStringLiteral("overwrite"));
  handWindow_ = new QSpinBox(box);
  handWindow_->setObjectName(QStringLiteral("handWindow"));
  handWindow_->setRange(0, 30);
  handWindow_->setSpecialValueText(tr("off"));
  handWindow_->setSuffix(tr(" frames"));
  handWindow_->setToolTip(tr("hand-fit: fit each frame again tied to the mean pose of \u00b1N frames (as --hand-window)"));
  workers_ = new QLabel(box);
  workers_->setObjectName(QStringLiteral("workers"));
  workers_->setWordWrap(true);
  workers_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addRow(tr("Masks"), masks_);
  form->addRow(redetect_);
  form->addRow(overwrite_);
  form->addRow(tr("Hand window"), handWindow_);
  form->addRow(tr("Models"), workers_);
  showSettings();
  return box;
}

// The settings that have no field of their own (workers, registry, MANO) as one line each:
// which models do a stage's job decides its results, so it is shown where the run starts.
void PipelinePanel::showSettings() {
  masks_->setCurrentText(QString::fromStdString(settings_.masks));
  redetect_->setChecked(settings_.redetect);
  overwrite_->setChecked(settings_.overwrite);
  handWindow_->setValue(settings_.hand_window);
  QStringList lines;
  for (const auto& w : settings_.workers) lines << tr("worker %1").arg(QString::fromStdString(w));
  if (lines.isEmpty()) lines << tr("built-in methods (no worker)");
  lines << tr("registry: %1").arg(settings_.registry.empty() ? tr("the default") : QString::fromStdString(settings_.registry.string()));
  if (!settings_.mano_dir.empty()) lines << tr("MANO: %1").arg(QString::fromStdString(settings_.mano_dir.string()));
  workers_->setText(lines.join(QLatin1Char('\n')));
}

void PipelinePanel::setRunSettings(const pipeline::RunRequest& request) {
  settings_ = request;
  for (const auto& [stage, keys] : request.params.items())
    for (const auto& [key, value] : keys.items()) setParam(stage, key, value);
  showSettings();
}

pipeline::RunRequest PipelinePanel::runSettings() const {
  pipeline::RunRequest r = settings_;
  r.masks = masks_->currentText().toStdString();
  r.redetect = redetect_->isChecked();
  r.overwrite = overwrite_->isChecked();
  r.hand_window = handWindow_->value();
  r.params = params();
  return r;
}

std::vector<std::string> PipelinePanel::checkedStages() const {
  std::vector<std::string> out;
  for (int i = 0; i < stages_->topLevelItemCount(); ++i) {
    const auto* item = stages_->topLevelItem(i);
    if (item->checkState(kStage) == Qt::Checked) out.push_back(item->data(kStage, Qt::UserRole).toString().toStdString());
  }
  return out;
}

std::string PipelinePanel::selectedStage() const {
  const auto* item = stages_->currentItem();
  return item ? item->data(kStage, Qt::UserRole).toString().toStdString() : std::string();
}

void PipelinePanel::setStageChecked(const std::string& stage, bool on) {
  for (int i = 0; i < stages_->topLevelItemCount(); ++i)
    if (auto* item = stages_->topLevelItem(i); item->data(kStage, Qt::UserRole).toString().toStdString() == stage)
      item->setCheckState(kStage, on ? Qt::Checked : Qt::Unchecked);
}

void PipelinePanel::selectStage(const std::string& stage) {
  for (int i = 0; i < stages_->topLevelItemCount(); ++i)
    if (auto* item = stages_->topLevelItem(i); item->data(kStage, Qt::UserRole).toString().toStdString() == stage)
      stages_->setCurrentItem(item);
}

nlohmann::json PipelinePanel::params() const {
  // Only what differs from the defaults: the same overrides `hocap run --param` would carry, so
  // run.json shows what the user changed.
  nlohmann::json out = nlohmann::json::object();
  for (const auto& spec : pipeline::stageParamSpecs()) {
    const auto v = fieldValue(paramsBox_->findChild<QWidget*>(fieldName(spec)));
    if (!v.is_null() && !isDefault(spec, v)) out[spec.stage][spec.key] = v;
  }
  return out;
}

void PipelinePanel::setParam(const std::string& stage, const std::string& key, const nlohmann::json& value) {
  for (const auto& spec : pipeline::stageParamSpecs(stage)) {
    if (spec.key != key) continue;
    auto* field = paramsBox_->findChild<QWidget*>(fieldName(spec));
    if (auto* c = qobject_cast<QComboBox*>(field)) c->setCurrentText(QString::fromStdString(value.get<std::string>()));
    else if (auto* i = qobject_cast<QSpinBox*>(field)) i->setValue(value.get<int>());
    else if (auto* d = qobject_cast<QDoubleSpinBox*>(field)) d->setValue(value.get<double>());
  }
}

void PipelinePanel::resetParams() {
  for (const auto& spec : pipeline::stageParamSpecs()) setParam(spec.stage, spec.key, spec.value);
}

bool PipelinePanel::isRunning() const { return job_ && !job_->finished(); }

void PipelinePanel::setRange(int begin, int end) {
  const int n = sequence_ ? sequence_->numFrames() : std::max(begin, end);
  rangeBegin_ = std::clamp(std::min(begin, end), 0, n);
  rangeEnd_ = std::clamp(std::max(begin, end), 0, n);
  updateRangeLabel();
  updateButtons();
}

void PipelinePanel::clearRange() { setRange(0, 0); }

void PipelinePanel::runStages(const std::vector<std::string>& stages, int begin, int end) {
  if (!sequence_) return;
  start(stages, {std::max(0, begin), std::min(end, sequence_->numFrames())});
}

void PipelinePanel::runAll() {
  if (sequence_) start(checkedStages(), pipeline::FrameRange::all(sequence_->numFrames()));
}

void PipelinePanel::runFromSelected() {
  const std::string from = selectedStage();
  if (!sequence_ || from.empty()) return;
  const auto checked = checkedStages();
  std::vector<std::string> stages;
  for (const auto& s : pipeline::stagesFrom(from))
    if (s == from || std::find(checked.begin(), checked.end(), s) != checked.end()) stages.push_back(s);
  start(stages, pipeline::FrameRange::all(sequence_->numFrames()));
}

void PipelinePanel::runOnRange() {
  if (sequence_ && hasRange()) start(checkedStages(), {rangeBegin_, rangeEnd_});
}

void PipelinePanel::cancel() {
  if (isRunning()) job_->cancel();
}

void PipelinePanel::start(const std::vector<std::string>& stages, pipeline::FrameRange frames) {
  if (!sequence_ || isRunning()) return;
  if (stages.empty()) {
    appendLog(tr("Nothing to run: check at least one stage."));
    return;
  }
  // The request `hocap run` would get for the same run: one makeContext for both.
  pipeline::RunRequest request = runSettings();
  request.stages.clear();
  for (const auto& st : stages) request.stages += (request.stages.empty() ? "" : ",") + st;
  request.frames = std::to_string(frames.begin) + ":" + std::to_string(frames.end);
  if (root_ != sequence_->folder) request.workspace = root_;
  pipeline::StageContext ctx;
  try {
    ctx = pipeline::makeContext(*sequence_, request);
  } catch (const std::exception& e) {
    appendLog(tr("Not started: %1").arg(QString::fromStdString(e.what())));
    return;
  }
  job_ = std::make_unique<pipeline::PipelineJob>(stages, std::move(ctx));
  lastStates_.assign(stages.size(), pipeline::StageState::Waiting);
  logShown_ = 0;
  reportedEnd_ = false;
  // Rows outside this run are greyed; the run's own start as waiting.
  for (int i = 0; i < stages_->topLevelItemCount(); ++i) {
    auto* item = stages_->topLevelItem(i);
    const bool inRun = std::find(stages.begin(), stages.end(), item->data(kStage, Qt::UserRole).toString().toStdString()) != stages.end();
    item->setIcon(kState, dot(stateColour(pipeline::StageState::Waiting)));
    item->setText(kState, inRun ? tr("waiting") : QStringLiteral("\u2014"));
    for (const int c : {kElapsed, kRemaining}) item->setText(c, QString());
    for (int c = 0; c < kColumns; ++c) item->setForeground(c, inRun ? palette().text() : palette().placeholderText());
    auto* bar = static_cast<QProgressBar*>(stages_->itemWidget(item, kProgress));
    bar->setValue(0);
    bar->setFormat(QString());
    bar->setEnabled(inRun);
  }
  if (!params().empty()) appendLog(tr("parameters: %1").arg(QString::fromStdString(params().dump())));
  // Before the thread starts: whoever keeps an undo step of the run captures the files first.
  emit aboutToRun(stages, frames.begin, frames.end);
  job_->start();
  poll_->start();
  updateButtons();
  emit jobStarted();
  poll();
}

void PipelinePanel::poll() {
  if (!job_) return;
  const auto snap = job_->snapshot();
  for (; logShown_ < snap.log.size(); ++logShown_)
    appendLog(QString::fromStdString(snap.log[logShown_].time + "  " + snap.log[logShown_].text));
  for (std::size_t i = 0; i < snap.stages.size(); ++i) {
    const auto& st = snap.stages[i];
    const auto found = stages_->findItems(QString::fromStdString(st.stage), Qt::MatchExactly, kStage);
    if (found.isEmpty()) continue;
    auto* item = found.front();
    item->setIcon(kState, dot(stateColour(st.state)));
    item->setText(kState, QString::fromStdString(pipeline::stateName(st.state)));
    if (st.state == pipeline::StageState::Failed) item->setToolTip(kState, QString::fromStdString(st.result.error));
    auto* bar = static_cast<QProgressBar*>(stages_->itemWidget(item, kProgress));
    if (st.total > 0) {
      bar->setValue(static_cast<int>(1000LL * std::clamp(st.done, 0, st.total) / st.total));
      // The step's words fit the bar or are cut with an ellipsis (whole in the tooltip): a wrapped
      // text inside a 16 px bar is unreadable.
      const QString full = QStringLiteral("%1 / %2  %3").arg(st.done).arg(st.total).arg(QString::fromStdString(st.what));
      bar->setFormat(bar->fontMetrics().elidedText(full, Qt::ElideRight, std::max(40, bar->width() - 8)));
      bar->setToolTip(full);
    }
    if (st.state == pipeline::StageState::Done) {
      bar->setValue(bar->maximum());
      if (st.total <= 0) bar->setFormat(tr("done"));
    }
    const bool started = st.state != pipeline::StageState::Waiting && st.state != pipeline::StageState::Skipped;
    item->setText(kElapsed, started ? duration(st.elapsed_s) : QString());
    item->setText(kRemaining, st.state == pipeline::StageState::Running && st.remaining_s ? QStringLiteral("~") + duration(*st.remaining_s)
                                                                                         : QString());
    const bool wasEnded = lastStates_[i] == pipeline::StageState::Done || lastStates_[i] == pipeline::StageState::Failed ||
                          lastStates_[i] == pipeline::StageState::Cancelled;
    const bool ended = st.state == pipeline::StageState::Done || st.state == pipeline::StageState::Failed ||
                       st.state == pipeline::StageState::Cancelled;
    lastStates_[i] = st.state;
    if (ended && !wasEnded) emit stageFinished(QString::fromStdString(st.stage), st.state == pipeline::StageState::Done);
  }
  if (snap.finished && !reportedEnd_) {
    reportedEnd_ = true;
    poll_->stop();
    updateButtons();
    emit jobFinished(snap.ok, snap.cancelled);
  }
}

void PipelinePanel::updateButtons() {
  const bool running = isRunning();
  const bool canRun = sequence_ && !running;
  runAll_->setEnabled(canRun);
  runFrom_->setEnabled(canRun && !selectedStage().empty());
  runRange_->setEnabled(canRun && hasRange());
  runRange_->setText(hasRange() ? tr("Run on range %1:%2").arg(rangeBegin_).arg(rangeEnd_) : tr("Run on range"));
  runFrom_->setText(selectedStage().empty() ? tr("Run from selected stage")
                                            : tr("Run from %1").arg(QString::fromStdString(selectedStage())));
  cancel_->setEnabled(running);
  paramsBox_->setEnabled(!running);
  reset_->setEnabled(!running);
}

void PipelinePanel::updateRangeLabel() {
  if (hasRange())
    range_->setText(tr("Range: frames %1:%2 (%3 frames)").arg(rangeBegin_).arg(rangeEnd_).arg(rangeEnd_ - rangeBegin_));
  else
    range_->setText(tr("Range: none \u2014 drag across the timeline's strips to choose frames"));
}

void PipelinePanel::appendLog(const QString& line) { log_->appendPlainText(line); }

}  // namespace hocap::views
