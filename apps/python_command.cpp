// The subcommands written in Python (`plot` draws with matplotlib, `identify` fits with scipy):
// this hands over to the Python installed beside the program (pip puts both in the same scripts
// folder), which runs frictionctl.<module>.main(ARGS).
#include "python_command.hpp"

#include <cerrno>
#include <cstdlib>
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

CLI::App* add_python_command(CLI::App& app, const std::string& name, const std::string& description) {
  auto* p = app.add_subcommand(name, description);
  p->allow_extras();
  p->prefix_command();  // everything after the command's name goes to the Python side untouched
  p->set_help_flag();   // --help too: the options are Python's (argparse prints them, exit 0)
  return p;
}

int run_python_command(const CLI::App& cmd, const std::string& module) {
  const std::string command = cmd.get_name();
  // -c rather than -m: a Python without the frictionctl package (the program installed by CMake,
  // not by pip) gets a one-line message saying so instead of a traceback.
  const std::string launcher =
      "import sys\n"
      "try:\n"
      "    import frictionctl." + module + " as m\n"
      "except ModuleNotFoundError as e:\n"
      "    if (e.name or '').split('.')[0] != 'frictionctl': raise\n"
      "    print('frictionctl: error: " + command + " needs the frictionctl Python package, which ' + sys.executable + "
      "' does not have: pip install frictionctl from this source (its frictionctl program finds it)', file=sys.stderr)\n"
      "    sys.exit(2)\n"
      "sys.exit(m.main(sys.argv[1:]))\n";
  std::vector<std::string> args{"python3", "-c", launcher};
  for (const auto& a : cmd.remaining()) args.push_back(a);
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
      args[0] = candidate;
      argv[0] = args[0].data();
      ::execv(candidate.c_str(), argv.data());
    }
  }
  // Not installed beside a Python (a CMake install): the first python3 on PATH, started by its full
  // path for the same reason, so that a virtual environment's python3 finds its packages.
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t begin = 0; begin <= dirs.size();) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string::npos) end = dirs.size();
    const std::string d = end > begin ? dirs.substr(begin, end - begin) : std::string(".");
    const std::string candidate = d + "/python3";
    if (::access(candidate.c_str(), X_OK) == 0) {
      args[0] = candidate;
      argv[0] = args[0].data();
      ::execv(candidate.c_str(), argv.data());
    }
    begin = end + 1;
  }
  throw std::runtime_error(command + " needs Python with the frictionctl package: cannot start python3: " +
                           std::strerror(errno ? errno : ENOENT));
}

}  // namespace frictionctl::cli
