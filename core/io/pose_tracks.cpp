#include "io/pose_tracks.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "io/annotation_files.h"

namespace hocap::io {

PoseTracks::PoseTracks(int tracks, int frames)
    : tracks_(tracks), frames_(frames), values_(static_cast<std::size_t>(std::max(0, tracks)) * static_cast<std::size_t>(std::max(0, frames)) * 7, -1.f) {}

PoseTracks::PoseTracks(std::vector<float> values, int tracks, int frames) : tracks_(tracks), frames_(frames), values_(std::move(values)) {
  if (values_.size() != static_cast<std::size_t>(std::max(0, tracks)) * static_cast<std::size_t>(std::max(0, frames)) * 7)
    throw std::invalid_argument("pose tracks: " + std::to_string(values_.size()) + " values for " + std::to_string(tracks) + " x " +
                                std::to_string(frames) + " poses");
}

std::size_t PoseTracks::offset(int track, int frame) const {
  if (track < 0 || track >= tracks_ || frame < 0 || frame >= frames_)
    throw std::out_of_range("pose tracks: (" + std::to_string(track) + ", " + std::to_string(frame) + ") outside " + std::to_string(tracks_) +
                            " x " + std::to_string(frames_));
  return (static_cast<std::size_t>(track) * static_cast<std::size_t>(frames_) + static_cast<std::size_t>(frame)) * 7;
}

bool PoseTracks::isSet(int track, int frame) const { return !isUnsetPose(at(track, frame)); }

std::optional<Eigen::Isometry3d> PoseTracks::get(int track, int frame) const {
  const float* p = at(track, frame);
  if (isUnsetPose(p)) return std::nullopt;
  return poseFromXyzwT(p);
}

void PoseTracks::set(int track, int frame, const Eigen::Isometry3d& targetFromSource) { poseToXyzwT(targetFromSource, at(track, frame)); }

void PoseTracks::unset(int track, int frame) { std::fill_n(at(track, frame), 7, -1.f); }

float* PoseTracks::at(int track, int frame) { return values_.data() + offset(track, frame); }
const float* PoseTracks::at(int track, int frame) const { return values_.data() + offset(track, frame); }

std::vector<std::vector<std::optional<Eigen::Isometry3d>>> PoseTracks::toOptional() const {
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> out(static_cast<std::size_t>(tracks_),
                                                                 std::vector<std::optional<Eigen::Isometry3d>>(static_cast<std::size_t>(frames_)));
  for (int k = 0; k < tracks_; ++k)
    for (int f = 0; f < frames_; ++f) out[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)] = get(k, f);
  return out;
}

PoseTracks readPoseTracks(const std::filesystem::path& file, int tracks, int frames) {
  return PoseTracks(readPosesO(file, tracks, frames).values<float>(), tracks, frames);
}

}  // namespace hocap::io
