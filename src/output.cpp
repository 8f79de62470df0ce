#include <cctype>
#include "frictionctl/io/output.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace frictionctl::io {

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error("cannot " + what + " '" + path + "': " + std::strerror(errno));
}

// Temporary files that a fatal signal must not leave behind. The handler only reads these
// fixed buffers and calls unlink (async-signal-safe); a slot is filled before it is marked used.
constexpr int kSlots = 16;
constexpr std::size_t kPathMax = 4096;
char g_tmp[kSlots][kPathMax];
volatile std::sig_atomic_t g_used[kSlots];
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kNumSignals = sizeof kSignals / sizeof kSignals[0];
struct sigaction g_old[kNumSignals];
bool g_installed[kNumSignals];
int g_live = 0;
std::mutex g_mutex;

extern "C" void remove_temporaries_and_die(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i]) ::unlink(g_tmp[i]);
  std::signal(sig, SIG_DFL);  // re-raised when the handler returns: the exit status names the signal
  std::raise(sig);
}

/// Registers a temporary file for removal on SIGINT/SIGTERM/SIGHUP; -1 when no slot is free.
/// A signal whose handler is not the default (Python's SIGINT handler, say) is left alone: that
/// program turns the signal into an exception, and the destructor removes the file.
int register_temporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (path.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    if (g_used[i]) continue;
    std::memcpy(g_tmp[i], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);  // the path is complete before the handler may read it
    g_used[i] = 1;
    if (g_live++ == 0) {
      for (int s = 0; s < kNumSignals; ++s) {
        struct sigaction cur {};
        g_installed[s] = false;
        if (::sigaction(kSignals[s], nullptr, &cur) != 0 || cur.sa_handler != SIG_DFL) continue;
        struct sigaction sa {};
        sa.sa_handler = remove_temporaries_and_die;
        sigemptyset(&sa.sa_mask);
        for (int sig : kSignals) sigaddset(&sa.sa_mask, sig);
        g_installed[s] = ::sigaction(kSignals[s], &sa, &g_old[s]) == 0;
      }
    }
    return i;
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_used[slot] = 0;
  if (--g_live == 0)
    for (int s = 0; s < kNumSignals; ++s)
      if (g_installed[s]) ::sigaction(kSignals[s], &g_old[s], nullptr);
}

/// Blocks the signals above for a scope: the renames of a commit run to the end, a pending
/// signal is delivered afterwards.
class SignalBlock {
 public:
  SignalBlock() {
    sigset_t set;
    sigemptyset(&set);
    for (int sig : kSignals) sigaddset(&set, sig);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t old_;
};

std::string parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

void sync_dir(const std::string& path) {  // makes the renames durable; best effort
  const int fd = ::open(parent_dir(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

template <typename Sink>
void csv_lines(const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns, Sink&& sink) {
  if (names.size() != columns.size()) throw std::invalid_argument("write_csv: names and columns differ in number");
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (const auto& c : columns)
    if (c.size() != rows) throw std::invalid_argument("write_csv: columns differ in length");
  std::string line;
  for (std::size_t j = 0; j < names.size(); ++j) line += (j ? "," : "") + names[j];
  sink(line + "\n");
  for (std::size_t i = 0; i < rows; ++i) {
    line.clear();
    for (std::size_t j = 0; j < columns.size(); ++j) {
      if (j) line += ',';
      line += format_double(columns[j][i]);
    }
    line += '\n';
    sink(line);
  }
}
}  // namespace

namespace {
/// Why an existing `path` must not be replaced by a rename, or nullptr when it may (absent or a
/// regular file): a rename would put a regular file in place of a directory, a symbolic link, a
/// device such as /dev/null, a FIFO or a socket instead of writing through it.
const char* not_replaceable(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return nullptr;
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  if (S_ISLNK(st.st_mode)) return "is a symbolic link: refusing to replace it (give the path it points to)";
  return "exists and is not a regular file (a device, FIFO or socket): refusing to replace it";
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (const char* why = not_replaceable(path_)) throw std::runtime_error("'" + path_ + "' " + why);
  tmp_ = path_ + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  slot_ = register_temporary(tmp_);  // before the file exists: no window without cleanup
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) {
    const int err = errno;
    unregister_temporary(slot_);
    errno = err;
    fail("write", path_);
  }
}

AtomicFile::~AtomicFile() {
  if (f_) std::fclose(f_);
  if (!committed_) std::remove(tmp_.c_str());
  unregister_temporary(slot_);
}

void AtomicFile::write(const std::string& s) {
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size()) fail("write", path_);
}

void AtomicFile::finish() {
  if (finished_) return;
  const bool flushed = std::fflush(f_) == 0;
  // fsync before the rename: a crash must not leave an empty file under the final name
  const bool synced = flushed && ::fsync(::fileno(f_)) == 0;
  const int err = errno;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!synced) errno = err;
  if (!flushed || !synced || !closed) fail("write", path_);
  finished_ = true;
}

void AtomicFile::commit() { commit_together({this}); }

void commit_together(const std::vector<AtomicFile*>& files) {
  for (AtomicFile* f : files) f->finish();
  const SignalBlock block;
  const std::string pid = std::to_string(static_cast<long>(::getpid()));
  // Hard links to the current files, so a failed rename further on can put them back.
  std::vector<std::string> backup(files.size());
  std::vector<bool> existed(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    struct stat st {};
    existed[i] = ::lstat(files[i]->path_.c_str(), &st) == 0;
    if (existed[i] && S_ISREG(st.st_mode) && files.size() > 1) {
      const std::string b = files[i]->path_ + ".old-" + pid;
      ::unlink(b.c_str());
      if (::link(files[i]->path_.c_str(), b.c_str()) == 0) backup[i] = b;
    }
  }
  auto drop_backups = [&backup] {
    for (const auto& b : backup)
      if (!b.empty()) ::unlink(b.c_str());
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (std::rename(files[i]->tmp_.c_str(), files[i]->path_.c_str()) == 0) continue;
    const int err = errno;
    for (std::size_t j = 0; j < i; ++j) {  // undo the renames done so far
      if (!backup[j].empty()) {
        if (std::rename(backup[j].c_str(), files[j]->path_.c_str()) == 0) backup[j].clear();
      } else if (!existed[j]) {
        ::unlink(files[j]->path_.c_str());
      }
    }
    drop_backups();
    errno = err;
    fail("rename into", files[i]->path_);
  }
  for (AtomicFile* f : files) {
    f->committed_ = true;
    unregister_temporary(f->slot_);  // the name is the target's now
    f->slot_ = -1;
  }
  drop_backups();
  for (AtomicFile* f : files) sync_dir(f->path_);
}

void check_writable(const std::string& path) {
  AtomicFile probe(path);  // creates and removes the temporary file
}

void check_output_path(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("empty path");
  if (path.back() == '/') throw std::invalid_argument("'" + path + "' names a directory, not a file");
  if (const char* why = not_replaceable(path)) throw std::invalid_argument("'" + path + "' " + why);
  try {
    check_writable(path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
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

void write_csv(std::FILE* out, const std::vector<std::string>& names,
               const std::vector<std::vector<double>>& columns) {
  csv_lines(names, columns, [out](const std::string& line) {
    if (std::fwrite(line.data(), 1, line.size(), out) != line.size())
      throw std::runtime_error(std::string("cannot write the CSV: ") + std::strerror(errno));
  });
  if (std::fflush(out) != 0) throw std::runtime_error(std::string("cannot write the CSV: ") + std::strerror(errno));
}

void write_csv(const std::string& path, const std::vector<std::string>& names,
               const std::vector<std::vector<double>>& columns) {
  AtomicFile out(path);
  csv_lines(names, columns, [&out](const std::string& line) { out.write(line); });
  out.commit();
}

void write_text(const std::string& path, const std::string& text) {
  AtomicFile out(path);
  out.write(text);
  out.commit();
}

std::string sidecar_path(const std::string& csv) {
  const auto slash = csv.find_last_of('/');
  const auto dot = csv.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) return csv.substr(0, dot) + ".json";
  return csv + ".json";
}

OutputTarget output_target(const std::string& out, bool given, bool with_sidecar) {
  OutputTarget t;
  if (!given) return t;
  if (out.empty())
    throw std::invalid_argument("--out: empty path (-o - writes the CSV to standard output, -o /dev/null discards it)");
  if (out == "-" || out == "/dev/stdout") {  // /dev/stdout is a symlink: written through, not replaced
    t.kind = OutputTarget::Kind::stdout_;
    return t;
  }
  if (out == "/dev/null") {
    t.kind = OutputTarget::Kind::discard;
    return t;
  }
  auto check = [](const std::string& path, const std::string& role) {
    try {
      check_output_path(path);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--out" + role + ": " + e.what());
    }
  };
  check(out, "");
  t.kind = OutputTarget::Kind::file;
  t.csv = out;
  if (with_sidecar) {
    t.sidecar = sidecar_path(out);
    if (t.sidecar == out)
      throw std::invalid_argument("--out: '" + out + "' is the name of its own JSON sidecar; give the trace a .csv name");
    check(t.sidecar, " (the JSON sidecar of '" + out + "')");
  }
  return t;
}

namespace {

std::uint32_t crc32(const std::string& data) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put16(std::string& s, std::uint32_t v) {
  s.push_back(static_cast<char>(v & 0xFF));
  s.push_back(static_cast<char>((v >> 8) & 0xFF));
}
void put32(std::string& s, std::uint32_t v) {
  put16(s, v & 0xFFFF);
  put16(s, v >> 16);
}

/// One column as a NumPy .npy file (format 1.0, little-endian float64, 1-D).
std::string npy(const std::vector<double>& col) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(col.size()) + ",), }";
  while ((10 + header.size() + 1) % 64 != 0) header.push_back(' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  put16(out, static_cast<std::uint32_t>(header.size()));
  out += header;
  const std::size_t at = out.size();
  out.resize(at + 8 * col.size());
  const std::uint16_t probe = 1;
  const bool little = *reinterpret_cast<const unsigned char*>(&probe) == 1;
  for (std::size_t i = 0; i < col.size(); ++i) {
    unsigned char b[8];
    std::memcpy(b, &col[i], 8);
    for (int k = 0; k < 8; ++k) out[at + 8 * i + static_cast<std::size_t>(k)] = static_cast<char>(little ? b[k] : b[7 - k]);
  }
  return out;
}

/// The columns as a NumPy .npz archive (a zip of "<name>.npy" files, stored uncompressed), which
/// numpy.load and fc.read_trace read back in column order.
void write_npz(AtomicFile& f, const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns) {
  std::string central;
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string name = names[i] + ".npy";
    const std::string data = npy(columns[i]);
    if (offset + data.size() + 30 + name.size() > 0xFFFFFFFFull)
      throw std::runtime_error(f.path() + ": an .npz trace over 4 GiB needs zip64, which is not written; use .csv");
    const std::uint32_t crc = crc32(data), size = static_cast<std::uint32_t>(data.size());
    std::string local;
    put32(local, 0x04034b50u);
    put16(local, 20);  // version needed
    put16(local, 0);   // flags
    put16(local, 0);   // stored
    put16(local, 0);   // time
    put16(local, 0x21);  // date: 1980-01-01
    put32(local, crc);
    put32(local, size);
    put32(local, size);
    put16(local, static_cast<std::uint32_t>(name.size()));
    put16(local, 0);
    local += name;
    f.write(local);
    f.write(data);
    put32(central, 0x02014b50u);
    put16(central, 20);
    put16(central, 20);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0x21);
    put32(central, crc);
    put32(central, size);
    put32(central, size);
    put16(central, static_cast<std::uint32_t>(name.size()));
    put16(central, 0);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0);
    put32(central, 0);
    put32(central, static_cast<std::uint32_t>(offset));
    central += name;
    offset += local.size() + data.size();
  }
  std::string end;
  put32(end, 0x06054b50u);
  put16(end, 0);
  put16(end, 0);
  put16(end, static_cast<std::uint32_t>(names.size()));
  put16(end, static_cast<std::uint32_t>(names.size()));
  put32(end, static_cast<std::uint32_t>(central.size()));
  put32(end, static_cast<std::uint32_t>(offset));
  put16(end, 0);
  f.write(central);
  f.write(end);
}

/// Whether s ends with the lower-case `suffix`, in any case (x.npz, x.NPZ).
bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

}  // namespace

void write_output(const OutputTarget& target, const std::vector<std::string>& names,
                  const std::vector<std::vector<double>>& columns, const std::string& sidecar_text) {
  switch (target.kind) {
    case OutputTarget::Kind::none:
    case OutputTarget::Kind::discard:
      return;
    case OutputTarget::Kind::stdout_:
      write_csv(stdout, names, columns);
      return;
    case OutputTarget::Kind::file:
      break;
  }
  AtomicFile csv(target.csv);
  if (ends_with(target.csv, ".npz")) write_npz(csv, names, columns);  // binary, for numpy and pandas
  else csv_lines(names, columns, [&csv](const std::string& line) { csv.write(line); });
  if (target.sidecar.empty()) {
    csv.commit();
    return;
  }
  AtomicFile side(target.sidecar);
  side.write(sidecar_text);
  commit_together({&csv, &side});
}

}  // namespace frictionctl::io
