#include "eval/labelling_session.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace hocap::eval {

LabellingSession::LabellingSession(LabelStore& store, std::string set, std::string annotator)
    : store_(store), set_(std::move(set)), annotator_(std::move(annotator)) {
  images_ = store_.images(set_);
  if (annotator_.empty()) throw std::invalid_argument("labelling needs an annotator's name");
}

std::optional<int> LabellingSession::firstUnfinished(int from) const {
  const auto done = store_.finishedImages(set_, annotator_);
  const int n = static_cast<int>(images_.size());
  for (int i = 0; i < n; ++i) {
    const int k = ((from + i) % n + n) % n;
    if (!done.count(k)) return k;
  }
  return std::nullopt;
}

void LabellingSession::begin(int index, std::vector<std::string> targets, std::vector<bool> offered) {
  index_ = index;
  targets_ = std::move(targets);
  offered_ = std::move(offered);
  offered_.resize(targets_.size(), false);
  state_.assign(targets_.size(), TargetState::Open);
  uv_.assign(targets_.size(), std::nullopt);
  actions_ = 0;
  const auto done = store_.finishedImages(set_, annotator_);
  finished_ = done.count(index) > 0;
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < targets_.size(); ++i) at[targets_[i]] = i;
  secondsBefore_ = finished_ ? done.at(index) : 0.0;
  for (const auto& l : store_.labels(set_, index, annotator_)) {
    secondsBefore_ = std::max(secondsBefore_, l.seconds);
    const auto it = at.find(l.target);
    if (it == at.end()) continue;
    uv_[it->second] = l.uv;
    state_[it->second] = l.uv ? TargetState::Placed : TargetState::NotVisible;
    // A target labelled earlier (an import, or "show all") is offered again, to be seen and moved.
    if (l.uv) offered_[it->second] = true;
  }
  current_.reset();
  advance();
}

void LabellingSession::setShowAll(bool on) {
  showAll_ = on;
  if (!current_ || !offered(*current_)) {
    current_.reset();
    advance();
  }
}

std::size_t LabellingSession::placedCount() const {
  std::size_t n = 0;
  for (auto s : state_) n += s == TargetState::Placed;
  return n;
}

// The next open offered target after the current one, wrapping; none when all are done.
void LabellingSession::advance() {
  const std::size_t n = targets_.size();
  const std::size_t start = current_ ? *current_ + 1 : 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (start + k) % n;
    if (offered(i) && state_[i] == TargetState::Open) {
      current_ = i;
      return;
    }
  }
  current_.reset();
}

void LabellingSession::select(std::size_t i) {
  if (i >= targets_.size()) return;
  ++actions_;
  current_ = i;
}

// Stored first, shown after: a write that fails (a busy or read-only registry) throws before
// the screen claims a label that is not kept.
void LabellingSession::place(const Eigen::Vector2d& uv, double seconds) {
  if (!current_) return;
  move(*current_, uv, seconds);
  advance();
}

void LabellingSession::move(std::size_t i, const Eigen::Vector2d& uv, double seconds) {
  if (i >= targets_.size()) return;
  store_.setLabel(set_, index_, annotator_, {targets_[i], uv, seconds});
  ++actions_;
  uv_[i] = uv;
  state_[i] = TargetState::Placed;
  offered_[i] = true;  // placed while every target was offered: it stays in the list
}

void LabellingSession::notVisible(double seconds) {
  if (!current_) return;
  const std::size_t i = *current_;
  store_.setLabel(set_, index_, annotator_, {targets_[i], std::nullopt, seconds});
  ++actions_;
  uv_[i].reset();
  state_[i] = TargetState::NotVisible;
  offered_[i] = true;
  advance();
}

void LabellingSession::clear(std::size_t i) {
  if (i >= targets_.size()) return;
  // The image is open again: a target without a label is not a finished image's.
  store_.clearLabel(set_, index_, annotator_, targets_[i]);
  store_.clearLabel(set_, index_, annotator_, kImageFinished);
  ++actions_;
  finished_ = false;
  uv_[i].reset();
  state_[i] = TargetState::Open;
  current_ = i;
}

void LabellingSession::finish(double seconds) {
  if (index_ < 0) return;
  ++actions_;
  // Only what was offered is judged: a target the annotation did not show stays unlabelled
  // (neither seen nor not seen), so a miss of the annotation is not recorded as "not visible".
  std::vector<Label> rest;
  for (std::size_t i = 0; i < targets_.size(); ++i)
    if (state_[i] == TargetState::Open && offered(i)) rest.push_back({targets_[i], std::nullopt, seconds});
  rest.push_back({kImageFinished, std::nullopt, seconds});
  store_.setLabels(set_, index_, annotator_, rest);
  for (std::size_t i = 0; i < targets_.size(); ++i)
    if (state_[i] == TargetState::Open && offered(i)) state_[i] = TargetState::NotVisible;
  finished_ = true;
  current_.reset();
}

int LabellingSession::finishedImages() const { return static_cast<int>(store_.finishedImages(set_, annotator_).size()); }

double LabellingSession::meanSecondsPerImage() const {
  const auto done = store_.finishedImages(set_, annotator_);
  if (done.empty()) return 0;
  double sum = 0;
  for (const auto& [i, s] : done) sum += s;
  return sum / static_cast<double>(done.size());
}

}  // namespace hocap::eval
