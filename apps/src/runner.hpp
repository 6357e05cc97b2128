#pragma once
// `geosph run` and `geosph check`: from a read case to output files, progress and an exit code.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geosph/scene/case_spec.hpp"
#include "geosph/core/exec/spaces.hpp"

namespace geosph::app {

using scene::CaseSpec;

struct RunOptions {
  std::filesystem::path case_file;
  std::filesystem::path out_dir;
  exec::Backend backend = exec::Backend::openmp;
  int threads = 0;  // 0: OpenMP's default
  bool quiet = false;
  bool overwrite = false;
  bool profile = false;  // run: fence at the phase timers (exec::phase_fences; GEOSPH_PROFILE=1 too)
  bool pass_times = false;  // run: time every pass by call site (exec::pass_times; GEOSPH_PASS_TIMES=1 too)
  std::optional<std::filesystem::path> resume;
  std::vector<std::string> overrides;
  std::string effective_config;  // the case after overrides, recorded in run.json
  int sample_steps = 5;          // check: steps timed for the cost estimate (0: none)
  double wall_limit = 0;         // run: stop after the step that passes this many wall seconds,
                                 // with a checkpoint to resume from (0: none)
};

/// Runs the case; returns an ExitCode. Errors are printed to stderr.
int run_case(const CaseSpec& spec, const RunOptions& options);

/// Prints what the case would build (particles, memory, time step) without running it.
int check_case(const CaseSpec& spec, const RunOptions& options);

}  // namespace geosph::app
