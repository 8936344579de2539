#include "problem_table_model.h"

namespace hocap::views {

ProblemTableModel::ProblemTableModel(QObject* parent) : QAbstractTableModel(parent) {}

void ProblemTableModel::setProblems(io::Problems problems) {
  beginResetModel();
  problems_ = std::move(problems);
  endResetModel();
}

int ProblemTableModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(problems_.size());
}

int ProblemTableModel::columnCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : ColumnCount; }

QVariant ProblemTableModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= rowCount()) return {};
  const auto& p = problems_[static_cast<std::size_t>(index.row())];
  if (role == Qt::DisplayRole) {
    switch (index.column()) {
      case File: return QString::fromStdString(p.file);
      case Frame: return p.frame >= 0 ? QVariant(p.frame) : QVariant(QStringLiteral("all"));
      case Message: return QString::fromStdString(p.message);
      default: return {};
    }
  }
  if (role == Qt::ToolTipRole) return QString::fromStdString(p.file + ": " + p.message);
  if (role == Qt::UserRole && index.column() == Frame) return p.frame;  // for jumping the timeline there
  return {};
}

QVariant ProblemTableModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case File: return tr("File");
    case Frame: return tr("Frame");
    case Message: return tr("Problem");
    default: return {};
  }
}

}  // namespace hocap::views
