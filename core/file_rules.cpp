#include "core/file_rules.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/json_io.hpp"

namespace duet {
namespace {

struct Bound {
  FileKind kind;
  const char* name;
  std::uintmax_t bytes;
};

constexpr std::uintmax_t kMiB = 1024 * 1024;

// The bounds are generous: the largest files Duet writes are results files of
// studies (tens of MB) and instance sets of a million draws (about 1 GB at N = 128).
constexpr Bound kBounds[] = {
    {FileKind::instances, "instances file", 1024 * kMiB},
    {FileKind::results, "results file", 2048 * kMiB},
    {FileKind::plan, "study plan", 1 * kMiB},
    {FileKind::trajectory, "trajectory file", 256 * kMiB},
    {FileKind::model, "duration model", 16 * kMiB},
    {FileKind::scene, "scene file", 64 * kMiB},
    {FileKind::index, "study index", 64 * kMiB},
};

const Bound& bound(FileKind kind) {
  for (const Bound& b : kBounds)
    if (b.kind == kind) return b;
  return kBounds[0];
}

std::string size_text(std::uintmax_t bytes) {
  char buffer[32];
  if (bytes >= kMiB) std::snprintf(buffer, sizeof buffer, "%.0f MiB", static_cast<double>(bytes) / kMiB);
  else std::snprintf(buffer, sizeof buffer, "%ju bytes", bytes);
  return buffer;
}

// What a non-regular file is, for messages.
const char* what_it_is(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

void check_writable_folder(const std::string& out) {
  std::filesystem::path p = std::filesystem::absolute(out);
  std::error_code ec;
  while (!std::filesystem::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  if (!std::filesystem::is_directory(p, ec) || ::access(p.c_str(), W_OK | X_OK) != 0)
    throw InputError(out, "", "cannot be written (" + p.string() + " is not a writable folder)");
}

std::uintmax_t max_file_bytes(FileKind kind) { return bound(kind).bytes; }
const char* file_kind_name(FileKind kind) { return bound(kind).name; }

std::string read_input_file(const std::string& path, FileKind kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, "", std::string("cannot open the ") + file_kind_name(kind) + " (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw InputError(path, "", std::string("is ") + what_it_is(st) + ", not a file (only regular files are read)");
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_file_bytes(kind))
    throw InputError(path, "", std::string("is ") + size_text(size) + ", more than a " + file_kind_name(kind) + " may be (" +
                                   size_text(max_file_bytes(kind)) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open the ") + file_kind_name(kind));
  std::string text;
  text.resize(static_cast<std::size_t>(size));
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size) throw InputError(path, "", "cannot be read");
  return text;
}

void check_json_depth(const std::string& text, const std::string& path) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(path, "", "nests JSON more than " + std::to_string(kMaxJsonDepth) + " levels deep");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

void check_instance_set_size(long long count, int objects, const std::string& file, const std::string& pointer) {
  const double bytes = static_cast<double>(count) * (100.0 * objects + 200.0);
  if (bytes > static_cast<double>(max_file_bytes(FileKind::instances)))
    throw InputError(file, pointer, std::to_string(count) + " instances of " + std::to_string(objects) + " objects make about " +
                                        size_text(static_cast<std::uintmax_t>(bytes)) + ", more than an instances file may be (" +
                                        size_text(max_file_bytes(FileKind::instances)) + "): draw fewer, or several sets");
}

bool is_results_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[40] = {};
  in.read(head, sizeof head - 1);
  return std::string(head, static_cast<std::size_t>(in.gcount())).rfind("{\"format\":\"duet.results/1\"", 0) == 0;
}

void check_output(const std::string& flag, const std::string& path, OutputKind kind, const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError(flag, "", "is empty");
  struct stat out {}, link {};
  const bool folder = kind == OutputKind::folder;
  // A file is never written through a symlink, nor does it replace one (a
  // rename would replace the link: /dev/stdout is one).  A folder may be a link.
  const bool is_link = ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode);
  if (::stat(path.c_str(), &out) != 0) {
    if (is_link && !folder) throw InputError(path, "", "is a symbolic link (dangling): " + flag + " never replaces one");
    // Nothing there yet (a dangling symlink is replaced, not followed): a file
    // needs its folder; a folder, a writable folder to be created in.
    std::error_code ec;
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!folder && !parent.empty() && !std::filesystem::is_directory(parent, ec))
      throw InputError(path, "", "its folder does not exist (" + flag + ")");
    if (folder) check_writable_folder(path);
    return;
  }
  if (folder && !S_ISDIR(out.st_mode))
    throw InputError(path, "", std::string("is not a folder: it is ") + (S_ISREG(out.st_mode) ? "a file" : what_it_is(out)) + " (" + flag + ")");
  if (!folder && !S_ISREG(out.st_mode))
    throw InputError(path, "", std::string("is ") + what_it_is(out) + ": " + flag + " must name a regular file, which is replaced");
  for (const std::string& input : inputs) {
    struct stat in {};
    if (input.empty() || ::stat(input.c_str(), &in) != 0) continue;
    if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
      throw InputError(path, "", "is the command's input " + input + ": " + flag + " would replace it (choose another name)");
  }
  if (is_link && !folder)
    throw InputError(path, "", "is a symbolic link: " + flag + " is never written through one nor replaces it (give the file itself)");
  if (kind == OutputKind::file && is_results_file(path))
    throw InputError(path, "", "is a results file: " + flag + " would replace it by another kind of file (choose another name)");
}

}  // namespace duet
