#pragma once
// UTC time stamps with milliseconds, the one format Studio writes them in: "2026-12-14T03:25:22.123Z"
// for records (ISO 8601), or "20261214T032522.123Z" where a stamp names a folder (backups).
#include <chrono>
#include <string>

namespace hocap::io {

enum class StampStyle { Iso8601, Compact };
std::string utcStamp(std::chrono::system_clock::time_point t = std::chrono::system_clock::now(), StampStyle style = StampStyle::Iso8601);

}  // namespace hocap::io
