// Accuracy of the u–w–p consolidation rate (docs/fluid.md, "Consolidation at large b"): a pressure
// step dp on the bottom row of a weightless column (rigid support below, lateral walls, free
// drained top at p = 0), the skeleton at rest before. The answer is diffusion with
// c_v = k M / (rho_w g), M = E (1-nu) / ((1+nu)(1-2nu)):
//   p(z, t) = dp (1 - z/L) - sum_m 2 dp / (m pi) sin(m pi z / L) exp(-m^2 pi^2 c_v t / L^2)
// with z from the zone row and L the distance to the drained row. Per spacing d and step dt it
// prints, at each time, b = dt n g / k, the height where p first falls below 0.1 dp against the
// series' (the front), p at 1 m above the zone and the integral of p over the column against the
// series, and appends the rows to a CSV. Defaults: the Selborne clay (validation.md §D) at the
// case's d and dt. Accuracy, not speed: the wall time is printed for the cost side of the trade.
//
//   geosph_bench_consolidation [--spacings 0.5,0.25] [--dt-per-d 2e-3] [--dt-factors 1,0.25]
//                              [--times 1,10] [--k 1e-8] [--csv bench/results/consolidation-host.csv]
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "csv_append.hpp"
#include "geosph_test/soil_column.hpp"

using namespace geosph;

namespace {

constexpr double pi = 3.14159265358979323846;

struct Config {
  double E = 2e7, nu = 0.4, rho_s = 2000, n0 = 0.5, k = 1e-8, H = 10, dp = 1e4;
  std::string spacings = "0.5,0.25", dt_factors = "1,0.25", times = "1,10", csv, note;
  double dt_per_d = 2e-3;  // Selborne: dt = 1e-3 s at d = 0.5 m, 5e-4 s at 0.25 m
  bool profile = false;
  std::string projection = "approximate";  // fluid::Projection
  double beta = 0.2;                       // exact: projection_stabilisation
  double ramp = 0;                         // the zone reaches dp linearly over this time (0: a step)
};

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> r;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) r.push_back(std::stod(item));
  return r;
}

/// The series above at height z (0 <= z <= L) and time factor T = c_v t / L^2.
double series(double z, double L, double T, double dp) {
  double p = dp * (1 - z / L);
  for (int m = 1; m < 4000; ++m) {
    const double e = std::exp(-m * m * pi * pi * T);
    if (e < 1e-16) break;
    p -= 2 * dp / (m * pi) * std::sin(m * pi * z / L) * e;
  }
  return p;
}

struct ResultRow {
  double d, dt, t, b, front_sim, front_ref, p1_sim, p1_ref, integral_ratio, wall;
};

}  // namespace

int main(int argc, char** argv) {
  Config c;
  CLI::App cli{"u–w–p consolidation accuracy: pressure step on the bottom of a column against the series"};
  cli.add_option("--E", c.E, "Young's modulus [Pa]");
  cli.add_option("--nu", c.nu, "Poisson's ratio");
  cli.add_option("--rho-s", c.rho_s, "grain density [kg/m^3]");
  cli.add_option("--n", c.n0, "porosity");
  cli.add_option("--k", c.k, "hydraulic conductivity [m/s]");
  cli.add_option("--H", c.H, "column height [m]");
  cli.add_option("--spacings", c.spacings, "comma list of particle spacings d [m]");
  cli.add_option("--dt-per-d", c.dt_per_d, "dt = dt_per_d * d * factor [s/m]");
  cli.add_option("--dt-factors", c.dt_factors, "comma list of factors on dt");
  cli.add_option("--times", c.times, "comma list of times to report [s]");
  cli.add_option("--projection", c.projection, "approximate (compact Laplacian) or exact (G^T V K G)")
      ->check(CLI::IsMember({"approximate", "exact"}));
  cli.add_option("--beta", c.beta, "exact projection: stabilisation weight beta");
  cli.add_option("--ramp", c.ramp, "zone pressure ramped linearly from 0 to dp over this time [s] (0: a step)");
  cli.add_flag("--profile", c.profile, "print p / dp against the series on every row");
  cli.add_option("--csv", c.csv, "append result rows to this CSV file");
  cli.add_option("--note", c.note, "free text for the CSV (machine, load)");
  CLI11_PARSE(cli, argc, argv);

  const double M = c.E * (1 - c.nu) / ((1 + c.nu) * (1 - 2 * c.nu));
  const double rho_w = 1000, g = 9.81, cv = c.k * M / (rho_w * g);
  fmt::print("c_v = {:.3g} m^2/s (k {:g} m/s, M {:.3g} Pa), {} projection{}, precision {}, revision {}\n", cv, c.k,
             M, c.projection, c.projection == "exact" ? fmt::format(" (beta {:g})", c.beta) : "",
             app::build_info::precision, app::build_info::git_revision);
  fmt::print("{:>6} {:>9} {:>6} {:>9} {:>15} {:>17} {:>11} {:>7}\n", "d [m]", "dt [s]", "t [s]", "b",
             "front sim/ser", "p(1 m)/dp sim/ser", "int p ratio", "wall s");
  std::vector<ResultRow> rows;
  for (double d : parse_list(c.spacings))
    for (double f : parse_list(c.dt_factors)) {
      soil_column::Spec s;
      s.d = d;
      s.H = c.H;
      s.E = c.E;
      s.nu = c.nu;
      s.rho_s = c.rho_s;
      s.n0 = c.n0;
      s.gravity = false;
      auto wp = soil_column::water_params<2>(s, c.k);
      wp.zones.push_back(soil_column::bottom_row_zone(s, c.dp, c.ramp));
      wp.projection = c.projection == "exact" ? fluid::Projection::exact : fluid::Projection::approximate;
      wp.projection_stabilisation = Real(c.beta);
      auto col = soil_column::make_loaded_column<exec::Serial>(s, 0.0, wp);
      const Real dt = Real(c.dt_per_d * d * f);
      const Real bound = col.solid->stable_dt(Real(0.45));  // the Selborne case's cfl
      if (dt > bound) {
        fmt::print(stderr, "d = {}: dt {} is above the stable bound {} (cfl 0.45)\n", d, double(dt), double(bound));
        return 1;
      }
      const double L = c.H - d, b = double(dt) * c.n0 * g / c.k;
      const auto t0 = std::chrono::steady_clock::now();
      for (double t : parse_list(c.times)) {
        while (col.cs->time() + 0.5 * double(dt) < t) col.cs->step(dt);
        auto h = col.solid->host_copy();
        auto p = h.template get<Real>(fluid::field::pressure);
        auto X = h.template get<Vec<2>>(geosph::field::ref_position);
        auto wet = h.template get<Index>(fluid::field::wet);
        const double T = cv * col.cs->time() / (L * L);
        // One column of particles, bottom to top (the lattice is x-uniform).
        std::vector<std::pair<double, double>> prof;
        double sim = 0, ref = 0;
        for (Index i = 0; i < h.size(); ++i) {
          if (!wet[i]) continue;
          const double z = std::clamp(double(X[i][1]) - d / 2, 0.0, L);
          sim += double(p[i]);
          ref += series(z, L, T, c.dp);
          if (std::abs(double(X[i][0]) - d / 2) < 1e-6 * d) prof.push_back({z, double(p[i])});
        }
        std::sort(prof.begin(), prof.end());
        if (c.profile)
          for (auto [z, pz] : prof) fmt::print("    z {:6.2f} m  p/dp {:7.3f}  series {:7.3f}\n", z, pz / c.dp, series(z, L, T, c.dp) / c.dp);
        double front_sim = L, p1 = 0;  // p1 stays 0 where the column is shorter than 1 m
        for (auto [z, pz] : prof)
          if (pz < 0.1 * c.dp) {
            front_sim = z;
            break;
          }
        for (auto [z, pz] : prof)
          if (std::abs(z - 1.0) < 0.5 * d) p1 = pz;
        double front_ref = 0;  // 0.1 dp of the series, by bisection on [0, L]
        for (double lo = 0, hi = L, it = 0; it < 60; ++it) {
          front_ref = 0.5 * (lo + hi);
          (series(front_ref, L, T, c.dp) > 0.1 * c.dp ? lo : hi) = front_ref;
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ResultRow r{d, double(dt), col.cs->time(), b, front_sim, front_ref, p1 / c.dp, series(1.0, L, T, c.dp) / c.dp,
              sim / ref, wall};
        rows.push_back(r);
        fmt::print("{:6.3f} {:9.2e} {:6.2f} {:9.3g} {:7.3f}/{:<7.3f} {:8.3f}/{:<8.3f} {:11.3f} {:7.1f}\n", r.d, r.dt, r.t,
                   r.b, r.front_sim, r.front_ref, r.p1_sim, r.p1_ref, r.integral_ratio, r.wall);
      }
    }
  if (!c.csv.empty()) {
    const std::string date = bench::utc_now();
    std::vector<std::string> lines;
    for (const ResultRow& r : rows)
      lines.push_back(fmt::format("{},{},host serial,{},{},{},{},{},{},{},{},{},{},{:.4g},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.2f},\"{}\",{},{}",
                                  date, app::build_info::git_revision, app::build_info::precision, c.E, c.nu, c.rho_s, c.n0,
                                  c.k, c.H, r.d, r.dt, r.t, r.b, r.front_sim, r.front_ref, r.p1_sim, r.p1_ref,
                                  r.integral_ratio, r.wall, c.note, c.projection,
                                  c.projection == "exact" ? fmt::format("{:g}", c.beta) : std::string()));
    if (!bench::append_csv(c.csv,
                           "date,git_revision,device,precision,E,nu,rho_s,n,k,H,d,dt,t,b,front_sim_m,front_series_m,"
                           "p_1m_sim_over_dp,p_1m_series_over_dp,integral_p_ratio,wall_s,note,projection,beta",
                           lines)) {
      fmt::print(stderr, "cannot append to {}\n", c.csv);
      return 1;
    }
  }
  return 0;
}
