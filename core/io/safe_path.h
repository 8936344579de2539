#pragma once
// Names and paths that come out of data files (serials and subject ids in meta.yaml, object ids
// in prompts, entries of an undo history) are joined into paths. A file written by someone
// else must not be able to point Studio outside the recording: these checks refuse such names
// before any path is built from them.
#include <filesystem>
#include <string>

namespace hocap::io {

// Why `name` cannot be one path component (empty, ".", "..", a '/' or '\\', a NUL or another
// control character, longer than 255 bytes), or empty when it can.
std::string pathComponentProblem(const std::string& name);
// Returns `name`; throws FormatError naming `file` and `what` ("serial", "object id") otherwise.
const std::string& requirePathComponent(const std::string& name, const std::filesystem::path& file, const std::string& what);

// `relative` joined to `root`, refused (FormatError naming `file`) when it is absolute, holds a
// ".." or names a place outside `root` once the symbolic links that exist are followed.
std::filesystem::path containedPath(const std::filesystem::path& root, const std::filesystem::path& relative,
                                    const std::filesystem::path& file);
// Whether `path` (existing or not) lies inside `root` after following the links that exist.
bool isInside(const std::filesystem::path& root, const std::filesystem::path& path);

}  // namespace hocap::io
