#pragma once
// Whether the program was started as one of several MPI ranks (mpirun, mpiexec, srun), read from
// the launcher's environment without initialising MPI. `geosph run` steps a case on one rank; N
// copies of it would each run the whole case into the same output directory, so it refuses to
// start (docs/parallel.md: ranks are reached from the library for now).
namespace geosph::app {

struct LauncherRanks {
  int size = 1;  // ranks the launcher started (1: not under a launcher, or one rank)
  int rank = 0;  // this process's rank
};

/// From OMPI_COMM_WORLD_SIZE/RANK (Open MPI), PMI_SIZE/PMI_RANK (MPICH, Intel MPI) or
/// SLURM_STEP_NUM_TASKS/SLURM_PROCID (srun); the first that is set.
LauncherRanks launcher_ranks();

}  // namespace geosph::app
