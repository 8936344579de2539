#pragma once
// The annotation-quality report in the review window: the paper's table (mean (std) px of the
// object keypoints and of each hand's joints, per pipeline stage) against the ground truth or
// a validation label set, the error histograms of the chosen stage, and its worst images, one
// double-click away from their frame in the feeds.
#include <QWidget>
#include <array>
#include <string>
#include <vector>

#include "eval/errors_2d.h"
#include "eval/sequence_evaluation.h"

class QLabel;
class QTableWidget;
class QTreeWidget;

namespace hocap::views {

// Three histograms (object, left hand, right hand) of one stage's px errors, shared bins.
class ErrorHistogram : public QWidget {
  Q_OBJECT
 public:
  explicit ErrorHistogram(QWidget* parent = nullptr);
  void setValues(std::array<std::vector<double>, 3> values, const QString& title);
  QSize sizeHint() const override { return {420, 200}; }
  const std::array<std::vector<double>, 3>& values() const { return values_; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::array<std::vector<double>, 3> values_;
  QString title_;
};

class QualityReportView : public QWidget {
  Q_OBJECT
 public:
  explicit QualityReportView(QWidget* parent = nullptr);

  // Keeps what it shows; `serials` name the RealSense views.
  void setEvaluation(const eval::SequenceEvaluation& evaluation, std::vector<std::string> serials);
  void selectStage(int stage);  // 0 Initial, 1 SDF-refined, 2 Jointly refined
  int selectedStage() const { return stage_; }
  QTableWidget* table() const { return table_; }
  QTreeWidget* worst() const { return worst_; }
  ErrorHistogram* histogram() const { return histogram_; }

 signals:
  void imageActivated(int view, int frame);

 private:
  void showStage();

  struct Stage {
    bool present = false;
    QString label;
    std::array<std::vector<double>, 3> values;  // object, left, right
    std::vector<eval::ImageError> images;
  };
  std::vector<Stage> stages_;
  std::vector<std::string> serials_;
  int stage_ = 2;
  QLabel* title_ = nullptr;
  QTableWidget* table_ = nullptr;
  ErrorHistogram* histogram_ = nullptr;
  QTreeWidget* worst_ = nullptr;
};

}  // namespace hocap::views
