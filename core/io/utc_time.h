#pragma once
// UTC time stamps with milliseconds, the one format Studio writes them in: "2026-12-14T03:25:22.123Z"
// for records (ISO 8601), or "20261214T032522.123Z" where a stamp names a folder (backups).
#include <chrono>
#include <string>

namespace hocap::io {

enum class StampStyle { Iso8601, Compact };
std::string utcStamp(std::chrono::system_clock::time_point t = std::chrono::system_clock::now(), StampStyle style = StampStyle::Iso8601);

// Other shapes of the same instant, whole seconds, as strftime spells them: run.json's
// "2026-12-14T03:25:22Z", a recording's folder name "20231025_160000" (`utcText(t,
// kFolderStamp)`), a log line's local "03:25:22" (localText).
inline constexpr const char* kIsoSeconds = "%Y-%m-%dT%H:%M:%SZ";
inline constexpr const char* kFolderStamp = "%Y%m%d_%H%M%S";
std::string utcText(std::chrono::system_clock::time_point t, const char* strftimeFormat);
std::string localText(std::chrono::system_clock::time_point t, const char* strftimeFormat);

}  // namespace hocap::io
