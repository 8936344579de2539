#include "hands/mano_files.h"

#include <cstdlib>
#include <system_error>

#include "io/format_error.h"

namespace hocap::hands {

std::string manoFileName(HandSide side) { return side == HandSide::Right ? "MANO_RIGHT.pkl" : "MANO_LEFT.pkl"; }

std::vector<ManoSearchPlace> manoSearchPlaces(const std::filesystem::path& manoDir,
                                              const std::filesystem::path& datasetRoot) {
  std::vector<ManoSearchPlace> places;
  if (!manoDir.empty()) places.push_back({manoDir, "--mano-dir"});
  if (const char* env = std::getenv("HOCAP_MANO_DIR"); env && *env) places.push_back({env, "$HOCAP_MANO_DIR"});
  if (!datasetRoot.empty()) places.push_back({datasetRoot / "mano_models", "dataset root"});
  return places;
}

std::filesystem::path findManoModel(HandSide side, const std::filesystem::path& manoDir,
                                    const std::filesystem::path& datasetRoot) {
  const std::string name = manoFileName(side);
  const auto places = manoSearchPlaces(manoDir, datasetRoot);
  std::string looked;
  for (const auto& place : places) {
    const auto candidate = place.dir / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    looked += (looked.empty() ? "" : "; ") + candidate.string() + " (" + place.origin + ")";
  }
  if (places.empty())
    looked = "nowhere: give --mano-dir DIR, set $HOCAP_MANO_DIR, or put the files in <dataset root>/mano_models/";
  throw io::FormatError(name, "MANO model file not found (it is licensed and not shipped: use your own copy); looked in " + looked);
}

ManoModel loadManoModelFor(HandSide side, const std::filesystem::path& manoDir,
                           const std::filesystem::path& datasetRoot) {
  return loadManoModel(findManoModel(side, manoDir, datasetRoot), side);
}

}  // namespace hocap::hands
