// Output files that appear whole or not at all: written under a temporary name beside the
// target and renamed into place by commit(). Not part of the embedded core.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace frictionctl::io {

class AtomicFile {
 public:
  /// Opens "<path>.tmp-<pid>" for writing; throws std::runtime_error naming the path and reason,
  /// also when `path` exists and is not a regular file (directory, symlink, device, FIFO, socket),
  /// which the rename would replace instead of writing through.
  /// While it exists, SIGINT/SIGTERM/SIGHUP (if their disposition is the default) remove it before
  /// the process dies, so an interrupted write leaves nothing behind.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* handle() noexcept { return f_; }
  void write(const std::string& s);
  /// Flushes, fsyncs and closes the temporary file; throws std::runtime_error on any failure.
  void finish();
  /// finish() (if not done), then renames into place; throws std::runtime_error on any failure.
  void commit();
  const std::string& path() const noexcept { return path_; }

 private:
  friend void commit_together(const std::vector<AtomicFile*>& files);
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  int slot_ = -1;  // in the table of temporaries a fatal signal removes
  bool finished_ = false, committed_ = false;
};

/// Commits several files as one: all are finished (written and fsynced) before the first rename;
/// if a later rename fails, the files already renamed get their previous content back (or are
/// removed if they did not exist), so a failure leaves the old set of files as it was.
void commit_together(const std::vector<AtomicFile*>& files);

/// Throws std::runtime_error when `path` cannot be created (directory missing or not writable),
/// so a run can fail before computing anything.
void check_writable(const std::string& path);

/// Throws std::invalid_argument (one line, naming the path) unless `path` can be replaced by an
/// atomic write: not empty, not naming a directory, and either absent or a regular file (a
/// symbolic link, device, FIFO or socket would be replaced rather than written through). Then
/// check_writable(path), whose std::runtime_error is rethrown as std::invalid_argument.
void check_output_path(const std::string& path);

/// Shortest text that reads back to the same double (std::to_chars; "nan", "inf", "-inf" otherwise).
std::string format_double(double x);

/// Writes CSV to an open stream (standard output); throws std::runtime_error if it cannot.
void write_csv(std::FILE* out, const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns);

/// Writes a CSV file (header row, plain numbers) atomically. All columns must have equal length.
void write_csv(const std::string& path, const std::vector<std::string>& names,
               const std::vector<std::vector<double>>& columns);

/// Writes text atomically (for JSON sidecars).
void write_text(const std::string& path, const std::string& text);

/// The sidecar beside a CSV: "run.csv" -> "run.json", "run" -> "run.json".
std::string sidecar_path(const std::string& csv);

/// Where `-o/--out` sends a trace.
struct OutputTarget {
  enum class Kind {
    none,     ///< no -o: nothing written
    file,     ///< a CSV file and (if wanted) its JSON sidecar, committed together
    discard,  ///< -o /dev/null: the run happens, nothing is written, no sidecar
    stdout_,  ///< -o -: CSV on standard output, no sidecar
  };
  Kind kind = Kind::none;
  std::string csv;      ///< the CSV path (kind == file)
  std::string sidecar;  ///< the sidecar path, empty for none (kind == file)
  bool to_stdout() const noexcept { return kind == Kind::stdout_; }
};

/// Resolves and checks an `-o` value before anything is computed: "-" (or "/dev/stdout") is standard output,
/// "/dev/null" discards, anything else is a CSV path checked by check_output_path, and so is its
/// sidecar (when `with_sidecar`), which must not be the CSV itself. `given` is false when the
/// option was absent (Kind::none). Throws std::invalid_argument naming the option and the path.
OutputTarget output_target(const std::string& out, bool given, bool with_sidecar);

/// Writes the trace (and sidecar text) where `target` says; files are committed together. A file
/// ending in .npz gets a NumPy archive (one float64 array per column, in column order), any other
/// name CSV.
void write_output(const OutputTarget& target, const std::vector<std::string>& names,
                  const std::vector<std::vector<double>>& columns, const std::string& sidecar_text = {});

}  // namespace frictionctl::io
