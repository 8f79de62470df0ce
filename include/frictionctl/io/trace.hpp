// A simulation trace: named columns of doubles, one row per output time. Not embedded.
#pragma once

#include <string>
#include <vector>

#include "frictionctl/io/output.hpp"

namespace frictionctl::io {

class Trace {
 public:
  Trace() = default;
  explicit Trace(std::vector<std::string> names);

  const std::vector<std::string>& names() const noexcept { return names_; }
  std::size_t cols() const noexcept { return names_.size(); }
  std::size_t rows() const noexcept { return columns_.empty() ? 0 : columns_.front().size(); }

  void reserve(std::size_t rows);
  /// Appends one row; `values` holds cols() numbers in column order.
  void add_row(const double* values);
  /// The column called `name`; throws std::out_of_range naming it and the known columns.
  const std::vector<double>& column(const std::string& name) const;
  const std::vector<double>& column(std::size_t j) const { return columns_.at(j); }
  bool has(const std::string& name) const noexcept;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

/// Writes the trace as CSV (header row, plain numbers that read back exactly), atomically.
void write_csv(const std::string& path, const Trace& trace);
/// Writes the trace (and its sidecar text) where an -o target says: files, stdout or nowhere.
void write_output(const OutputTarget& target, const Trace& trace, const std::string& sidecar_text);
/// Reads a CSV written by write_csv (or any header + numeric rows); throws std::runtime_error
/// naming the file and line on malformed input.
Trace read_csv(const std::string& path);

}  // namespace frictionctl::io
