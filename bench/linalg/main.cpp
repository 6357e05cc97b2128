// PPE-like Poisson benchmark: 3D lattice (side^3 particles, Dirichlet top layer, natural Neumann
// walls, kappa = 1/rho), a sequence of slowly changing matrices (particles jittered by 0.5% of d
// each step, neighbour list with a skin built once, as a Verlet list would be). Per step: assembly
// on the chosen space, matrix upload to the solver, AMG setup (every `setup interval` steps),
// PCG solve with a warm start. One CSV row per (solver, setup interval):
// bench/results/linalg.csv by default.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "build_info.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/versions.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/poisson_solver.hpp"

using namespace geosph;

namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t0) { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) v.push_back(t);
  return v;
}

struct Config {
  int side = 40, steps = 6;
  double rtol = 1e-8, jitter = 0.005, strong = 0.25;
  int amg_print = 0;
  std::string solvers = "petsc,hypre-host", reuse = "1,5", device = "cpu", csv, note;
};

template <class Space>
int run(const Config& c) {
  const int s = c.side;
  const Index n = Index(s) * s * s;
  const Real d = Real(1.0 / s);
  const auto w = CubicSpline<3>::from_spacing(d);
  const auto mem = Space::memory;
  const auto un = static_cast<std::size_t>(n);
  std::vector<Vec3> x0(un);
  std::vector<Real> V(un, d * d * d), kap(un), g(un, Real(0)), f(un);
  std::vector<Index> kind(un);
  for (Index id = 0; id < n; ++id) {
    const int i = id % s, j = (id / s) % s, k = id / (s * s);
    x0[std::size_t(id)] = Vec3((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d);
    const Real rho = Real(1000 * (1 + 0.5 * (k + 0.5) / s));  // denser at depth, as in soil
    kap[std::size_t(id)] = 1 / rho;
    const bool top = k == s - 1, wall = i == 0 || j == 0 || k == 0 || i == s - 1 || j == s - 1;
    kind[std::size_t(id)] = Index(top ? linalg::BoundaryKind::dirichlet : wall ? linalg::BoundaryKind::neumann
                                                                              : linalg::BoundaryKind::interior);
    const Vec3& p = x0[std::size_t(id)];
    f[std::size_t(id)] = Real(std::sin(3.1 * p[0]) * std::cos(2.3 * p[1]) * (1 + p[2]));  // a smooth "div v*"
  }
  auto up = [&](const auto& v, const char* label) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    exec::Array<T> h(exec::MemorySpace::host, n, label), a(mem, n, label);
    std::copy(v.begin(), v.end(), h.data());
    exec::deep_copy(a, h);
    return a;
  };
  auto x = up(x0, "x");
  auto Va = up(V, "V");
  auto ka = up(kap, "kappa");
  auto ga = up(g, "g");
  auto fa = up(f, "f");
  auto kinda = up(kind, "kind");
  nbr::CellList<3> cells;
  nbr::NeighbourList list;
  const Real listr = w.radius() + Real(0.1) * d;  // a Verlet skin: the pattern holds over the steps
  nbr::build_cell_list<3>(Space{}, exec::View<const Vec3>(x.view()), listr, cells);
  nbr::build_neighbour_list<3>(Space{}, exec::View<const Vec3>(x.view()), listr, nbr::AllPairs{}, cells, list);
  linalg::LaplacianInputs<3> in;
  in.x = x.view();
  in.volume = Va.view();
  in.kappa = ka.view();
  in.kind = kinda.view();
  in.dirichlet_value = ga.view();
  in.neighbours = &list;
  in.kernel = w;
  in.spacing = d;

  const std::string devname = mem == exec::MemorySpace::device && !cuda_devices().empty()
                                  ? cuda_devices().front()
                                  : fmt::format("host, {} OpenMP threads", omp_get_max_threads());
  fmt::print("device: {}\nparticles: {} ({}^3), {:.1f} list entries/particle, precision {}\n", devname, n, s,
             double(list.entries) / n, app::build_info::precision);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-c.jitter, c.jitter);
  for (const auto& solver : split(c.solvers)) {
    for (const auto& ks : split(c.reuse)) {
      const int k = std::stoi(ks);
      linalg::SolverOptions o;
      o.rtol = c.rtol;
      o.setup_interval = k;
      o.amg_strong_threshold = c.strong;
      o.amg_print_level = c.amg_print;
      std::string backend = solver;
      if (solver == "hypre-host" || solver == "hypre-device") {
        backend = "hypre";
        o.memory = solver == "hypre-host" ? linalg::SolverMemory::host : linalg::SolverMemory::device;
      }
      if (!linalg::poisson_solver_available(backend) || (solver == "hypre-device" && !linalg::hypre_has_device())) {
        fmt::print("{}: not in this build, skipped\n", solver);
        continue;
      }
      auto ps = linalg::make_poisson_solver(backend, o);
      exec::deep_copy(x, up(x0, "x0"));
      linalg::PoissonSystem sys;
      exec::Array<Real> b(mem, n, "b"), p(mem, n, "p");
      double t_asm = 0, t_up = 0, t_setup = 0, t_solve = 0;
      int setups = 0, its = 0, its_max = 0;
      std::vector<Vec3> xs = x0;
      for (int step = 0; step < c.steps; ++step) {
        if (step) {  // move the particles a little (not timed)
          for (auto& q : xs)
            for (int a = 0; a < 3; ++a) q[a] += Real(u(rng) * d);
          exec::deep_copy(x, up(xs, "xs"));
        }
        auto t0 = clock_type::now();
        linalg::assemble_laplacian<3>(Space{}, in, sys);
        linalg::build_rhs(Space{}, sys, exec::View<const Real>(fa.view()), b.view());
        exec::fence(Space{});
        t_asm += since(t0);
        t0 = clock_type::now();
        ps->set_matrix(sys.A);
        t_up += since(t0);
        const auto r = ps->solve(b, p);  // p: the previous step's solution (warm start)
        t_setup += r.setup_seconds;
        setups += r.setup_done;
        t_solve += r.solve_seconds;
        its += r.iterations;
        its_max = std::max(its_max, r.iterations);
        if (c.steps <= 12) fmt::print("  {} k={} step {}: {}\n", solver, k, step, r.summary());
      }
      const double S = c.steps;
      const double step_s = (t_asm + t_up + t_setup + t_solve) / S;
      fmt::print("{} (setup every {}): assembly {:.1f} ms, upload {:.1f} ms, setup {:.3f} s x {}, solve {:.3f} s, "
                 "{:.1f} iterations (max {}), {:.3f} s per step; per 1e6 unknowns: {:.2f} s per step\n",
                 solver, k, 1e3 * t_asm / S, 1e3 * t_up / S, setups ? t_setup / setups : 0.0, setups, t_solve / S, its / S,
                 its_max, step_s, step_s * 1e6 / n);
      if (!c.csv.empty()) {
        const bool header = !std::filesystem::exists(c.csv);
        std::ofstream out(c.csv, std::ios::app);
        if (!out) {
          fmt::print(stderr, "cannot append to {}\n", c.csv);
          return 3;
        }
        if (header)
          out << "date,git_revision,device,solver,assembly_space,precision,particles,steps,setup_interval,rtol,strong_threshold,"
                 "assembly_ms,upload_ms,setups,setup_s,solve_s,iterations_mean,iterations_max,step_s,step_s_per_1e6,note\n";
        const std::time_t now = std::time(nullptr);
        char date[32];
        std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
        out << fmt::format("{},{},\"{}\",{},{},{},{},{},{},{:.0e},{},{:.3f},{:.3f},{},{:.4f},{:.4f},{:.2f},{},{:.4f},{:.4f},\"{}\"\n",
                           date, app::build_info::git_revision, devname, solver, c.device, app::build_info::precision, n,
                           c.steps, k, c.rtol, c.strong, 1e3 * t_asm / S, 1e3 * t_up / S, setups, setups ? t_setup / setups : 0.0,
                           t_solve / S, its / S, its_max, step_s, step_s * 1e6 / n, c.note);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"geosph PPE assembly + AMG setup + PCG solve benchmark"};
  Config c;
  cli.add_option("--side", c.side, "lattice particles per side (n = side^3)")->check(CLI::Range(4, 400));
  cli.add_option("--steps", c.steps, "matrices in the sequence")->check(CLI::Range(1, 1000));
  cli.add_option("--rtol", c.rtol, "relative residual tolerance");
  cli.add_option("--jitter", c.jitter, "particle motion per step, fraction of d");
  cli.add_option("--solvers", c.solvers, "comma list of petsc, hypre-host, hypre-device, eigen-cg");
  cli.add_option("--reuse", c.reuse, "comma list of setup intervals (1 = AMG setup every step)");
  cli.add_option("--device", c.device, "assembly space: cpu (OpenMP) or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  cli.add_option("--strong-threshold", c.strong, "BoomerAMG strong threshold (hypre and petsc)");
  cli.add_option("--amg-print", c.amg_print, "BoomerAMG print level of the hypre backend (1: setup statistics)");
  cli.add_option("--csv", c.csv, "append result rows to this CSV file");
  cli.add_option("--note", c.note, "free text stored with the rows");
  CLI11_PARSE(cli, argc, argv);
  try {
    if (c.device == "cpu") return run<exec::OpenMP>(c);
#if defined(GEOSPH_HAVE_CUDA)
    if (!exec::cuda_available()) {
      fmt::print(stderr, "no CUDA device\n");
      return 4;
    }
    return run<exec::Cuda>(c);
#else
    fmt::print(stderr, "built without CUDA\n");
    return 4;
#endif
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 1;
  }
}
