// The speed/accuracy trade of V7 (validation.md §A; docs/speed-accuracy.md "V7"): Terzaghi's
// column (1 m, E = 10 MPa, nu = 0.3, rho_s = 2650, n0 = 0.3, 10 kPa on the top row, drained top,
// impermeable base, no gravity), the column of coupling_v7_test, run over a grid of knobs: spacing
// d, dt as a fraction of the solid's stable bound (cfl 0.3, the case default), the projection, the
// PPE's relative tolerance, the AMG set-up interval (hierarchy reuse) and the Verlet skin of the
// water's neighbour list. Per run: the L2 error of p against the series at T = 0.1 and 0.5 (V7's
// mark 5%), U(T = 0.2) against 0.504 (mark 0.03), the wall time to T = 0.5, the steps and the PPE
// iterations; one CSV row per run (the machine, precision and revision named).
//
//   geosph_bench_terzaghi [--k 1e-3] [--spacings 0.02,0.01] [--dt-fractions 1,0.5] [--projections approximate]
//                         [--rtols 1e-10] [--setup-intervals 1] [--skins 0.25] [--csv FILE] [--note TEXT]
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "csv_append.hpp"
#include "geosph_test/soil_column.hpp"
#include "geosph_test/terzaghi.hpp"

using namespace geosph;

namespace {

template <class T>
std::vector<T> parse_list(const std::string& s) {
  std::vector<T> r;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    if constexpr (std::is_same_v<T, std::string>)
      r.push_back(item);
    else
      r.push_back(T(std::stod(item)));
  }
  return r;
}

struct Knobs {
  double d, dt_fraction, rtol;
  std::string projection;
  int setup_interval;
  double skin;
};

struct Result {
  double l2_01 = 0, l2_05 = 0, U_02 = 0, wall = 0, dt = 0;
  long long steps = 0, ppe_iterations = 0;
  Index particles = 0;
  bool finite = true;
};

// ||p - p_ref|| / ||p_ref|| over the wet particles (coupling_v7_test's measure), and U.
struct Profile {
  double l2 = 0, U = 0;
};

Profile compare(soil_column::LoadedColumn& c, double cv) {
  auto h = c.solid->host_copy();
  auto p = h.template get<Real>(fluid::field::pressure);
  auto X = h.template get<Vec<2>>(geosph::field::ref_position);
  auto wet = h.template get<Index>(fluid::field::wet);
  const double Hd = c.s.H - c.s.d / 2;
  const double T = cv * c.cs->time() / (Hd * Hd);
  double e2 = 0, r2 = 0, sp = 0;
  int count = 0;
  for (Index i = 0; i < h.size(); ++i) {
    if (!wet[i]) continue;
    const double z = Hd - double(X[i][1]);
    const double ref = c.p0 * terzaghi::series(std::max(z, 0.0), Hd, T);
    e2 += (p[i] - ref) * (p[i] - ref);
    r2 += ref * ref;
    sp += p[i];
    ++count;
  }
  return {std::sqrt(e2 / r2), 1 - sp / (count * c.p0)};
}

Result run(const Knobs& kn, double k) {
  const soil_column::Spec s = terzaghi::v7_spec(kn.d);
  auto wp = soil_column::water_params<2>(s, k);
  wp.projection = kn.projection == "exact" ? fluid::Projection::exact : fluid::Projection::approximate;
  wp.ppe.rtol = kn.rtol;
  wp.ppe.setup_interval = kn.setup_interval;
  wp.skin_factor = Real(kn.skin);
  auto c = soil_column::make_loaded_column<exec::Serial>(s, -1e4, wp);
  // make_loaded_column's dt is the bound at cfl 0.3 (the case default): the fraction is of that.
  const Real dt = Real(kn.dt_fraction) * c.dt;
  const double M = s.E * (1 - s.nu) / ((1 + s.nu) * (1 - 2 * s.nu));
  const double cv = k * M / (s.rho_w * s.g);
  const double Hd = s.H - s.d / 2;
  Result r;
  r.dt = double(dt);
  r.particles = c.solid->particles().size();
  const auto t0 = std::chrono::steady_clock::now();
  for (double T : {0.1, 0.2, 0.5}) {
    const double t = T * Hd * Hd / cv;
    while (c.cs->time() + 0.5 * double(dt) < t) {
      c.cs->step(dt);
      ++r.steps;
      r.ppe_iterations += c.seep->last_ppe().iterations;
      if (!std::isfinite(c.seep->last_ppe().relative_residual)) {
        r.finite = false;
        return r;
      }
    }
    const Profile p = compare(c, cv);
    if (T == 0.1) r.l2_01 = p.l2;
    if (T == 0.2) r.U_02 = p.U;
    if (T == 0.5) r.l2_05 = p.l2;
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"Terzaghi (V7) over a grid of knobs: error against the series and wall time"};
  double k = 1e-3;
  std::string spacings = "0.02", fractions = "1", projections = "approximate", rtols = "1e-10", intervals = "1",
              skins = "0.25", csv, note;
  cli.add_option("--k", k, "hydraulic conductivity [m/s] (V7: 1e-3 and 1e-4)");
  cli.add_option("--spacings", spacings, "comma list of particle spacings d [m]");
  cli.add_option("--dt-fractions", fractions, "comma list of dt / the stable bound (cfl 0.3)");
  cli.add_option("--projections", projections, "comma list of approximate, exact");
  cli.add_option("--rtols", rtols, "comma list of PPE relative tolerances");
  cli.add_option("--setup-intervals", intervals, "comma list of AMG set-up intervals (matrices per hierarchy)");
  cli.add_option("--skins", skins, "comma list of the water's Verlet skin, in units of d");
  cli.add_option("--csv", csv, "append result rows to this CSV file");
  cli.add_option("--note", note, "free text for the CSV (machine, load)");
  CLI11_PARSE(cli, argc, argv);
  fmt::print("V7 column, k = {:g} m/s, precision {}, revision {}\n", k, app::build_info::precision, app::build_info::git_revision);
  fmt::print("{:>6} {:>5} {:>11} {:>7} {:>4} {:>5} {:>6} {:>7} {:>8} {:>8} {:>7} {:>9} {:>8}\n", "d", "dt/b", "projection", "rtol",
             "AMG", "skin", "parts", "steps", "L2 T.1", "L2 T.5", "U(.2)", "PPE its", "wall s");
  std::vector<std::string> lines;
  for (double d : parse_list<double>(spacings))
    for (double f : parse_list<double>(fractions))
      for (const std::string& proj : parse_list<std::string>(projections))
        for (double rtol : parse_list<double>(rtols))
          for (double iv : parse_list<double>(intervals))
            for (double skin : parse_list<double>(skins)) {
              const Knobs kn{d, f, rtol, proj, int(iv), skin};
              const Result r = run(kn, k);
              fmt::print("{:6.3f} {:5.2f} {:>11} {:7.0e} {:4d} {:5.2f} {:6d} {:7d} {:8.4f} {:8.4f} {:7.4f} {:9d} {:8.2f}{}\n", d, f,
                         proj, rtol, kn.setup_interval, skin, r.particles, r.steps, r.l2_01, r.l2_05, r.U_02,
                         r.ppe_iterations, r.wall, r.finite ? "" : "  NOT FINITE");
              lines.push_back(fmt::format("{},{},{},{},{},{},{},{},{},{},{:.5f},{:.5f},{:.5f},{},{:.3f},{},{}", d, f, r.dt, proj, rtol,
                                          kn.setup_interval, skin, r.particles, r.steps, k, r.l2_01, r.l2_05, r.U_02,
                                          r.ppe_iterations, r.wall, r.finite ? 1 : 0, note));
            }
  if (!csv.empty()) {
    const std::string stamp = fmt::format("{},{},host serial,{},", bench::utc_now(), app::build_info::git_revision,
                                          app::build_info::precision);
    for (auto& l : lines) l = stamp + l;
    if (!bench::append_csv(csv,
                           "date,git_revision,device,precision,d,dt_fraction,dt,projection,ppe_rtol,amg_setup_interval,skin,"
                           "particles,steps,k,l2_T0.1,l2_T0.5,U_T0.2,ppe_iterations,wall_s,finite,note",
                           lines)) {
      fmt::print(stderr, "cannot append to {}\n", csv);
      return 1;
    }
  }
  return 0;
}
