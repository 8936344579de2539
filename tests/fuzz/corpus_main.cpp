// The regression driver: `hocap-fuzz-corpus HARNESS PATH...` runs one harness over every file
// of the folders (or files) it is given, as libFuzzer runs a corpus, for builds without
// libFuzzer (the default gcc build runs each harness over its committed corpus as a ctest case).
// A FormatError is the expected answer; anything else escapes the harness and ends the run
// with the input named.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <cstring>
#include <string_view>

#define HOCAP_FUZZ_HARNESS(name) extern "C" int hocapFuzz_##name(const std::uint8_t* data, std::size_t size);
#include "fuzz_harnesses.inc"
#undef HOCAP_FUZZ_HARNESS

namespace {

using Harness = int (*)(const std::uint8_t*, std::size_t);
struct Entry {
  const char* name;
  Harness run;
};
#define HOCAP_FUZZ_HARNESS(name) {#name, &hocapFuzz_##name},
constexpr Entry kHarnesses[] = {
#include "fuzz_harnesses.inc"
};
#undef HOCAP_FUZZ_HARNESS

Harness harnessNamed(std::string_view name) {
  for (const auto& e : kHarnesses)
    if (name == e.name) return e.run;
  return nullptr;
}

std::vector<std::filesystem::path> inputsOf(int argc, char** argv) {
  std::vector<std::filesystem::path> out;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p))
        if (e.is_regular_file()) out.push_back(e.path());
    } else {
      out.push_back(p);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const Harness harness = argc > 1 ? harnessNamed(argv[1]) : nullptr;
  if (!harness) {
    std::fprintf(stderr, "usage: hocap-fuzz-corpus HARNESS PATH...; harnesses:");
    for (const auto& e : kHarnesses) std::fprintf(stderr, " %s", e.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  const auto inputs = inputsOf(argc, argv);
  if (inputs.empty()) {
    std::fprintf(stderr, "no inputs in the given paths: a harness without a corpus tests nothing\n");
    return 2;
  }
  double slowest = 0;
  std::filesystem::path slowestInput;
  for (const auto& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto start = std::chrono::steady_clock::now();
    try {
      harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "FINDING %s: uncaught %s\n", path.c_str(), e.what());
      return 1;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > slowest) slowest = seconds, slowestInput = path;
  }
  std::printf("%s: %zu inputs, none escaped; slowest %.3f s (%s)\n", argv[1], inputs.size(), slowest, slowestInput.c_str());
  return 0;
}
