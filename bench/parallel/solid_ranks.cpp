// Strong and weak scaling of the TL solid on MPI ranks (docs/parallel.md "Scaling"): a clamped
// elastic plate of cells_x x cells_y particles (d = 0.01 m) under gravity, bisected over the
// ranks, each rank stepping its owned particles plus a halo of the kernel's support. Times the
// time loop alone (after the decomposition and the stepper's construction) and appends one row to
// --csv on rank 0: date, revision (GEOSPH_GIT_REVISION), device, ranks, threads per rank,
// particles, ghosts over all ranks, steps, wall seconds, Mip/s (particles x steps / wall / 1e6).
//   mpiexec -n 2 build/host/bench/geosph_bench_solid_ranks --cells-x 500 --cells-y 200 --steps 200
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <omp.h>

#include <CLI/CLI.hpp>

#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"
#include "geosph/parallel/exchange.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;

int main(int argc, char** argv) {
  par::MpiSession mpi(argc, argv);
  CLI::App app{"TL solid on MPI ranks: time loop throughput"};
  int cells_x = 500, cells_y = 200, steps = 200;
  std::string backend = "serial", csv, note;
  app.add_option("--cells-x", cells_x, "particles along the plate");
  app.add_option("--cells-y", cells_y, "particles across it");
  app.add_option("--steps", steps, "timed steps");
  app.add_option("--backend", backend, "serial or openmp (threads: OMP_NUM_THREADS)")->check(CLI::IsMember({"serial", "openmp"}));
  app.add_option("--csv", csv, "append a row here (rank 0)");
  app.add_option("--note", note, "free text for the row");
  CLI11_PARSE(app, argc, argv);

  const auto comm = par::Communicator::world();
  const Real d = Real(0.01);
  // Every rank generates the plate and keeps a strided share (a reader in chunks would do the same).
  auto all = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(Real(cells_x * d), Real(cells_y * d))}, Real(2000), 0, "plate"}}, d);
  auto fixed = all.add<Index>(solid::field::fixed);
  const auto X = all.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < all.size(); ++i) fixed[i] = X[i](0) < 3 * d ? 3 : 0;
  par::RankPart<2> part = par::split_over_ranks(comm, par::strided_share(comm, all), CubicSpline<2>::from_spacing(d).radius());
  par::GhostLayer& halo = *part.halo;
  const ParticleSet<2>& local = part.local;
  solid::SolidParams p;
  p.spacing = d;
  p.gravity = Vec3(0, Real(-9.81), 0);
  const solid::ElasticOnly model{solid::Elastic::from_E_nu(Real(1e8), Real(0.3))};
  std::unique_ptr<solid::SolidStepper<2>> s = backend == "openmp" ? solid::make_tl_solid<2, exec::OpenMP>(local, model, p)
                                                                   : solid::make_tl_solid<2, exec::Serial>(local, model, p);
  if (comm.size() > 1) s->set_halo(&halo);
  const Real dt = s->stable_dt(Real(0.3));
  s->step(dt);  // warm-up: first U-list or allocation costs out of the timing
  comm.barrier();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) s->step(dt);
  comm.barrier();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::int64_t ghosts = comm.sum(std::int64_t(halo.plan().ghosts));
  const double mips = double(all.size()) * steps / wall / 1e6;
  const int threads = backend == "openmp" ? omp_get_max_threads() : 1;
  if (comm.rank() == 0) {
    std::printf("ranks %d x %d threads (%s): %d particles, %lld ghosts, %d steps in %.3f s: %.3f Mip/s\n", comm.size(), threads,
                backend.c_str(), int(all.size()), (long long)ghosts, steps, wall, mips);
    if (!csv.empty()) {
      const bool header = !std::ifstream(csv).good();
      std::ofstream out(csv, std::ios::app);
      if (header) out << "date,git_revision,device,ranks,threads_per_rank,backend,precision,particles,ghosts,steps,wall_s,mips,note\n";
      char date[32];
      const std::time_t now = std::time(nullptr);
      std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      const char* rev = std::getenv("GEOSPH_GIT_REVISION");
      out << date << "," << (rev ? rev : "unknown") << ",\"host (" << (std::getenv("GEOSPH_BENCH_HOST") ? std::getenv("GEOSPH_BENCH_HOST") : "dev machine")
          << ")\"," << comm.size() << "," << threads << "," << backend << "," << (sizeof(Real) == 8 ? "double" : "float") << ","
          << all.size() << "," << ghosts << "," << steps << "," << wall << "," << mips << ",\"" << note << "\"\n";
    }
  }
  return 0;
}
