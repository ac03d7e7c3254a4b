#include "script.hpp"

#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace msfam::cli {

namespace fs = std::filesystem;

fs::path find_script(const std::string& name, const char* env_override) {
  if (env_override != nullptr)
    if (const char* env = std::getenv(env_override)) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / ".." / "share" / "msfam" / name;
    if (fs::is_regular_file(installed)) return installed;
  }
  return fs::path(MSFAM_SOURCE_DIR) / "tools" / name;
}

std::string python_interpreter() {
  if (const char* env = std::getenv("MSFAM_PYTHON")) return env;
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

ScriptResult run_script(const fs::path& script, const std::vector<std::string>& args) {
  const std::string py = python_interpreter();
  std::vector<std::string> all = {py, script.string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  // stderr to a private temporary file (mkstemp), read back for the message.
  std::string err_path = (fs::temp_directory_path() / "msfam-script-XXXXXX").string();
  const int fd = ::mkstemp(err_path.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file for " + script.string());
  ::close(fd);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, py.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  if (rc == 0) waitpid(pid, &status, 0);
  ScriptResult res;
  {
    std::ifstream e(err_path);
    for (std::string line; std::getline(e, line);)
      if (!line.empty()) res.last_error = line;
  }
  std::error_code ec;
  fs::remove(err_path, ec);
  if (rc != 0) throw std::runtime_error("cannot run " + py + " " + script.string());
  res.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return res;
}

}  // namespace msfam::cli
