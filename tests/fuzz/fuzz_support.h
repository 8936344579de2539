#pragma once
// What every fuzz harness shares. The oracle: a reader given any bytes either returns or throws
// io::FormatError (the one expected answer to a bad file). Any other exception escapes the
// harness and so is a finding (libFuzzer reports it as a crash; the corpus driver exits non-zero),
// as are sanitizer reports, more than 2 GiB of memory and more than 5 s on one input.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "io/format_error.h"

namespace hocap::fuzz {

inline std::span<const std::byte> asBytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const std::byte*>(data), size};
}
inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// For readers that only take a path (libzip, yaml-cpp's LoadFile, assimp with its importers):
// the input written to `name` in a folder of this process, rewritten for every input.
std::filesystem::path writeInput(const std::uint8_t* data, std::size_t size, const std::string& name);
// A folder of this process that a harness may fill (a recording's layout for the JSON readers).
const std::filesystem::path& scratchFolder();

// Runs `read`; a FormatError is the expected answer to bad input, anything else escapes.
template <typename Read>
int expectFormatError(Read&& read) {
  try {
    read();
  } catch (const io::FormatError&) {
  }
  return 0;
}

}  // namespace hocap::fuzz
