#include "object_picker.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListView>
#include <QPushButton>
#include <QVBoxLayout>

#include "add_object_dialog.h"
#include "object_list_model.h"
#include "objects/object_import.h"

namespace hocap::views {

ObjectPicker::ObjectPicker(objects::ObjectRegistry& registry, QWidget* parent)
    : QWidget(parent), registry_(registry), model_(new ObjectListModel(this)), sdfCacheDir_(objects::defaultSdfCacheDir()) {
  search_ = new QLineEdit(this);
  search_->setObjectName("search");
  search_->setPlaceholderText(tr("Search by id or name"));
  search_->setClearButtonEnabled(true);
  list_ = new QListView(this);
  list_->setObjectName("objects");
  list_->setModel(model_);
  list_->setUniformItemSizes(true);  // 64+ rows of one line: no per-row measuring
  list_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  list_->setAlternatingRowColors(true);
  status_ = new QLabel(this);
  status_->setObjectName("status");
  status_->setWordWrap(true);
  newButton_ = new QPushButton(tr("New object..."), this);
  newButton_->setObjectName("newObject");

  auto* bottom = new QHBoxLayout;
  bottom->addWidget(status_, 1);
  bottom->addWidget(newButton_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(search_);
  layout->addWidget(list_, 1);
  layout->addLayout(bottom);

  connect(search_, &QLineEdit::textChanged, this, &ObjectPicker::refresh);
  // Enter in the search field chooses the highlighted (or only) match: type, Enter, done.
  connect(search_, &QLineEdit::returnPressed, this, &ObjectPicker::chooseCurrent);
  connect(list_, &QListView::activated, this, [this](const QModelIndex& index) {
    emit objectChosen(index.data(ObjectListModel::IdRole).toString());
  });
  connect(newButton_, &QPushButton::clicked, this, &ObjectPicker::openAddDialog);
  refresh();
}

QString ObjectPicker::filterText() const { return search_->text(); }

void ObjectPicker::setFilterText(const QString& text) { search_->setText(text); }

void ObjectPicker::refresh() {
  const QString keep = list_->currentIndex().data(ObjectListModel::IdRole).toString();
  try {
    model_->setRows(registry_.search(search_->text().trimmed().toStdString()));
    const int n = model_->rowCount();
    status_->setStyleSheet({});
    status_->setText(n == 1 ? tr("1 object") : tr("%1 objects").arg(n));
  } catch (const objects::RegistryError& e) {
    // Readers do not wait for writers under WAL, so this is a broken file rather than a busy one.
    model_->setRows({});
    status_->setStyleSheet("color: #b00020;");
    status_->setText(QString::fromStdString(e.what()));
  }
  if (model_->rowCount() > 0) {
    const int row = model_->rowOf(keep);
    list_->setCurrentIndex(model_->index(row >= 0 ? row : 0));
  }
}

void ObjectPicker::chooseCurrent() {
  const QModelIndex index = list_->currentIndex();
  if (index.isValid()) emit objectChosen(index.data(ObjectListModel::IdRole).toString());
}

void ObjectPicker::select(const QString& id) {
  const int row = model_->rowOf(id);
  if (row >= 0) list_->setCurrentIndex(model_->index(row));
}

void ObjectPicker::openAddDialog() {
  auto* dialog = new AddObjectDialog(registry_.file(), this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->setSdfCacheDir(sdfCacheDir_);
  connect(dialog, &AddObjectDialog::objectAdded, this, [this](const QString& id) {
    search_->clear();
    refresh();
    select(id);
    emit objectChosen(id);
  });
  // Whatever happened (cancelled mid-way, another process added objects meanwhile): read again.
  connect(dialog, &QDialog::finished, this, &ObjectPicker::refresh);
  dialog->open();
}

}  // namespace hocap::views
