#pragma once
// "New object": a mesh file, an id, a name and its units (proposed from the mesh's size, with
// the extent shown so the user can judge). OK registers it and bakes its SDF grid; both run on
// a worker thread with their own registry connection, so a busy registry or a long bake never
// freezes the window, and errors stay in the dialog for another try.
#include <QDialog>
#include <QFutureWatcher>
#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>

#include "objects/object_import.h"

class QCheckBox;
class QComboBox;
class QDialogButtonBox;
class QLabel;
class QLineEdit;
class QProgressBar;

namespace hocap::views {

class AddObjectDialog : public QDialog {
  Q_OBJECT
 public:
  explicit AddObjectDialog(std::filesystem::path registryFile, QWidget* parent = nullptr);
  ~AddObjectDialog() override;

  void setSdfCacheDir(const std::filesystem::path& dir) { sdfCacheDir_ = dir; }
  // Reads the mesh in the background and preselects the proposed units.
  void setMeshFile(const QString& file);
  const std::optional<objects::MeshInspection>& inspection() const { return inspection_; }
  std::optional<objects::Units> selectedUnits() const;
  bool busy() const;

  struct Outcome {
    QString id;
    QString error;        // empty when it worked
    bool registered = false;
    bool baked = false;
    QString cacheFile;
  };

 signals:
  void objectAdded(const QString& id);   // registered (the bake may still be running)
  void sdfBaked(const QString& id, const QString& cacheFile);

 public slots:
  void accept() override;
  void reject() override;

 private:
  void browse();
  void inspectionDone();
  void showMeshInfo();
  void workDone();
  void updateOk();
  void showError(const QString& text);
  void setWorking(bool on, const QString& text = {});

  std::filesystem::path registryFile_;
  std::filesystem::path sdfCacheDir_;
  QLineEdit* meshEdit_;
  QLabel* meshInfo_;
  QLineEdit* idEdit_;
  QLineEdit* nameEdit_;
  QComboBox* units_;
  QComboBox* symmetry_;
  QCheckBox* bake_;
  QProgressBar* progress_;
  QLabel* progressText_;
  QLabel* error_;
  QDialogButtonBox* buttons_;

  struct Inspected {
    std::optional<objects::MeshInspection> mesh;
    QString error;
  };
  QFutureWatcher<Inspected>* inspectWatcher_;
  QFutureWatcher<Outcome>* workWatcher_;
  std::optional<objects::MeshInspection> inspection_;
  bool addedEmitted_ = false;
  // Shared with the worker, which may outlive a dialog closed mid-bake.
  std::shared_ptr<std::atomic<bool>> cancel_;
};

}  // namespace hocap::views
