#pragma once
// The results a stage wants to write, held until it has succeeded. Committing moves any file
// it replaces to processed/backup/<stage>/<timestamp>/ first, then writes atomically: an
// earlier run's results are never lost, and a failed run changes nothing.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::pipeline {

class StageOutputs {
 public:
  void add(std::filesystem::path path, std::vector<std::byte> bytes);
  void add(std::filesystem::path path, const std::string& text);
  bool empty() const { return files_.empty(); }
  std::vector<std::filesystem::path> paths() const;

  // `processed` is <root>/processed; returns the backup folder used (empty if nothing replaced).
  std::filesystem::path commit(const std::filesystem::path& processed, const std::string& stage) const;

 private:
  std::vector<std::pair<std::filesystem::path, std::vector<std::byte>>> files_;
};

}  // namespace hocap::pipeline
