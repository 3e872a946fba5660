#include "strata/cli/python_script.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "strata/core/error.h"
#include "strata/scene/printable.h"

extern char** environ;

namespace strata {

namespace fs = std::filesystem;

namespace {
std::vector<fs::path>& extraScriptPlaces() {
  static std::vector<fs::path> places;
  return places;
}
}  // namespace

void addScriptPlace(const std::string& directory) { extraScriptPlaces().push_back(directory); }

std::string scriptPath(const std::string& name) {
  std::error_code ec;
  std::vector<fs::path> places = extraScriptPlaces();
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = exe.parent_path();
    places.push_back(dir.parent_path() / "share/strata/scripts");
    places.push_back(dir / "share/strata/scripts");
  }
  std::string looked;
  for (const fs::path& place : places) {
    const fs::path script = place / name;
    if (fs::is_regular_file(script, ec)) return script.string();
    looked += (looked.empty() ? "" : ", ") + place.lexically_normal().string();
  }
  throw InputError(
      name, "",
      "the script is not installed (looked in " +
          (looked.empty() ? std::string("no place: /proc/self/exe unreadable") : looked) + ")");
}

namespace {

std::string interpreter() {
  if (const char* given = std::getenv("STRATA_PYTHON"); given && *given) return given;
  return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
}

// The last non-empty line of `text`.
std::string lastLine(const std::string& text) {
  size_t end = text.find_last_not_of("\r\n");
  if (end == std::string::npos) return "";
  const size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

}  // namespace

void runPythonScript(const std::string& script, const std::vector<std::string>& args,
                     const std::string& blame) {
  const std::string python = interpreter();
  std::vector<std::string> all = {python, script};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);

  int pipeFds[2];
  if (pipe2(pipeFds, O_CLOEXEC) != 0)
    throw InputError(blame, "", fmt::format("cannot run {}: {}", script, std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipeFds[1], STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipeFds[1]);
  std::string err;
  if (spawned == 0) {
    char buffer[4096];
    for (ssize_t n; (n = read(pipeFds[0], buffer, sizeof buffer)) != 0;) {
      if (n > 0)
        err.append(buffer, size_t(n));
      else if (errno != EINTR)
        break;
    }
  }
  close(pipeFds[0]);
  if (spawned != 0)
    throw InputError(blame, "",
                     fmt::format("cannot start {} for {}: {}", python,
                                 fs::path(script).filename().string(), std::strerror(spawned)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  const std::string how = WIFEXITED(status)
                              ? fmt::format("exited with status {}", WEXITSTATUS(status))
                              : fmt::format("was killed by signal {}", WTERMSIG(status));
  const std::string why = lastLine(err);
  if ((WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) ||
      (WIFEXITED(status) && WEXITSTATUS(status) == 130))
    throw ScriptInterrupted(blame, "", fs::path(script).filename().string() + " was interrupted");
  throw InputError(blame, "",
                   fmt::format("{} {}{}", fs::path(script).filename().string(), how,
                               why.empty() ? "" : ": " + printable(why)));
}

}  // namespace strata
