// processed/studio/history/history.json: the undo history, loaded, then undo and redo run on a
// scratch recording. Whatever the file says, nothing outside the scratch recording may change
// (a planted file beside it is checked after every input).
#include "fuzz_support.h"
#include "review/edit_history.h"

#include <fstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  namespace fs = std::filesystem;
  const fs::path root = fuzz::scratchFolder() / "recording";
  const fs::path outside = fuzz::scratchFolder() / "outside.txt";
  {
    std::ofstream(outside, std::ios::trunc) << "keep";
  }
  fs::remove_all(root);
  fuzz::writeInput(data, size, "recording/processed/studio/history/history.json");
  review::EditHistory history(root);
  std::vector<std::string> problems;
  fuzz::expectFormatError([&] { history.load(&problems); });
  for (int step = 0; step < 4; ++step) {
    fuzz::expectFormatError([&] { if (history.canUndo()) (void)history.undo(); });
    fuzz::expectFormatError([&] { if (history.canRedo()) (void)history.redo(); });
  }
  std::ifstream in(outside);
  std::string text;
  in >> text;
  if (text != "keep" || !fs::exists(outside)) __builtin_trap();  // the history reached outside
  return 0;
}
