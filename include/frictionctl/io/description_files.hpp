// Where a loop description read from a file finds the table files it names: one rule for the CLI
// and for Python's Loop.read. Not embedded: uses std::filesystem and JSON.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace frictionctl::io {

/// The directory a description file's relative table files are in: the file's own; the working
/// directory (an empty path) for one read from a stream (a pipe, /dev/stdin, /dev/fd/N,
/// /proc/PID/fd/N, even when that stands for a regular file), whose name has no neighbours.
std::filesystem::path description_directory(const std::string& name);

/// Rewrites every table term's relative `file` in `description` to `dir`/file, in place (with an
/// empty `dir`, the working directory, it is left as it is). Not normalised: a '..' after a symbolic
/// link is the file system's to resolve.
void resolve_table_files(nlohmann::json& description, const std::filesystem::path& dir);

}  // namespace frictionctl::io
