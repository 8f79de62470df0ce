#include "frictionctl/io/trace.hpp"

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "frictionctl/io/output.hpp"

namespace frictionctl::io {

Trace::Trace(std::vector<std::string> names) : names_(std::move(names)), columns_(names_.size()) {}

void Trace::reserve(std::size_t rows) {
  for (auto& c : columns_) c.reserve(rows);
}

void Trace::add_row(const double* values) {
  for (std::size_t j = 0; j < columns_.size(); ++j) columns_[j].push_back(values[j]);
}

const std::vector<double>& Trace::column(const std::string& name) const {
  for (std::size_t j = 0; j < names_.size(); ++j)
    if (names_[j] == name) return columns_[j];
  std::string known;
  for (const auto& n : names_) known += " " + n;
  throw std::out_of_range("no column '" + name + "' in trace; columns:" + known);
}

bool Trace::has(const std::string& name) const noexcept {
  for (const auto& n : names_)
    if (n == name) return true;
  return false;
}

namespace {
std::vector<std::vector<double>> columns_of(const Trace& trace) {
  std::vector<std::vector<double>> cols;
  cols.reserve(trace.cols());
  for (std::size_t j = 0; j < trace.cols(); ++j) cols.push_back(trace.column(j));
  return cols;
}
}  // namespace

void write_csv(const std::string& path, const Trace& trace) {
  frictionctl::io::write_csv(path, trace.names(), columns_of(trace));
}

void write_output(const OutputTarget& target, const Trace& trace, const std::string& sidecar_text) {
  frictionctl::io::write_output(target, trace.names(), columns_of(trace), sidecar_text);
}

namespace {
/// Strict UTF-8 (no overlong forms, surrogates or code points beyond U+10FFFF), as Python decodes it.
bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t extra = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if (c >= 0xc2 && c <= 0xdf) {
      extra = 1;
    } else if (c >= 0xe0 && c <= 0xef) {
      extra = 2;
      if (c == 0xe0) lo = 0xa0;
      if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      extra = 3;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;
    for (std::size_t k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xbf)) return false;
    }
    i += extra + 1;
  }
  return true;
}

/// The header row as column names: CRLF and a UTF-8 byte-order mark tolerated; names must be
/// UTF-8 without control characters, non-empty and distinct, since columns are looked up by name.
std::vector<std::string> header_names(std::string line, const std::string& path) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
  if (!valid_utf8(line)) throw std::runtime_error("'" + path + "' line 1: the header is not UTF-8 text");
  std::vector<std::string> names;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    names.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  for (std::size_t j = 0; j < names.size(); ++j) {
    if (names[j].empty())
      throw std::runtime_error("'" + path + "' line 1: column " + std::to_string(j + 1) + " has no name");
    for (const char c : names[j])
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        throw std::runtime_error("'" + path + "' line 1: the name of column " + std::to_string(j + 1) +
                                 " holds a control character");
    for (std::size_t k = 0; k < j; ++k)
      if (names[k] == names[j])
        throw std::runtime_error("'" + path + "' line 1: column name '" + names[j] + "' appears twice (columns " +
                                 std::to_string(k + 1) + " and " + std::to_string(j + 1) + ")");
  }
  return names;
}
}  // namespace

Trace read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("'" + path + "' is empty");
  Trace trace(header_names(line, path));
  const std::vector<std::string>& names = trace.names();
  std::vector<double> row(names.size());
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    std::size_t j = 0;
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || j >= row.size())
        throw std::runtime_error("'" + path + "' line " + std::to_string(lineno) + ": expected " +
                                 std::to_string(row.size()) + " numbers");
      {  // decimal only, as CSV writers write them (strtod reads 0x10 as 16 too)
        const char* q = p;
        while (std::isspace(static_cast<unsigned char>(*q))) ++q;  // as strtod skips
        q += (*q == '+' || *q == '-');
        if (q[0] == '0' && (q[1] == 'x' || q[1] == 'X'))
          throw std::runtime_error("'" + path + "' line " + std::to_string(lineno) + ": '" +
                                   std::string(q, std::strcspn(q, ",\r")) + "' is not a decimal number");
      }
      row[j++] = v;
      if (*end == ',') {
        p = end + 1;
      } else if (*end == '\0' || *end == '\r') {
        break;
      } else {
        throw std::runtime_error("'" + path + "' line " + std::to_string(lineno) + ": not a number");
      }
    }
    if (j != row.size())
      throw std::runtime_error("'" + path + "' line " + std::to_string(lineno) + ": expected " +
                               std::to_string(row.size()) + " numbers, got " + std::to_string(j));
    trace.add_row(row.data());
  }
  return trace;
}

}  // namespace frictionctl::io
