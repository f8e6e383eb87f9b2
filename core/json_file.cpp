// Reading and writing Duet's files: parse with line and column, write atomically (core/json_file.hpp).
#include "core/json_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace duet {

using nlohmann::json;

std::string read_text_file(const std::string& path) { return read_input_file(path, FileKind::results); }

json read_json_file(const std::string& path, FileKind kind) {
  const std::string text = read_input_file(path, kind);
  check_json_depth(text, path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based; give line and column, which is what an editor shows.
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const auto colon = what.find("syntax error");
    if (colon != std::string::npos) what = what.substr(colon);
    throw InputError(path, "", "invalid JSON at line " + std::to_string(line) + ", column " +
                                   std::to_string(column) + ": " + what);
  } catch (const json::exception& e) {
    throw InputError(path, "", std::string("invalid JSON: ") + e.what());
  }
}

std::string non_finite_at(const json& j, const std::string& pointer) {
  if (j.is_number_float()) return std::isfinite(j.get<double>()) ? "" : (pointer.empty() ? "/" : pointer);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::string at = non_finite_at(it.value(), pointer + "/" + it.key()); !at.empty()) return at;
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      if (std::string at = non_finite_at(j[i], pointer + "/" + std::to_string(i)); !at.empty()) return at;
  return "";
}

std::string dump_pretty(const json& j) {
  // nlohmann writes NaN and infinities as null: no file of Duet's may carry one unnoticed.
  if (const std::string at = non_finite_at(j); !at.empty())
    throw std::logic_error("a non-finite number would be written (as null) at " + at);
  return j.dump(1) + "\n";
}

namespace {

// The process's umask, without changing it (umask() sets it, and other
// threads may be creating files meanwhile): Linux reports it in /proc.
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8) & 0777);
  return 022;
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  // The last guard of the output rule (core/file_rules.hpp): rename() would
  // replace whatever sits at the name, a device node or a FIFO included.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError(path, "", std::string(S_ISLNK(st.st_mode) ? "is a symbolic link" : "is not a regular file") +
                                   ": it is never replaced");
  // mkstemp creates a new file (O_CREAT | O_EXCL): it never opens, and so
  // never writes through, whatever already sits at a name, a symlink included.
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw InputError(path, "", "cannot be written (check the folder exists and is writable)");
  const auto discard = [&](int open_fd, const std::string& message) {
    if (open_fd >= 0) ::close(open_fd);
    ::unlink(tmp.c_str());
    throw InputError(path, "", message);
  };
  // mkstemp's mode is 0600; give the file the mode an ordinary new file gets.
  if (::fchmod(fd, static_cast<mode_t>(0666 & ~current_umask())) != 0) discard(fd, "cannot be written (fchmod failed)");
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) discard(fd, "writing failed");
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) discard(-1, "writing failed");
  if (::rename(tmp.c_str(), path.c_str()) != 0) discard(-1, "cannot be replaced (rename from " + tmp + " failed)");
}

}  // namespace duet
