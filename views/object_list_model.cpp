#include "object_list_model.h"

namespace hocap::views {

ObjectListModel::ObjectListModel(QObject* parent) : QAbstractListModel(parent) {}

void ObjectListModel::setRows(std::vector<objects::ObjectRecord> rows) {
  beginResetModel();
  rows_ = std::move(rows);
  endResetModel();
}

int ObjectListModel::rowOf(const QString& id) const {
  const std::string key = id.toStdString();
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (rows_[i].id == key) return static_cast<int>(i);
  return -1;
}

int ObjectListModel::rowCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : static_cast<int>(rows_.size()); }

QVariant ObjectListModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() < 0 || index.row() >= rowCount()) return {};
  const auto& r = rows_[static_cast<std::size_t>(index.row())];
  switch (role) {
    case Qt::DisplayRole:
      return QString::fromStdString(r.id + "  " + r.name);
    case IdRole:
      return QString::fromStdString(r.id);
    case NameRole:
      return QString::fromStdString(r.name);
    case Qt::ToolTipRole:
      return QStringLiteral("%1\n%2\nunits: %3")
          .arg(QString::fromStdString(r.name), QString::fromStdString(r.cleaned_mesh.string()),
               r.units_scale == 1.0 ? QStringLiteral("metres") : QStringLiteral("x %1 to metres").arg(r.units_scale));
    default:
      return {};
  }
}

}  // namespace hocap::views
