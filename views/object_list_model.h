#pragma once
// Registry rows as a list for the object chooser: "G01_1  fruit_snacks", the id in IdRole.
// It holds a copy of the rows the picker last read; the registry stays the one owner.
#include <QAbstractListModel>
#include <vector>

#include "objects/object_registry.h"

namespace hocap::views {

class ObjectListModel : public QAbstractListModel {
  Q_OBJECT
 public:
  enum Role { IdRole = Qt::UserRole + 1, NameRole };
  explicit ObjectListModel(QObject* parent = nullptr);

  void setRows(std::vector<objects::ObjectRecord> rows);
  const std::vector<objects::ObjectRecord>& rows() const { return rows_; }
  // The row of `id`, or -1.
  int rowOf(const QString& id) const;

  int rowCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;

 private:
  std::vector<objects::ObjectRecord> rows_;
};

}  // namespace hocap::views
