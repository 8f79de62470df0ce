#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include "frictionctl/io/output.hpp"

namespace io = frictionctl::io;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

struct ScratchDir {
  fs::path dir;
  explicit ScratchDir(const std::string& name) : dir(fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~ScratchDir() { fs::remove_all(dir); }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {})); }
};
}  // namespace

TEST_CASE("io.output: a pair is committed together, a failed second rename restores the first file") {
  ScratchDir s("fc-commit");
  const fs::path csv = s.dir / "p.csv", side = s.dir / "p.json", fresh = s.dir / "q.csv";
  put(csv, "old csv\n");
  put(side, "old json\n");
  {
    io::AtomicFile a(csv.string()), b(side.string());
    a.write("new csv\n");
    b.write("new json\n");
    io::commit_together({&a, &b});
  }
  CHECK(slurp(csv) == "new csv\n");
  CHECK(slurp(side) == "new json\n");
  CHECK(s.entries() == 2);  // no temporaries, no backups

  {
    io::AtomicFile a(csv.string()), b(side.string());
    a.write("newer csv\n");
    b.write("newer json\n");
    fs::remove(side);
    fs::create_directory(side);  // the sidecar's rename now fails (EISDIR)
    CHECK_THROWS_WITH_AS(io::commit_together({&a, &b}), doctest::Contains("p.json"), std::runtime_error);
  }
  CHECK(slurp(csv) == "new csv\n");  // the first rename was undone
  CHECK(fs::is_directory(side));
  CHECK(s.entries() == 2);

  fs::remove(side);
  put(side, "old json\n");
  {  // a CSV that did not exist before is removed again
    io::AtomicFile a(fresh.string()), b(side.string());
    a.write("x\n");
    b.write("y\n");
    fs::remove(side);
    fs::create_directory(side);
    CHECK_THROWS_AS(io::commit_together({&a, &b}), std::runtime_error);
  }
  CHECK_FALSE(fs::exists(fresh));
  CHECK(s.entries() == 2);
}

TEST_CASE("io.output: SIGTERM or SIGINT during a write leaves no temporary file") {
  for (int sig : {SIGTERM, SIGINT}) {
    ScratchDir s("fc-signal");
    const fs::path target = s.dir / "trace.csv";
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      std::signal(sig, SIG_DFL);
      io::AtomicFile f(target.string());
      f.write("t,x\n0,1\n");
      std::raise(sig);
      ::_exit(0);  // not reached: the signal's default action ends the process
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);
    CHECK(s.entries() == 0);
  }
}

TEST_CASE("io.output: targets other than regular files are refused before anything is written") {
  ScratchDir s("fc-target");
  fs::create_directory(s.dir / "adir");
  fs::create_symlink(s.dir / "real.csv", s.dir / "link.csv");
  REQUIRE(::mkfifo((s.dir / "fifo").c_str(), 0600) == 0);
  CHECK_THROWS_WITH_AS(io::check_output_path(""), "empty path", std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::check_output_path((s.dir / "adir").string()), doctest::Contains("is a directory"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::check_output_path(s.dir.string() + "/"), doctest::Contains("names a directory"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::check_output_path((s.dir / "link.csv").string()), doctest::Contains("symbolic link"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::check_output_path((s.dir / "fifo").string()), doctest::Contains("not a regular file"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::check_output_path("/dev/null"), doctest::Contains("not a regular file"),
                       std::invalid_argument);
  CHECK_NOTHROW(io::check_output_path((s.dir / "new.csv").string()));
  // every writer refuses them too (Trace.to_csv, curve, write_text), not only the -o pre-check
  for (const char* name : {"adir", "link.csv", "fifo"})
    CHECK_THROWS_WITH_AS(io::write_text((s.dir / name).string(), "x"), doctest::Contains(name), std::runtime_error);
  CHECK_THROWS_WITH_AS(io::AtomicFile("/dev/null"), doctest::Contains("not a regular file"), std::runtime_error);
  CHECK(fs::is_symlink(s.dir / "link.csv"));
  CHECK(fs::is_fifo(s.dir / "fifo"));

  using Kind = io::OutputTarget::Kind;
  CHECK(io::output_target("", false, true).kind == Kind::none);
  CHECK(io::output_target("-", true, true).kind == Kind::stdout_);
  CHECK(io::output_target("/dev/stdout", true, true).kind == Kind::stdout_);
  CHECK(io::output_target("/dev/null", true, true).kind == Kind::discard);
  const io::OutputTarget t = io::output_target((s.dir / "run.csv").string(), true, true);
  CHECK(t.kind == Kind::file);
  CHECK(t.sidecar == (s.dir / "run.json").string());
  CHECK(io::output_target((s.dir / "run.csv").string(), true, false).sidecar.empty());
  CHECK_THROWS_WITH_AS(io::output_target("", true, true), doctest::Contains("--out: empty path"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::output_target((s.dir / "run.json").string(), true, true),
                       doctest::Contains("its own JSON sidecar"), std::invalid_argument);
  fs::create_directory(s.dir / "p.json");
  CHECK_THROWS_WITH_AS(io::output_target((s.dir / "p.csv").string(), true, true),
                       doctest::Contains("sidecar of"), std::invalid_argument);
  CHECK(s.entries() == 4);  // adir, link.csv, fifo, p.json: the probes left nothing
}
