// processed/studio/prompts.json: clicks and absent ranges, then the queries the GUI makes.
#include "fuzz_support.h"
#include "pipeline/prompt_set.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  const auto path = fuzz::writeInput(data, size, "prompts.json");
  return fuzz::expectFormatError([&] {
    const auto prompts = pipeline::PromptSet::read(path);
    (void)prompts.toJson().dump();
    (void)prompts.pointCount();
    for (const auto& object : prompts.objects()) {
      (void)prompts.entries(object);
      (void)prompts.isAbsent(object, 0);
    }
  });
}
