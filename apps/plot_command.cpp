// `frictionctl plot`: figures are drawn by the Python package (matplotlib); this hands over to
// the Python installed beside the program (pip puts both in the same scripts folder).
#include "plot_command.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace frictionctl::cli {

namespace {
std::string self_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? std::string() : p.substr(0, slash);
}
}  // namespace

CLI::App* add_plot_command(CLI::App& app) {
  auto* p = app.add_subcommand("plot", "Draw the two-panel figure of a trace CSV: frictionctl plot TRACE.csv -o FIG.png");
  p->allow_extras();
  p->prefix_command();  // everything after `plot` goes to the Python side untouched
  p->set_help_flag();   // --help too: the options are Python's (argparse prints them, exit 0)
  return p;
}

int run_plot_command(const CLI::App& plot) {
  std::vector<std::string> args{"python3", "-m", "frictionctl.plot_cli"};
  for (const auto& a : plot.remaining()) args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string dir = self_dir();
  for (const char* name : {"python3", "python"}) {
    const std::string candidate = dir + "/" + name;
    struct stat st {};
    // a regular executable only: a build tree has a python/ directory beside the program
    if (!dir.empty() && ::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      // argv[0] must be the full path: Python finds its virtual environment from it.
      std::string full = candidate;
      argv[0] = full.data();
      ::execv(candidate.c_str(), argv.data());
    }
  }
  argv[0] = args[0].data();  // "python3": found on PATH, and Python then finds its environment from PATH
  ::execvp("python3", argv.data());
  throw std::runtime_error(std::string("plot needs Python with the frictionctl package: cannot start python3: ") +
                           std::strerror(errno));
}

}  // namespace frictionctl::cli
