// geosph: run, check and describe SPH geomechanics cases.
//   geosph run CASE.toml [--out DIR] [--set k=v ...] [--device cpu|serial|cuda] [--threads N]
//                        [--resume CKPT] [--wall-limit SECONDS] [--quiet] [--overwrite]
//   geosph check CASE.toml [--set k=v ...]
//   geosph info
// Exit codes: apps/src/exit_codes.hpp (0 ok, 1 run failed, 2 bad input, 3 I/O, 4 no device,
// 5 stopped at the wall limit).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <optional>
#include <string>

#include "build_info.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/scene/case_spec.hpp"
#include "exit_codes.hpp"
#include "info.hpp"
#include "launcher.hpp"
#include "runner.hpp"

using namespace geosph;
using namespace geosph::app;
using geosph::scene::read_case;

int main(int argc, char** argv) {
  CLI::App cli{"geosph: mixed total/updated Lagrangian SPH for geomechanics"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", fmt::format("geosph {} (git {})", build_info::version, build_info::git_revision));
  // An unknown first word is named as an unknown sub-command (CLI11 would say "arguments were
  // not expected").
  if (argc > 1 && argv[1][0] != '-') {
    const std::string sub = argv[1];
    if (sub != "run" && sub != "check" && sub != "info") {
      fmt::print(stderr, "geosph: error: unknown sub-command '{}' (known: run, check, info; geosph --help)\n", sub);
      return exit_bad_input;
    }
  }
  RunOptions opt;
  std::string device = "cpu";
  std::string resume;
  std::string out;

  auto* run = cli.add_subcommand("run", "run a case");
  auto* check = cli.add_subcommand("check", "validate a case and print what it would build");
  auto* info = cli.add_subcommand("info", "build, backends, devices and dependency versions");
  for (auto* sub : {run, check}) {
    sub->add_option("case", opt.case_file, "case file (TOML)")->required();
    sub->add_option("--set", opt.overrides, "override a case key: --set key.path=value (repeatable)");
  }
  run->add_option("--out", out, "output directory (default: out/<case name>)");
  run->add_option("--device", device, "cpu (OpenMP), serial or cuda")->check(CLI::IsMember({"cpu", "openmp", "serial", "cuda", "gpu"}));
  run->add_option("--threads", opt.threads, "OpenMP threads, 0 to 1024 (default 0: all cores)")->check(CLI::Range(0, 1024));
  run->add_option("--resume", resume, "restart from a checkpoint written by an earlier run");
  run->add_option("--wall-limit", opt.wall_limit,
                  "stop after the step that passes this many wall seconds from the start, with a checkpoint and run.json "
                  "to go on from (--resume); exit code 5 (a batch job's or a lease's time)")
      ->check(CLI::PositiveNumber);
  run->add_flag("--quiet", opt.quiet, "no progress line");
  run->add_flag("--overwrite", opt.overwrite, "reuse an output directory that holds an earlier run");
  run->add_flag("--profile", opt.profile,
                "fence the GPU at each phase timer, so that run.json's phases are its time in each (slower; "
                "also GEOSPH_PROFILE=1)");
  run->add_flag("--pass-times", opt.pass_times,
                "time every pass by the source line that launches it (on a GPU by events, without fences) and write "
                "the times per step to run.json's performance.pass_times (also GEOSPH_PASS_TIMES=1)");
  check->add_option("--sample-steps", opt.sample_steps,
                    "steps timed on this machine's cores for the run's cost estimate (0: none; default 5)")
      ->check(CLI::Range(0, 1000));

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? exit_ok : exit_bad_input;
  }

  // Under mpirun (or srun) `geosph run` is one run on the ranks (docs/parallel.md "The program on
  // ranks"): MPI is initialised here, and only then; one rank needs no MPI at run time.
  std::optional<par::MpiSession> mpi;
  const LauncherRanks ranks = launcher_ranks();
  if (run->parsed() && ranks.size > 1) {
    if (!par::built_with_mpi()) {
      if (ranks.rank == 0)
        fmt::print(stderr, "geosph: error: started as {} MPI ranks, but this geosph was built without MPI (its copies would "
                           "each run the whole case into the same output): install openmpi and rebuild, or run it without "
                           "mpirun\n", ranks.size);
      return exit_bad_input;
    }
    mpi.emplace(argc, argv);
    // An MPI that is not the launcher's (MPICH's mpiexec with an Open MPI build, say) gives each
    // process a world of one: N whole runs into one directory. Refused on every process.
    if (const int world = par::Communicator::world().size(); world != ranks.size) {
      if (ranks.rank == 0)
        fmt::print(stderr, "geosph: error: the launcher started {} ranks, but this geosph's MPI sees {}: its MPI is not the "
                           "launcher's (use the mpirun of the MPI geosph was built with: `geosph info`)\n", ranks.size, world);
      return exit_bad_input;
    }
  }
  // (a case that cannot be read is every rank's error alike: rank 0 says it)
  const bool speaks = ranks.size == 1 || ranks.rank == 0;
  // `check` is one rank's (it builds the case on this machine's cores as one rank would): under a
  // launcher the first rank checks, the others leave at once (the launcher returns rank 0's code).
  if (check->parsed() && ranks.size > 1 && ranks.rank != 0) return exit_ok;

  try {
    if (info->parsed()) {
      print_info(std::cout);
      return exit_ok;
    }
    opt.backend = exec::parse_backend(device);
    if (!resume.empty()) opt.resume = resume;
    const auto doc = config::Document::load(opt.case_file, opt.overrides);
    const CaseSpec spec = read_case(doc);
    opt.effective_config = doc.dump_toml();
    opt.out_dir = out.empty() ? std::filesystem::path("out") / spec.name : std::filesystem::path(out);
    return run->parsed() ? run_case(spec, opt) : check_case(spec, opt);
  } catch (const config::ConfigError& e) {
    if (speaks) fmt::print(stderr, "geosph: error: {}\n", e.what());
    return exit_bad_input;
  } catch (const std::invalid_argument& e) {
    if (speaks) fmt::print(stderr, "geosph: error: {}\n", e.what());
    return exit_bad_input;
  } catch (const std::logic_error& e) {
    fmt::print(stderr, "geosph: internal error (please report it): {}\n", e.what());
    return exit_internal;
  } catch (const std::exception& e) {
    fmt::print(stderr, "geosph: error: {}\n", e.what());
    return exit_run_failed;
  }
}
