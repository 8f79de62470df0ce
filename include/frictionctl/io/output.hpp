// Output files that appear whole or not at all: written under a temporary name beside the
// target and renamed into place by commit(). Not part of the embedded core.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace frictionctl::io {

class AtomicFile {
 public:
  /// Opens "<path>.tmp-<pid>" for writing; throws std::runtime_error naming the path and reason.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* handle() noexcept { return f_; }
  void write(const std::string& s);
  /// Flushes, closes and renames into place; throws std::runtime_error on any failure.
  void commit();
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  bool committed_ = false;
};

/// Throws std::runtime_error when `path` cannot be created (directory missing or not writable),
/// so a run can fail before computing anything.
void check_writable(const std::string& path);

/// Shortest text that reads back to the same double (std::to_chars; "nan", "inf", "-inf" otherwise).
std::string format_double(double x);

/// Writes a CSV file (header row, plain numbers) atomically. All columns must have equal length.
void write_csv(const std::string& path, const std::vector<std::string>& names,
               const std::vector<std::vector<double>>& columns);

/// Writes text atomically (for JSON sidecars).
void write_text(const std::string& path, const std::string& text);

}  // namespace frictionctl::io
