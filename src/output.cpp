#include "frictionctl/io/output.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unistd.h>

namespace frictionctl::io {

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error("cannot " + what + " '" + path + "': " + std::strerror(errno));
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail("write", path_);
}

AtomicFile::~AtomicFile() {
  if (f_) std::fclose(f_);
  if (!committed_) std::remove(tmp_.c_str());
}

void AtomicFile::write(const std::string& s) {
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size()) fail("write", path_);
}

void AtomicFile::commit() {
  const bool flushed = std::fflush(f_) == 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!flushed || !closed) fail("write", path_);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("rename into", path_);
  committed_ = true;
}

void check_writable(const std::string& path) {
  AtomicFile probe(path);  // creates and removes the temporary file
}

std::string format_double(double x) {
  // Shortest digits that read back (strtod, numpy) to exactly x, with no locale, no format string
  // and no parse-back loop. Non-finite values are spelled nan, inf, -inf (a NaN's sign is dropped).
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];  // the longest shortest form of a double, "-2.2250738585072014e-308", is 24 characters
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

void write_csv(const std::string& path, const std::vector<std::string>& names,
               const std::vector<std::vector<double>>& columns) {
  if (names.size() != columns.size()) throw std::invalid_argument("write_csv: names and columns differ in number");
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (const auto& c : columns)
    if (c.size() != rows) throw std::invalid_argument("write_csv: columns differ in length");
  AtomicFile out(path);
  std::string line;
  for (std::size_t j = 0; j < names.size(); ++j) line += (j ? "," : "") + names[j];
  out.write(line + "\n");
  for (std::size_t i = 0; i < rows; ++i) {
    line.clear();
    for (std::size_t j = 0; j < columns.size(); ++j) {
      if (j) line += ',';
      line += format_double(columns[j][i]);
    }
    line += '\n';
    out.write(line);
  }
  out.commit();
}

void write_text(const std::string& path, const std::string& text) {
  AtomicFile out(path);
  out.write(text);
  out.commit();
}

}  // namespace frictionctl::io
