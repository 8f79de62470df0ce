#include "frictionctl/io/description_files.hpp"

#include <system_error>

namespace frictionctl::io {

std::filesystem::path description_directory(const std::string& name) {
  std::error_code ec;
  const std::string abs = std::filesystem::absolute(name, ec).lexically_normal().string();
  const auto fd = abs.find("/fd/");
  const bool stream = abs == "/dev/stdin" || abs.rfind("/dev/fd/", 0) == 0 ||
                      (abs.rfind("/proc/", 0) == 0 && fd != std::string::npos &&
                       abs.find('/', 6) == fd);  // /proc/<pid or self>/fd/N
  if (ec || stream || !std::filesystem::is_regular_file(name, ec)) return {};
  return std::filesystem::path(name).parent_path();
}

void resolve_table_files(nlohmann::json& j, const std::filesystem::path& dir) {
  if (j.is_object()) {
    const auto type = j.find("type"), file = j.find("file");
    if (type != j.end() && *type == "table" && file != j.end() && file->is_string()) {
      const std::filesystem::path p = file->get<std::string>();
      if (p.is_relative() && !dir.empty()) *file = (dir / p).string();
    }
  }
  if (j.is_structured())
    for (auto& v : j) resolve_table_files(v, dir);
}

}  // namespace frictionctl::io
