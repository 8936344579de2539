#include "fuzz_support.h"

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unistd.h>

namespace hocap::fuzz {

const std::filesystem::path& scratchFolder() {
  // One folder per process: parallel fuzz jobs (-jobs=N) and ctest -j never share files.
  static const std::filesystem::path folder = [] {
    const char* base = std::getenv("TMPDIR");
    auto p = std::filesystem::path(base && *base ? base : "/tmp") / ("hocap-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return folder;
}

std::filesystem::path writeInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto path = scratchFolder() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw std::runtime_error("fuzz: cannot write the input to " + path.string());
  return path;
}

}  // namespace hocap::fuzz
