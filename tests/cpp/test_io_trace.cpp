#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/io/trace.hpp"

namespace io = frictionctl::io;

TEST_CASE("io.trace: CSV round trip keeps names and every bit of the numbers") {
  io::Trace tr({"t", "x1", "u"});
  for (int k = 0; k < 50; ++k) {
    const double row[3] = {0.1 * k, 1.0 / (k + 3.0), -1e-300 * k + 1e10 / (k + 1)};
    tr.add_row(row);
  }
  const std::string path = "test_io_trace_roundtrip.csv";
  io::write_csv(path, tr);
  const io::Trace back = io::read_csv(path);
  std::remove(path.c_str());
  REQUIRE(back.names() == tr.names());
  REQUIRE(back.rows() == tr.rows());
  for (std::size_t j = 0; j < tr.cols(); ++j) CHECK(back.column(j) == tr.column(j));
  CHECK_THROWS_WITH_AS(back.column("nope"), doctest::Contains("no column 'nope'"), std::out_of_range);
}

TEST_CASE("io.trace: malformed CSV is reported with the line number") {
  const std::string path = "test_io_trace_bad.csv";
  {
    std::ofstream f(path);
    f << "t,x\n0,1\n0.1,abc\n";
  }
  CHECK_THROWS_WITH_AS(io::read_csv(path), doctest::Contains("line 3"), std::runtime_error);
  std::remove(path.c_str());
}

namespace {
void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
}  // namespace

TEST_CASE("io.trace: a CRLF file reads like an LF one (no '\\r' in the last column name)") {
  const std::string path = "test_io_trace_crlf.csv";
  write_file(path, "t,x1,r,u\r\n0,1,2,3\r\n0.5,1.5,2.5,3.5\r\n\r\n");
  const io::Trace tr = io::read_csv(path);
  std::remove(path.c_str());
  CHECK(tr.names() == std::vector<std::string>{"t", "x1", "r", "u"});
  CHECK(tr.has("u"));
  CHECK(tr.column("u") == std::vector<double>{3.0, 3.5});
  write_file(path, "\xEF\xBB\xBFt,x\n0,1\n");  // a spreadsheet's byte-order mark
  CHECK(io::read_csv(path).names() == std::vector<std::string>{"t", "x"});
  std::remove(path.c_str());
}

TEST_CASE("io.trace: duplicate, empty and non-UTF-8 column names are errors naming the file") {
  const std::string path = "test_io_trace_names.csv";
  write_file(path, "t,x,u,x\n0,1,2,3\n");
  CHECK_THROWS_WITH_AS(io::read_csv(path),
                       "'test_io_trace_names.csv' line 1: column name 'x' appears twice (columns 2 and 4)",
                       std::runtime_error);
  write_file(path, "t,,u\n0,1,2\n");
  CHECK_THROWS_WITH_AS(io::read_csv(path), doctest::Contains("column 2 has no name"), std::runtime_error);
  for (const char* bad : {"t,\xff\n0,1\n", "t,\xc0\x80\n0,1\n", "t,\xed\xa0\x80\n0,1\n", "t,x\xe2\x82\n0,1\n"}) {
    write_file(path, bad);
    CHECK_THROWS_WITH_AS(io::read_csv(path), "'test_io_trace_names.csv' line 1: the header is not UTF-8 text",
                         std::runtime_error);
  }
  write_file(path, std::string("t,a\rb\n0,1\n"));
  CHECK_THROWS_WITH_AS(io::read_csv(path), doctest::Contains("the name of column 2 holds a control character"),
                       std::runtime_error);
  write_file(path, std::string("t,a\0\n0,1\n", 9));
  CHECK_THROWS_WITH_AS(io::read_csv(path), doctest::Contains("control character"), std::runtime_error);
  write_file(path, "t,\xce\xb8,\xf0\x9f\x99\x82\n0,1,2\n");  // theta and an emoji are fine
  CHECK(io::read_csv(path).names().at(1) == "\xce\xb8");
  std::remove(path.c_str());
}
