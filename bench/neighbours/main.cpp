// Neighbour-list build and 26-neighbour gather pass on a 3D lattice (jittered by 10% of d so that
// the cell sort has work to do), timed on one backend. Reports particles per second for the full
// list build (cell sort + count + fill) and for one gather pass, medians of --repeat runs, and
// appends a row to a CSV (bench/results/neighbours.csv by default).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <vector>

#include "build_info.hpp"
#include "csv_append.hpp"
#include "gather.hpp"
#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/versions.hpp"

using namespace geosph;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class Space>
int run_bench(int side, int repeat, const std::string& device, const std::string& csv, const std::string& note) {
  const double d = 1e-3, radius = 1.99 * d;
  const Index n = Index(side) * side * side;
  std::vector<Vec3> pts(n);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.1 * d, 0.1 * d);
  for (int k = 0, i = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int l = 0; l < side; ++l, ++i) pts[i] = Vec3((l + 0.5) * d + u(rng), (j + 0.5) * d + u(rng), (k + 0.5) * d + u(rng));
  // Shuffle so that the build starts from an unsorted order, as after particles have moved.
  std::shuffle(pts.begin(), pts.end(), rng);
  exec::Array<Vec3> hx(exec::MemorySpace::host, n), x(Space::memory, n);
  std::copy(pts.begin(), pts.end(), hx.data());
  exec::deep_copy(x, hx);
  exec::Array<Real> hm(exec::MemorySpace::host, n), m(Space::memory, n), rho(Space::memory, n);
  for (Index i = 0; i < n; ++i) hm.host(i) = Real(2000 * d * d * d);
  exec::deep_copy(m, hm);

  nbr::CellList<3> cells;
  nbr::NeighbourList list;
  using clock = std::chrono::steady_clock;
  std::vector<double> t_build, t_gather;
  for (int r = 0; r < repeat + 1; ++r) {  // the first round warms up (allocations, module load)
    auto t0 = clock::now();
    nbr::build_cell_list<3>(Space{}, exec::View<const Vec3>(x.view()), Real(radius), cells);
    nbr::build_neighbour_list<3>(Space{}, exec::View<const Vec3>(x.view()), Real(radius), nbr::AllPairs{}, cells, list);
    exec::fence(Space{});
    auto t1 = clock::now();
    bench::density_pass<3>(Space{}, exec::View<const Vec3>(x.view()), exec::View<const Real>(m.view()), Real(radius), list, rho.view());
    auto t2 = clock::now();
    if (r > 0) {
      t_build.push_back(std::chrono::duration<double>(t1 - t0).count());
      t_gather.push_back(std::chrono::duration<double>(t2 - t1).count());
    }
  }
  // Sanity: the gathered density of interior particles is the material density within ~2%.
  const Real mean = exec::reduce_sum(Space{}, exec::View<const Real>(rho.view())) / n;
  const double per_particle = double(list.entries) / n;
  const double build = median(t_build), gather = median(t_gather);
  const std::string devname = device == "cuda" && !cuda_devices().empty() ? cuda_devices().front()
                              : fmt::format("host, {} OpenMP threads", device == "serial" ? 1 : omp_get_max_threads());
  fmt::print("device: {}\nparticles: {} ({}^3 lattice), {:.2f} neighbours/particle, precision {}\n", devname, n, side,
             per_particle, app::build_info::precision);
  fmt::print("list build: {:.3f} ms  ({:.3e} particles/s)\n", build * 1e3, n / build);
  fmt::print("gather pass: {:.3f} ms  ({:.3e} particle-passes/s, {:.3e} pair evaluations/s)\n", gather * 1e3,
             n / gather, list.entries / gather);
  fmt::print("mean kernel density / rho: {:.4f}\n", mean / 2000.0);
  if (!csv.empty()) {
    const std::string row = fmt::format("{},{},\"{}\",{},{},{},{:.3f},{},{:.4f},{:.4e},{:.4f},{:.4e},\"{}\"", bench::utc_now(),
                                        app::build_info::git_revision, devname, device, app::build_info::precision, n, per_particle,
                                        repeat, build * 1e3, n / build, gather * 1e3, n / gather, note);
    if (!bench::append_csv(csv,
                           "date,git_revision,device,backend,precision,particles,neighbours_per_particle,repeats,"
                           "build_ms,build_particles_per_s,gather_ms,gather_particles_per_s,note",
                           {row})) {
      fmt::print(stderr, "cannot append to {}\n", csv);
      return 3;
    }
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"geosph neighbour-list and gather benchmark"};
  int side = 64, repeat = 10;
  std::string device = "cpu", csv, note;
  cli.add_option("--side", side, "lattice particles per side (n = side^3)")->check(CLI::Range(2, 1000));
  cli.add_option("--repeat", repeat, "timed repetitions (median reported)")->check(CLI::Range(1, 1000));
  cli.add_option("--device", device, "cpu, serial or cuda")->check(CLI::IsMember({"cpu", "serial", "cuda"}));
  cli.add_option("--csv", csv, "append a result row to this CSV file");
  cli.add_option("--note", note, "free text stored with the row");
  CLI11_PARSE(cli, argc, argv);
  if (device == "serial") return run_bench<exec::Serial>(side, repeat, device, csv, note);
  if (device == "cpu") return run_bench<exec::OpenMP>(side, repeat, device, csv, note);
#if defined(GEOSPH_HAVE_CUDA)
  if (!exec::cuda_available()) {
    fmt::print(stderr, "no CUDA device\n");
    return 4;
  }
  return run_bench<exec::Cuda>(side, repeat, device, csv, note);
#else
  fmt::print(stderr, "built without CUDA\n");
  return 4;
#endif
}
