#pragma once
// One annotator labelling a label set, image by image: which target the next click places,
// what is placed or said not visible, and how long each image took. Every change is written
// to the label store at once (a crash or a closed window loses at most the click in flight),
// and the GUI and the tests drive the same object.
//
// Clicks: the offered targets are the ones the annotation predicts in the image (the view
// never shows where), in a fixed order; a click places the current target and moves on to the
// next open one; "next" finishes the image and stores every offered target not placed as not
// visible (a target the annotation did not show stays unlabelled, neither seen nor unseen).
// An image whose prediction is right thus costs one click per visible target plus one.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "eval/label_store.h"

namespace hocap::eval {

enum class TargetState { Open, Placed, NotVisible };

class LabellingSession {
 public:
  // Throws objects::RegistryError for an unknown set, std::invalid_argument for no annotator.
  LabellingSession(LabelStore& store, std::string set, std::string annotator);

  const std::string& set() const { return set_; }
  const std::string& annotator() const { return annotator_; }
  const std::vector<LabelImage>& images() const { return images_; }
  // The first image this annotator has not finished, from `from` on (wrapping); nothing if all are.
  std::optional<int> firstUnfinished(int from = 0) const;

  // Starts image `index`: `targets` are the store's target ids of its recording, `offered`
  // flags the ones offered (predicted seen). Labels stored earlier for it are loaded.
  void begin(int index, std::vector<std::string> targets, std::vector<bool> offered);
  int index() const { return index_; }
  const std::vector<std::string>& targets() const { return targets_; }
  bool offered(std::size_t i) const { return showAll_ || offered_[i]; }
  void setShowAll(bool on);
  bool showAll() const { return showAll_; }
  TargetState state(std::size_t i) const { return state_[i]; }
  const std::optional<Eigen::Vector2d>& point(std::size_t i) const { return uv_[i]; }
  std::optional<std::size_t> current() const { return current_; }
  std::size_t placedCount() const;

  // `seconds`: the time spent on this image so far, stored with the label.
  void select(std::size_t i);                                  // a click on the target list
  void place(const Eigen::Vector2d& uv, double seconds);       // the current target, then the next open one
  void move(std::size_t i, const Eigen::Vector2d& uv, double seconds);  // a drag: the current target stays
  void notVisible(double seconds);                             // the current target, then the next open one
  void clear(std::size_t i);                                   // back to open, and current
  // Every offered target not placed is stored as not visible (the others stay unlabelled);
  // the image counts as finished.
  void finish(double seconds);
  bool finished() const { return finished_; }
  // The time stored for the image when it was begun (a second visit adds to it).
  double secondsBefore() const { return secondsBefore_; }

  int actions() const { return actions_; }  // clicks and keys on this image since begin
  int finishedImages() const;               // by this annotator, in the store
  double meanSecondsPerImage() const;       // over the finished images; 0 if none

 private:
  void advance();

  LabelStore& store_;
  std::string set_, annotator_;
  std::vector<LabelImage> images_;
  int index_ = -1;
  std::vector<std::string> targets_;
  std::vector<bool> offered_;
  std::vector<TargetState> state_;
  std::vector<std::optional<Eigen::Vector2d>> uv_;
  std::optional<std::size_t> current_;
  bool showAll_ = false;
  bool finished_ = false;
  int actions_ = 0;
  double secondsBefore_ = 0;
};

}  // namespace hocap::eval
