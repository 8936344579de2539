#pragma once
// The one exception type of core/io: always names the file and what is wrong with it.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace hocap::io {

class FormatError : public std::runtime_error {
 public:
  FormatError(std::filesystem::path file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what), file_(std::move(file)), detail_(what) {}
  const std::filesystem::path& file() const { return file_; }
  // The message without the file name, for Problem::message.
  const std::string& detail() const { return detail_; }

 private:
  std::filesystem::path file_;
  std::string detail_;
};

}  // namespace hocap::io
