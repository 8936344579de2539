#pragma once
// The window an annotator labels a validation set in (Validation > Label images, or
// hocap-studio --label SET): the labelling view over the registry's label set, the annotator's
// name in the title. It owns the registry connection, the session and the image source; the
// view only shows them.
#include <QMainWindow>
#include <filesystem>
#include <memory>

namespace hocap::eval {
class LabelStore;
class LabellingSession;
class LabellingSource;
}  // namespace hocap::eval
namespace hocap::objects {
class ObjectRegistry;
}
namespace hocap::views {
class LabellingView;
}

namespace hocap::studio {

class LabellingWindow : public QMainWindow {
  Q_OBJECT
 public:
  // Throws objects::RegistryError (unknown set, unreadable registry) or std::invalid_argument
  // (no annotator), naming what is wrong.
  LabellingWindow(const std::filesystem::path& registry, const QString& set, const QString& annotator, QWidget* parent = nullptr);
  ~LabellingWindow() override;

  views::LabellingView* view() const { return view_; }
  eval::LabellingSession& session() const { return *session_; }

 private:
  std::unique_ptr<objects::ObjectRegistry> registry_;
  std::unique_ptr<eval::LabelStore> store_;
  std::unique_ptr<eval::LabellingSession> session_;
  std::unique_ptr<eval::LabellingSource> source_;
  views::LabellingView* view_ = nullptr;
};

// hocap-studio --label SET: the labelling window on its own, over the user's registry; with
// `screenshot`, the window is saved as PNG once the first image shows, then it quits. Returns
// the exit code (2 with the reason on stderr when the set cannot be opened).
int runLabelling(const QString& set, const QString& annotator, const QString& screenshot);

}  // namespace hocap::studio
