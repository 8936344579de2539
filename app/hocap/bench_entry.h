#pragma once
// One entry of `hocap bench`, in the shape architecture.md fixes for its JSON; shared so that
// every bench file writes the same fields.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace hocap::cli {

// A recording a bench writes for itself, removed with it.
struct TempTree {
  std::filesystem::path path;
  explicit TempTree(std::filesystem::path p) : path(std::move(p)) {}
  TempTree(const TempTree&) = delete;
  TempTree& operator=(const TempTree&) = delete;
  ~TempTree() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// A number with `digits` decimals, for the figures in a bench entry's notes.
inline std::string fixed(double x, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

// ratio > 1 means ours is better: base / ours for times and errors, ours / base for rates.
inline nlohmann::json benchEntry(const std::string& name, const std::string& unit, double ours, const std::string& baseline,
                                 double base, const std::string& notes, bool lowerIsBetter = true) {
  return {{"name", name}, {"unit", unit}, {"ours", ours}, {"baseline", {{"name", baseline}, {"value", base}}},
          {"ratio", lowerIsBetter ? base / ours : ours / base}, {"notes", notes}};
}

}  // namespace hocap::cli
