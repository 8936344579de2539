// processed/studio/session.json: the review state the window restores (a free JSON object
// that the window reads keys of and writes back with dump).
#include "fuzz_support.h"
#include "io/yaml_fields.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  return fuzz::expectFormatError([&] {
    nlohmann::json state = io::parseJsonText(fuzz::asText(data, size), "session.json");
    (void)state.dump(1);
    const nlohmann::json copy = state;
    (void)copy.size();
  });
}
