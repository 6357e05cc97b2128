#pragma once
// Exit codes of the geosph program (docs/user-guide.md lists them).
namespace geosph::app {
enum ExitCode : int {
  exit_ok = 0,
  exit_run_failed = 1,    // the run started but stopped early: non-finite state, solver failure
  exit_bad_input = 2,     // case file, --set override or command line rejected
  exit_io_error = 3,      // output directory or file could not be written / read
  exit_no_device = 4,     // --device cuda without a CUDA build or without a visible GPU
  exit_wall_limit = 5,    // stopped at --wall-limit with a checkpoint to go on from (--resume)
  exit_internal = 70,     // a bug: an exception nobody expected
};
}  // namespace geosph::app
