// What a cut alone leaves in the ground (issue 27 item 7, docs/fluid.md "Which projection a case
// runs"): a water case's geostatic stage, its [[excavation]] and the damped relaxation after it, as
// `geosph run` does them before the first step, then the largest plastic strain of the body named
// (default the first), where it is, and how many particles passed 1e-3 (the CI test
// SelborneCase.TheCutAloneLeavesTheStrataIntact reads the same numbers); with --steps N the run
// goes on N steps more and prints the same every --every steps, with the kinetic energy.
// A study tool, serial or OpenMP on the host: the projection, the Dirichlet-row gradient and any
// other key are --set on the command line, so that variants are compared on one case.
//
//   geosph_bench_cut_yield CASE.toml [--set water.projection="exact"]... [--steps 0] [--every 500]
//                          [--backend serial|openmp] [--body 0] [--dump after-cut.csv]
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/config/document.hpp"
#include "geosph/scene/case_spec.hpp"
#include "geosph/scene/water_case.hpp"

using namespace geosph;

namespace {

template <int D>
void report(const char* when, const scene::WaterCase<D>& c, Index body_id, double t, double wall) {
  const auto h = c.solid.stepper->host_copy();
  const auto eps_p = h.template get<Real>("eps_p");
  const auto body = h.template get<Index>("body");
  const auto x = h.template get<Vec<D>>(field::position);
  const auto v = h.template get<Vec<D>>(field::velocity);
  const auto m = h.template get<Real>(field::mass);
  double worst = 0, kinetic = 0;
  Index at = -1, over = 0;
  for (Index i = 0; i < h.size(); ++i) {
    kinetic += 0.5 * double(m[i]) * double(v[i].squaredNorm());
    if (body[i] != body_id) continue;
    if (eps_p[i] > 1e-3) ++over;
    if (eps_p[i] > worst) worst = eps_p[i], at = i;
  }
  std::string where = "-";
  if (at >= 0) {
    where = "(";
    for (int k = 0; k < D; ++k) where += fmt::format("{}{:.2f}", k ? ", " : "", double(x[at][k]));
    where += ")";
  }
  fmt::print("{:>10} t = {:8.3f} s: largest eps_p {:.2e} at {}; {} particles past 1e-3; kinetic energy {:.3e} J; "
             "wall {:.1f} s\n",
             when, t, worst, where, over, kinetic, wall);
}

/// x, p, eps_p, ppe_kind, material and body of every particle, one CSV row each.
template <int D>
void dump(const std::string& path, const scene::WaterCase<D>& c) {
  if (path.empty()) return;
  const auto h = c.solid.stepper->host_copy();
  const auto x = h.template get<Vec<D>>(field::position);
  const auto p = h.template get<Real>(fluid::field::pressure);
  const auto eps_p = h.template get<Real>("eps_p");
  const auto kind = h.template get<Index>(fluid::field::ppe_kind);
  const auto mat = h.template get<Index>("material");
  const auto body = h.template get<Index>("body");
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot be written");
  std::fprintf(f, "x,y%s,p,eps_p,kind,material,body\n", D == 3 ? ",z" : "");
  for (Index i = 0; i < h.size(); ++i) {
    for (int k = 0; k < D; ++k) std::fprintf(f, "%.6g,", double(x[i][k]));
    std::fprintf(f, "%.6g,%.6g,%d,%d,%d\n", double(p[i]), double(eps_p[i]), int(kind[i]), int(mat[i]), int(body[i]));
  }
  std::fclose(f);
}

template <int D>
int run(const scene::CaseSpec& spec, exec::Backend backend, Index body, long steps, long every, const std::string& dump_to) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto host = generate_bodies<D>(spec.in<D>().bodies, Real(spec.demo.spacing));
  auto c = scene::make_water_case<D>(spec, host, backend);
  fmt::print("projection: {} ({}), {} particles\n", c.projection.projection == fluid::Projection::exact ? "exact" : "approximate",
             c.projection.reason, host.size());
  const Real dt = Real(spec.time.dt);
  const Index removed = scene::geostatic_and_excavate<D>(spec, c, dt);
  fmt::print("stage {:.1f} s, excavation {:.1f} s, {} particles removed\n", c.geostatic_seconds, c.excavation_seconds, removed);
  report<D>("after cut", c, body, 0, wall());
  dump<D>(dump_to, c);
  for (long s = 1; s <= steps; ++s) {
    c.step(dt);
    if (s % every == 0 || s == steps) report<D>(fmt::format("step {}", s).c_str(), c, body, double(s) * dt, wall());
  }
  if (steps > 0 && !dump_to.empty()) dump<D>(dump_to + ".end.csv", c);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"geosph_bench_cut_yield: the plastic strain a cut alone leaves (issue 27 item 7)"};
  std::string file, backend_name = "serial", dump_to;
  std::vector<std::string> sets;
  long steps = 0, every = 500;
  Index body = 0;
  app.add_option("case", file, "water case with an [[excavation]]")->required();
  app.add_option("--set", sets, "KEY=VALUE override, as geosph run --set");
  app.add_option("--steps", steps, "steps after the cut's relaxation");
  app.add_option("--every", every, "report every this many steps");
  app.add_option("--backend", backend_name, "serial or openmp");
  app.add_option("--body", body, "the body whose plastic strain is reported (index in the case)");
  app.add_option("--dump", dump_to, "CSV of every particle's x, p, eps_p, ppe_kind, material, body after the cut (and FILE.end.csv after --steps)");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto spec = scene::read_case(config::Document::load(file, sets));
    const auto backend = backend_name == "openmp" ? exec::Backend::openmp : exec::Backend::serial;
    return spec.dimension == 3 ? run<3>(spec, backend, body, steps, std::max(1L, every), dump_to)
                               : run<2>(spec, backend, body, steps, std::max(1L, every), dump_to);
  } catch (const std::exception& e) {
    fmt::print(stderr, "geosph_bench_cut_yield: {}\n", e.what());
    return 1;
  }
}
