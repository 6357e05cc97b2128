#pragma once
// A shell command run by the tests that drive the geosph program (the program tests, the
// extremes through the program, the program on MPI ranks): its exit code and its stdout and
// stderr together.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace geosph_test {

struct ShellResult {
  int code;            // the exit status, -1 when the command did not exit (a signal)
  std::string output;  // stdout and stderr, interleaved as written
};

/// Runs `command` through the shell with its output sent to a scratch file named after this
/// process (tests of one executable run one after another), read back and removed.
inline ShellResult run_shell(const std::string& command) {
  const std::filesystem::path log = std::filesystem::temp_directory_path() / ("geosph_shell_" + std::to_string(::getpid()) + ".log");
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  std::stringstream ss;
  ss << std::ifstream(log).rdbuf();
  std::filesystem::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

}  // namespace geosph_test
