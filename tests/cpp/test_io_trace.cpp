#include <cstdio>
#include <fstream>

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
