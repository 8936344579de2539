#pragma once
// Where the user's MANO model files are found. They are licensed and never shipped, so the
// lookup order is a contract (architecture.md): --mano-dir DIR, then $HOCAP_MANO_DIR, then the
// dataset root's mano_models/ (where `hocap synth` writes the stand-in hand).
#include <filesystem>
#include <string>
#include <vector>

#include "hands/mano_model.h"

namespace hocap::hands {

std::string manoFileName(HandSide side);  // "MANO_RIGHT.pkl", "MANO_LEFT.pkl"

struct ManoSearchPlace {
  std::filesystem::path dir;
  std::string origin;  // "--mano-dir", "$HOCAP_MANO_DIR", "dataset root"
};

// The folders to look in, in order; an empty `manoDir` or `datasetRoot` (or an unset or empty
// $HOCAP_MANO_DIR) is left out.
std::vector<ManoSearchPlace> manoSearchPlaces(const std::filesystem::path& manoDir,
                                              const std::filesystem::path& datasetRoot);

// The first place holding the side's file. None: FormatError naming the file and every place
// looked in.
std::filesystem::path findManoModel(HandSide side, const std::filesystem::path& manoDir,
                                    const std::filesystem::path& datasetRoot);

// findManoModel, then loadManoModel.
ManoModel loadManoModelFor(HandSide side, const std::filesystem::path& manoDir,
                           const std::filesystem::path& datasetRoot);

}  // namespace hocap::hands
