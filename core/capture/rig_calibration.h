#pragma once
// The calibration folder a bag import is pointed at (intrinsics/, extrinsics/, mano/): which
// cameras it calibrates, and its copy beside the new recording.
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::capture {

struct RigCalibration {
  std::filesystem::path dir;
  std::filesystem::path extrinsics;  // the file
  std::vector<std::string> serials;
  std::string master;
  std::string hololens;  // serial, or empty
};

// The newest extrinsics_*.yaml and every camera it names (each with its intrinsics file); throws
// io::FormatError naming what is missing.
RigCalibration readRigCalibration(const std::filesystem::path& dir);
// Copies the calibration beside the recording (<out>/calibration) unless it is already there;
// a different file of the same name belongs to other recordings and is never overwritten.
void copyCalibration(const RigCalibration& c, const std::filesystem::path& target, const std::string& subject, const std::string& hololens,
                     std::vector<std::string>& notes);

}  // namespace hocap::capture
