#pragma once
// K tracks of N poses as HO-Cap stores them: per (track, frame) the 7 float32 values qx qy qz qw
// x y z, all -1 where there is no pose. That is the layout of poses_o.npy (K x N x 7),
// fd_poses_merged_raw.npy and a recording's object tracks; the stages read and write it by
// (track, frame), never by hand-made offsets.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <vector>

namespace hocap::io {

class PoseTracks {
 public:
  PoseTracks() = default;
  PoseTracks(int tracks, int frames);  // every pose unset
  // `values` of size tracks * frames * 7 (a file's, checked by its reader).
  PoseTracks(std::vector<float> values, int tracks, int frames);

  int tracks() const { return tracks_; }
  int frames() const { return frames_; }

  bool isSet(int track, int frame) const;
  // The pose stored there (world_from_object in poses_o.npy), nullopt where unset.
  std::optional<Eigen::Isometry3d> get(int track, int frame) const;
  void set(int track, int frame, const Eigen::Isometry3d& targetFromSource);
  void unset(int track, int frame);
  // The 7 stored values of (track, frame), for a copy as stored or a comparison bit for bit.
  float* at(int track, int frame);
  const float* at(int track, int frame) const;

  // Everything, track-major, as the file holds it.
  std::vector<float>& values() { return values_; }
  const std::vector<float>& values() const { return values_; }
  // [track][frame], nullopt where unset.
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> toOptional() const;

 private:
  std::size_t offset(int track, int frame) const;

  int tracks_ = 0, frames_ = 0;
  std::vector<float> values_;
};

// poses_o.npy-shaped (K x N x 7): io::readPosesO's checks, as PoseTracks.
PoseTracks readPoseTracks(const std::filesystem::path& file, int tracks, int frames);

}  // namespace hocap::io
