#include "experiments/analysis_call.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace duet {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q(1, '\'');
  for (char c : s) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

std::string python_interpreter() {
  if (const char* env = std::getenv("DUET_PYTHON")) return env;
  // Debian's interpreter sees Debian's numpy/scipy/matplotlib; a pyenv
  // python3 earlier on PATH would not.
  std::error_code ec;
  return std::filesystem::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
}

}  // namespace

std::string analysis_script(const std::string& script) {
  std::error_code ec;
  if (const char* env = std::getenv("DUET_ANALYSIS")) {
    const std::filesystem::path named(env);
    return named.filename() == script ? named.string() : (named.parent_path() / script).string();
  }
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share/duet/analysis" / script;
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  return std::string(DUET_SOURCE_DIR) + "/analysis/" + script;
}

std::string run_analysis(const std::string& script, const std::vector<std::string>& args, const std::string& who,
                         bool echo) {
  std::string command = shell_quote(python_interpreter()) + " " + shell_quote(analysis_script(script));
  for (const std::string& arg : args) command += " " + (arg.rfind("--", 0) == 0 ? arg : shell_quote(arg));
  if (echo) std::fprintf(stderr, "%s: %s\n", who.c_str(), command.c_str());
  std::fflush(stdout);
  std::fflush(stderr);
  const int status = std::system((command + " >&2").c_str());
  if (status == 0) return "";
  return status == -1            ? "could not be started"
         : WIFEXITED(status)     ? "exited with status " + std::to_string(WEXITSTATUS(status))
         : WIFSIGNALED(status)   ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                 : "failed";
}

}  // namespace duet
