#pragma once
// The problems found in a recording (file, frame, message) as a table for the GUI's problem
// panel: the same list `hocap info` prints, so a user sees in the window what the CLI reports.
#include <QAbstractTableModel>

#include "io/problem.h"

namespace hocap::views {

class ProblemTableModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  enum Column { File, Frame, Message, ColumnCount };
  explicit ProblemTableModel(QObject* parent = nullptr);

  void setProblems(io::Problems problems);
  const io::Problems& problems() const { return problems_; }

  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

 private:
  io::Problems problems_;
};

}  // namespace hocap::views
