#include "frictionctl/io/trace.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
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

Trace read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("'" + path + "' is empty");
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) names.push_back(cell);
  }
  Trace trace(names);
  std::vector<double> row(names.size());
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::size_t j = 0;
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || j >= row.size())
        throw std::runtime_error("'" + path + "' line " + std::to_string(lineno) + ": expected " +
                                 std::to_string(row.size()) + " numbers");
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
