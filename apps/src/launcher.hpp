#pragma once
// Whether the program was started as one of several MPI ranks (mpirun, mpiexec, srun), read from
// the launcher's environment without initialising MPI: main initialises MPI only under a launcher
// of more than one rank (one rank needs no MPI at run time), refuses where the build has no MPI
// or MPI sees another number of ranks (N copies would each run the whole case into one output
// directory), and lets `check` run on the first rank alone (docs/parallel.md "The program on ranks").
namespace geosph::app {

struct LauncherRanks {
  int size = 1;  // ranks the launcher started (1: not under a launcher, or one rank)
  int rank = 0;  // this process's rank
};

/// From OMPI_COMM_WORLD_SIZE/RANK (Open MPI), PMI_SIZE/PMI_RANK (MPICH, Intel MPI) or
/// SLURM_STEP_NUM_TASKS/SLURM_PROCID (srun); the first that is set.
LauncherRanks launcher_ranks();

}  // namespace geosph::app
