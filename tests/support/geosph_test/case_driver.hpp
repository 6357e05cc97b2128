#pragma once
// Support for the case tests (tests/unit/cases): run a driver script through the shell and check
// that what it needs is there (the built geosph program, Debian's python3 with numpy and h5py for
// the analysis). A missing piece is a test failure that says what to install, never a skip.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace geosph_test {

inline const std::filesystem::path source_dir = GEOSPH_SOURCE_DIR;
inline const std::filesystem::path geosph_program = std::filesystem::path(GEOSPH_BINARY_DIR) / "apps" / "geosph";

struct Shell {
  int code;
  std::string output;
};

/// Runs `cmd` with /bin/sh, stdout and stderr together.
inline Shell shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// True when the program is built and /usr/bin/python3 has numpy and h5py; otherwise records a
/// failure naming what is missing.
inline bool case_tools_available() {
  const Shell py = shell("/usr/bin/python3 -c 'import numpy, h5py'");
  if (py.code != 0) {
    ADD_FAILURE() << "these tests need /usr/bin/python3 with numpy and h5py (Debian: apt-get install python3-numpy "
                     "python3-h5py):\n"
                  << py.output;
    return false;
  }
  if (!std::filesystem::exists(geosph_program)) {
    ADD_FAILURE() << "the geosph program is not built: " << geosph_program;
    return false;
  }
  return true;
}

}  // namespace geosph_test
