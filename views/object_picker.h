#pragma once
// The object chooser: a search field over the registry's ids and names, the matching objects,
// and "New object..." (the add-object dialog). Double-click or Enter chooses.
#include <QWidget>

#include "objects/object_registry.h"

class QLabel;
class QLineEdit;
class QListView;
class QPushButton;

namespace hocap::views {

class ObjectListModel;

class ObjectPicker : public QWidget {
  Q_OBJECT
 public:
  // `registry` is the caller's (the Session's) connection and must outlive the picker.
  explicit ObjectPicker(objects::ObjectRegistry& registry, QWidget* parent = nullptr);

  ObjectListModel* model() const { return model_; }
  QString filterText() const;
  // Where the add-object dialog caches SDF grids (default: the pipeline's cache).
  void setSdfCacheDir(const std::filesystem::path& dir) { sdfCacheDir_ = dir; }

 public slots:
  void setFilterText(const QString& text);
  // Reads the registry again (after another window or process changed it).
  void refresh();
  // Opens the add-object dialog; a registered object is selected and chosen.
  void openAddDialog();

 signals:
  void objectChosen(const QString& id);

 private:
  void chooseCurrent();
  void select(const QString& id);

  objects::ObjectRegistry& registry_;
  ObjectListModel* model_;
  QLineEdit* search_;
  QListView* list_;
  QLabel* status_;
  QPushButton* newButton_;
  std::filesystem::path sdfCacheDir_;
};

}  // namespace hocap::views
