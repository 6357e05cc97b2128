// The coupled case from a case file (scene/include/geosph/scene/water_case.hpp, docs/case-file.md "Pore water"):
// [water] keys are validated with file:line errors; the geostatic stage of a column gives the
// buoyant effective stress; the excavation removes the particles of its region and the kept ones
// keep every field bit for bit through the rebuild of solid and water; select_particles copies
// every field; the Selborne case file reads and builds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>

#include "geosph/scene/case_spec.hpp"
#include "geosph/core/config/document.hpp"
#include "geosph/core/particles/select.hpp"
#include "geosph/scene/water_case.hpp"

using namespace geosph;

namespace {

// A 2D saturated column 1 m wide (4 particles at d = 0.25), 6 m deep, on a dry fixed base;
// walls hold v_w,x on the sides (tests/data/saturated-column-2d.toml, shared with the Python
// module's test; its line numbers are part of WaterKeysAreValidatedWithFileAndLine).
const std::string kColumn = [] {
  std::ifstream in(std::string(GEOSPH_SOURCE_DIR) + "/tests/data/saturated-column-2d.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}();

config::Document parse(const std::string& extra, const std::string& base = kColumn) {
  return config::Document::parse(base + extra, "column.toml");
}

std::string error_of(const std::string& text) {
  try {
    scene::read_case(config::Document::parse(text, "column.toml"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string full(double v) {  // all the digits, for a TOML value
  std::ostringstream o;
  o << std::setprecision(17) << v;
  return o.str();
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto k = s.find(a);
  EXPECT_NE(k, std::string::npos) << a;
  if (k != std::string::npos) s.replace(k, a.size(), b);
  return s;
}

}  // namespace

TEST(CouplingCase, WaterKeysAreValidatedWithFileAndLine) {
  const std::string ok = kColumn;
  EXPECT_EQ(error_of(ok), "");
  const auto spec = scene::read_case(config::Document::parse(ok, "column.toml"));
  EXPECT_TRUE(spec.water.enabled);
  EXPECT_EQ(spec.water.geostatic_iterations, 1500);
  EXPECT_DOUBLE_EQ(spec.water.g_ref, 9.81);
  EXPECT_TRUE(spec.water.body_dry[1]);
  EXPECT_EQ(spec.water.projection, "auto");  // the default (docs/fluid.md, "Which projection a case runs")
  const auto exact = scene::read_case(config::Document::parse(replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection = \"exact\""), "column.toml"));
  EXPECT_EQ(exact.water.projection, "exact");
  EXPECT_DOUBLE_EQ(exact.water.projection_stabilisation, 0.2);
  // each: the bad text and what the message must name (file:line of the key)
  const std::vector<std::pair<std::string, std::string>> bad = {
      {replace(ok, "porosity = 0.5", "porosity = 1.5"), "column.toml:42"},
      {replace(ok, "permeability = 1e-8", "permeability = -1"), "water.permeability"},
      {replace(ok, "geostatic_iterations = 1500", "geostatic_iterations = -3"), "water.geostatic_iterations"},
      {replace(ok, "name = \"base\"\ndry = true", "name = \"rock\"\ndry = true"), "no body named 'rock'"},
      {replace(ok, "hold = [\"x\"]", "hold = [\"q\"]"), "unknown component 'q'"},
      {ok + "\n[water.ppe]\nsolver = \"superlu\"\n", "water.ppe.solver"},
      {ok + "\n[water.ppe]\nsetup_interval = 0\n", "water.ppe.setup_interval"},
      {ok + "\n[[water.zones]]\nmin = [0.0, 1.0]\nmax = [1.0, 0.5]\ntimes = [0.0]\npressures = [1.0]\n", "must exceed min"},
      {ok + "\n[[water.zones]]\nmin = [0.0, 1.0]\nmax = [1.0, 2.0]\ntimes = [0.0, 1.0]\npressures = [1.0]\n", "as many pressures as times"},
      {ok + "\n[[water.zones]]\nmin = [0.0, 1.0]\nmax = [1.0, 2.0]\ntimes = [1.0, 0.5]\npressures = [1.0, 2.0]\n", "increase strictly"},
      {ok + "\n[[water.materials]]\nname = \"sand\"\nporosity = 0.3\n", "no material named 'sand'"},
      {ok + "\n[water.ppe]\nfoo = 1\n", "water.ppe.foo"},
      {replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection = \"exactly\""), "water.projection"},
      {replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection = \"exact\"\ncavitation_pressure = -1e5"),
       "works with projection = \"approximate\" only"},
      {replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection_stabilisation = -0.1"), "water.projection_stabilisation"},
      {replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection_inner_rtol = 1.0"), "water.projection_inner_rtol"},
      {ok + "\n[[excavation]]\nregion = { type = \"box\", min = [0.0, 1.0], max = [1.0] }\n", "expected 2 numbers"},
      {ok + "\n[[probes]]\nname = \"a\"\npoint = [0.5, 1.0]\n[[probes]]\nname = \"a\"\npoint = [0.5, 2.0]\n", "defined twice"},
      {ok + "\n[[material_regions]]\nbody = \"soil\"\nmaterial = \"granite\"\nregion = { type = \"box\", min = [0.0, 1.0], max = [1.0, 2.0] }\n",
       "no material named 'granite'"},
      {ok + "\n[[water.impermeable_faces]]\nregion = { type = \"disk\", min = [0.0, 1.0] }\n", "water.impermeable_faces"},
      {replace(ok, "permeability = 1e-8", "permeability = 1e-8\nprojection = \"exact\"") +
           "\n[[water.impermeable_faces]]\nregion = { type = \"box\", min = [-1.0, 5.5], max = [2.0, 7.0] }\n",
       "impermeable faces work with projection = \"approximate\" only"},
  };
  for (const auto& [text, want] : bad) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(want), std::string::npos) << "expected '" << want << "' in: " << e;
    EXPECT_NE(e.find("column.toml:"), std::string::npos) << e;
  }
}

// water.projection = "auto" (docs/fluid.md, "Which projection a case runs"): the exact
// projection where the largest b = dt n0 g / k of the wet materials is above
// fluid::exact_projection_above_b = 1, the approximate one below it and wherever the case uses what
// only the approximate one supports; b computed here from the case's numbers (the dry base does
// not count: its k is the default's too, but it has no water).
TEST(CouplingCase, AutoProjectionFollowsBAndWhatTheCaseUses) {
  const std::string dt = "[time]\nsteps = 0\ndt = 1e-4\n";
  const std::string with_auto = replace(kColumn, "permeability = 1e-8", "permeability = 1e-8\nprojection = \"auto\"");
  const std::string base = replace(with_auto, "[time]\nsteps = 0\n", dt);
  auto choice = [&](const std::string& text) {
    const auto spec = scene::read_case(config::Document::parse(text, "column.toml"));
    return scene::choose_projection(spec, spec.time.dt);
  };
  const auto large = choice(base);
  EXPECT_NEAR(large.b_max, 1e-4 * 0.5 * 9.81 / 1e-8, 1e-9 * large.b_max);
  EXPECT_EQ(large.projection, fluid::Projection::exact) << large.reason;
  EXPECT_NE(large.reason.find("auto: largest b"), std::string::npos) << large.reason;
  // k = 1e-3: b = 0.49 (the drained Selborne variant's b)
  const auto small = choice(replace(base, "permeability = 1e-8", "permeability = 1e-3"));
  EXPECT_NEAR(small.b_max, 1e-4 * 0.5 * 9.81 / 1e-3, 1e-9);
  EXPECT_EQ(small.projection, fluid::Projection::approximate) << small.reason;
  // just above and below the limit: b = 1.0001 and 0.9999
  EXPECT_EQ(choice(replace(base, "permeability = 1e-8", "permeability = " + full(4.905e-4 / 1.0001))).projection,
            fluid::Projection::exact);
  EXPECT_EQ(choice(replace(base, "permeability = 1e-8", "permeability = " + full(4.905e-4 / 0.9999))).projection,
            fluid::Projection::approximate);
  // what the exact projection does not support keeps the approximate one, and says so
  const auto cav = choice(replace(base, "permeability = 1e-8", "permeability = 1e-8\ncavitation_pressure = -1e5"));
  EXPECT_EQ(cav.projection, fluid::Projection::approximate);
  EXPECT_NE(cav.reason.find("cavitation_pressure needs the approximate projection"), std::string::npos) << cav.reason;
  const auto cold = choice(base + "\n[water.ppe]\nwarm_start = false\n");
  EXPECT_EQ(cold.projection, fluid::Projection::approximate);
  EXPECT_NE(cold.reason.find("ppe.warm_start = false needs the approximate projection"), std::string::npos) << cold.reason;
  const auto face = choice(base + "\n[[water.impermeable_faces]]\nregion = { type = \"box\", min = [-1.0, 5.5], max = [2.0, 7.0] }\n");
  EXPECT_EQ(face.projection, fluid::Projection::approximate);
  EXPECT_NE(face.reason.find("impermeable_faces needs the approximate projection"), std::string::npos) << face.reason;
  // an [[excavation]] at b > 1 keeps the approximate projection, relaxed undrained or drained (the
  // exact one yields the cut slope's surface rows either way: docs/fluid.md, "Which projection a
  // case runs"), and says why; at b <= 1 the cut changes nothing
  const std::string cut = "\n[[excavation]]\nregion = { type = \"box\", min = [-1.0, 5.0], max = [0.6, 7.0] }\n";
  const std::string relax = "permeability = 1e-8\nexcavation_relaxation_iterations = 100";
  const auto undrained = choice(replace(base, "permeability = 1e-8", relax) + cut);
  EXPECT_EQ(undrained.projection, fluid::Projection::approximate) << undrained.reason;
  EXPECT_NE(undrained.reason.find("the case has an [[excavation]]"), std::string::npos) << undrained.reason;
  const auto unrelaxed = choice(base + cut);
  EXPECT_EQ(unrelaxed.projection, fluid::Projection::approximate) << unrelaxed.reason;
  const auto drained = choice(replace(base, "permeability = 1e-8", relax + "\nexcavation_relaxation_permeability = 1e-3") + cut);
  EXPECT_EQ(drained.projection, fluid::Projection::approximate) << drained.reason;
  const auto low_b = choice(replace(base, "permeability = 1e-8", "permeability = 1e-3") + cut);
  EXPECT_EQ(low_b.projection, fluid::Projection::approximate) << low_b.reason;
  EXPECT_NE(low_b.reason.find("<= 1"), std::string::npos) << low_b.reason;
  // a given projection is kept whatever b is
  const auto given = choice(replace(base, "projection = \"auto\"", "projection = \"approximate\""));
  EXPECT_EQ(given.projection, fluid::Projection::approximate);
  EXPECT_NE(given.reason.find("as set"), std::string::npos) << given.reason;
  // and the water the case builds runs the choice (dt: the stable bound here, b still >> 1)
  const auto spec = scene::read_case(config::Document::parse(with_auto, "column.toml"));
  auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
  const auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
  EXPECT_EQ(c.params.projection, fluid::Projection::exact) << c.projection.reason;
  EXPECT_NEAR(c.projection.b_max, double(c.solid.stable_dt) * 0.5 * 9.81 / 1e-8, 1e-9 * c.projection.b_max);
}

// [[water.impermeable_faces]] seals the wet particles whose initial position lies in its region
// (docs/case-file.md): the column's top rows, and no others; and the water built from it finds its
// top row at the surface as an impermeable face (ppe_face) rather than a drained p = 0 row.
TEST(CouplingCase, ImpermeableFacesSealTheParticlesOfTheirRegion) {
  const auto spec = scene::read_case(parse("\n[[water.impermeable_faces]]\nregion = { type = \"box\", min = [-1.0, 5.5], max = [2.0, 7.0] }\n"));
  ASSERT_EQ(spec.in<2>().sealed.size(), 1u);
  auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
  auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
  c.water->begin_step(0);
  const auto h = c.solid.stepper->host_copy();
  const auto sealed = h.get<Index>(fluid::field::sealed);
  const auto face = h.get<Index>(fluid::field::ppe_face);
  const auto kind = h.get<Index>(fluid::field::ppe_kind);
  const auto X = h.get<Vec2>(geosph::field::ref_position);
  Index n_sealed = 0, n_face = 0;
  for (Index i = 0; i < h.size(); ++i) {
    EXPECT_EQ(sealed[i], X[i][1] > 5.5 ? 1 : 0) << "particle " << i;
    n_sealed += sealed[i];
    if (face[i]) {
      ++n_face;
      EXPECT_GT(X[i][1], 5.75) << "only the top row is at the surface";
      EXPECT_EQ(kind[i], 0) << "an impermeable face is an unknown of the PPE";
    }
  }
  EXPECT_EQ(n_sealed, 8);  // the two top rows of 4
  EXPECT_EQ(n_face, 4);    // the top row
}

// Geostatic stage of the column (drained at k = 0.1 m/s, 1500 iterations), then excavation of the
// top 1 m: the effective stress at three depths is the buoyant weight (S1's 5%: the surface row
// holds p = 0 at d/2 below the top, which moves p by rho_w g d/2 = 1.2 kPa against 10-60 kPa here;
// measured within 2%), and the kept particles' fields are bitwise unchanged by the rebuild.
// water.excavation_relaxation_permeability: the damped steps after a cut run at that k. The column
// with its top metre cut (4 rows of 4), 1500 relaxation steps: at k = 0.1 (c_v = k M / gamma_w =
// 274 m^2/s; T = c_v t / H^2 = 274 * 1500 dt / 25 > 1) the unloading's pore pressure drains and p
// below the new surface is hydrostatic from the new surface row (p = 0 there, d/2 below the new top:
// rho_w g (depth - 1.125) at a depth below the original top); at the clay's own k = 1e-8 (undrained,
// 1D, Skempton's B = 1 with incompressible grains and water) the cut's total stress, gamma_sat x 1 m
// = 14.7 kPa, comes off the stage's p, rho_w g (depth - 0.125), instead: 4.9 kPa below the drained
// value. Measured: drained within 0.04% of hydrostatic, undrained within 2.3% of its value. Marks:
// 3% and 5% (the stage's own mark is 5%, CouplingCase.GeostaticStageAndExcavationKeepStressesExactly;
// the two answers are 25% apart at 3.125 m, 12% at 5.125 m).
TEST(CouplingCase, ARelaxationAtItsOwnPermeabilityDrainsTheCut) {
  const std::string cut = "\n[[excavation]]\nregion = { type = \"box\", min = [-1.0, 5.0], max = [2.0, 7.0] }\n";
  auto p_after = [&](const std::string& relax) {
    const auto spec = scene::read_case(config::Document::parse(
        replace(kColumn, "geostatic_permeability = 0.1", "geostatic_permeability = 0.1\nexcavation_relaxation_iterations = 1500" + relax) +
            cut,
        "column.toml"));
    auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
    auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
    EXPECT_EQ(scene::geostatic_and_excavate<2>(spec, c, c.solid.stable_dt), 16);
    const auto h = c.solid.stepper->host_copy();
    const auto x = h.get<Vec2>(field::position);
    const auto p = h.get<Real>(fluid::field::pressure);
    const auto wet = h.get<Index>(fluid::field::wet);
    std::vector<double> out;
    for (double depth : {3.125, 5.125}) {
      double sum = 0;
      int n = 0;
      for (Index i = 0; i < h.size(); ++i)
        if (wet[i] && std::abs(double(x[i][1]) - (6 - depth)) < 0.13) sum += p[i], ++n;
      EXPECT_GT(n, 0);
      out.push_back(n ? sum / n : 0);
    }
    return out;
  };
  const auto drained = p_after("\nexcavation_relaxation_permeability = 0.1"), undrained = p_after("");
  const double depths[] = {3.125, 5.125};
  for (int k = 0; k < 2; ++k) {
    const double hydrostatic = 1000 * 9.81 * (depths[k] - 1.125);
    std::printf("[ measured ] depth %.3f m below the original top: p drained %.0f Pa, undrained %.0f Pa, hydrostatic from the new "
                "surface %.0f Pa\n", depths[k], drained[k], undrained[k], hydrostatic);
    const double undrained_ref = 1000 * 9.81 * (depths[k] - 0.125) - (0.5 * 1000 + 0.5 * 2000) * 9.81 * 1.0;
    EXPECT_NEAR(drained[k] / hydrostatic, 1.0, 0.03) << depths[k];
    EXPECT_NEAR(undrained[k] / undrained_ref, 1.0, 0.05) << depths[k];
  }
}

TEST(CouplingCase, GeostaticStageAndExcavationKeepStressesExactly) {
  const auto spec = scene::read_case(parse("\n[[excavation]]\nregion = { type = \"box\", min = [-1.0, 5.0], max = [2.0, 7.0] }\n"));
  auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
  const Index n0 = host.size();
  auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
  const Real dt = c.solid.stable_dt;
  // the stage alone first (excavate() separately, to compare the fields around it)
  auto nox = spec;
  nox.in<2>().excavation.clear();
  nox.water.geostatic_iterations = 3000;
  EXPECT_EQ(scene::geostatic_and_excavate<2>(nox, c, dt), 0);
  const ParticleSet<2> before = c.solid.stepper->host_copy();
  {
    const auto x = before.get<Vec2>(field::position);
    const auto tau = before.get<Mat2>("tau");
    const auto p = before.get<Real>(fluid::field::pressure);
    const auto wet = before.get<Index>(fluid::field::wet);
    for (double depth : {1.125, 3.125, 5.125}) {
      double s = 0, pp = 0;
      int cnt = 0;
      for (Index i = 0; i < before.size(); ++i)
        if (wet[i] && std::abs(double(x[i][1]) - (6 - depth)) < 0.13) {
          s += tau[i](1, 1);
          pp += p[i];
          ++cnt;
        }
      ASSERT_GT(cnt, 0);
      s /= cnt;
      pp /= cnt;
      const double ref = -(0.5 * 1000 + 0.5 * 2000 - 1000) * 9.81 * depth;
      std::printf("[ measured ] depth %.3f m: sigma'_yy %.0f Pa (buoyant weight %.0f, %+.2f%%), p %.0f Pa (rho_w g depth %.0f)\n", depth,
                  s, ref, 100 * (s / ref - 1), pp, 1000 * 9.81 * depth);
      EXPECT_NEAR(s / ref, 1.0, 0.05) << depth;
    }
  }
  const Index removed = scene::excavate<2>(spec, c);
  EXPECT_EQ(removed, 4 * 4);  // 4 rows (y > 5) of 4 particles
  EXPECT_EQ(c.solid.stepper->particles().size(), n0 - removed);
  const ParticleSet<2> after = c.solid.stepper->host_copy();
  const auto xb = before.get<Vec2>(field::position);
  // Bit for bit: everything the rebuild only copies. The stress (tau, Be) passes through the new
  // solid's first stress pass with F = I + O(eps) (re-referenced at x): equal to within 1e-10 of
  // the largest stress (F = I only to the conditioning of the corrected gradient: measured
  // 5e-13); F is I afterwards to 1e-12, X = x exactly.
  double tau_max = 0, tau_diff = 0;
  Index k = 0;
  for (Index i = 0; i < before.size(); ++i) {
    if (xb[i][1] > 5) continue;  // excavated
    for (const char* f : {"x", "v", "eps_p", "p", "n", "vw", "material", "wet", "body", "m"}) {
      if (!before.has(f)) continue;
      const auto& a = before.raw(f);
      const auto& b = after.raw(f);
      const std::size_t c_ = std::size_t(a.info.components);
      if (a.info.type == FieldType::real)
        EXPECT_EQ(std::memcmp(a.reals.data() + std::size_t(i) * c_, b.reals.data() + std::size_t(k) * c_, c_ * sizeof(Real)), 0)
            << f << " of particle " << i;
      else
        EXPECT_EQ(std::memcmp(a.indices.data() + std::size_t(i) * c_, b.indices.data() + std::size_t(k) * c_, c_ * sizeof(Index)), 0)
            << f << " of particle " << i;
    }
    const Mat2 ta = before.get<Mat2>("tau")[i], tb = after.get<Mat2>("tau")[k];
    tau_max = std::max(tau_max, double(ta.cwiseAbs().maxCoeff()));
    tau_diff = std::max(tau_diff, double((ta - tb).cwiseAbs().maxCoeff()));
    EXPECT_EQ(after.get<Vec2>("X")[k], xb[i]);
    EXPECT_LT((after.get<Mat2>("F")[k] - Mat2::Identity()).norm(), 1e-12);
    ++k;
  }
  EXPECT_EQ(k, after.size());
  EXPECT_LE(tau_diff, 1e-10 * tau_max);
  std::printf("[ measured ] excavation rebuild: max |tau_after - tau_before| = %.2e of max |tau| (%zu kept)\n", tau_diff / tau_max,
              std::size_t(k));
  // and it runs on: 20 steps of the excavated column stay finite with converged PPEs
  for (int s = 0; s < 20; ++s) c.step(dt);
  EXPECT_TRUE(std::isfinite(c.solid.stepper->kinetic_energy()));
  EXPECT_TRUE(c.last.converged);
}

TEST(CouplingSelect, SelectParticlesCopiesEveryFieldInOrder) {
  ParticleSet<2> ps(exec::MemorySpace::host, 5);
  auto x = ps.add<Vec2>("x");
  auto id = ps.add<Index>("id");
  auto m = ps.add<Mat2>("M");
  for (Index i = 0; i < 5; ++i) {
    x[i] = Vec2(Real(i), Real(-i));
    id[i] = 10 + i;
    m[i] = Mat2::Constant(Real(i) / 3);
  }
  const auto s = select_particles<2>(ps, {4, 1, 2});
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.get<Index>("id")[0], 14);
  EXPECT_EQ(s.get<Index>("id")[1], 11);
  EXPECT_EQ(s.get<Vec2>("x")[2], Vec2(2, -2));
  EXPECT_EQ(s.get<Mat2>("M")[0], Mat2::Constant(Real(4) / 3));
  EXPECT_THROW(select_particles<2>(ps, {1, 1}), std::invalid_argument);
  EXPECT_THROW(select_particles<2>(ps, {5}), std::invalid_argument);
  EXPECT_EQ(select_particles<2>(ps, {}).size(), 0);
}

// The case file of cases/selborne reads, builds (6840 particles, 4 materials) and its excavation
// removes the cut: 9 m at 1:2 above y = 9 for x < 20 and the triangle to the crest (x = 38).
TEST(SelborneCase, CaseFileReadsBuildsAndExcavatesTheCut) {
  const auto doc = config::Document::load(std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/selborne-2d.toml");
  const auto spec = scene::read_case(doc);
  ASSERT_TRUE(spec.water.enabled);
  EXPECT_EQ(spec.solid.materials.size(), 4u);
  EXPECT_EQ(spec.water.geostatic_iterations, 2000);
  EXPECT_EQ(spec.in<2>().zones.size(), 1u);
  auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
  EXPECT_EQ(host.size(), 180 * 36 + 180 * 2);
  auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
  // the cut, counted on the lattice (particle centres at 0.25 + 0.5 k): above y = 9 for x < 20
  // (40 x 18) plus the particles above the slope y = 9 + (x - 20) / 2 for 20 < x < 38
  Index expect = 40 * 18;
  for (int i = 40; i < 76; ++i)
    for (int j = 18; j < 36; ++j) {
      const double xx = 0.25 + 0.5 * i, yy = 0.25 + 0.5 * j;
      if (yy > 9 + (xx - 20) / 2) ++expect;
    }
  EXPECT_EQ(scene::excavate<2>(spec, c), expect);
  const auto h = c.solid.stepper->host_copy();
  const auto mat = h.get<Index>("material");
  const auto x = h.get<Vec2>(field::position);
  for (Index i = 0; i < h.size(); ++i) {
    const double y = x[i][1];
    const Index want = y < 0 ? 3 : y > 16.5 ? 2 : y > 12 ? 1 : 0;
    ASSERT_EQ(mat[i], want) << "stratum at y = " << y;
  }
}

// The cut alone must leave the strata intact: the real cutting stood for two years before the
// recharge, and a plateau softened by the cut fails earlier than the recharge says (the k = 1e-8
// case failed at 70 kPa in the 60 m domain and stands in the 90 m one). The geostatic stage, the
// cut and its relaxation of both case files (d = 0.5, serial: about a minute each), then the
// largest plastic strain in the ground: measured 7.3e-4 / 7.9e-4 (surface layer of the plateau)
// with the wall 52 m behind the crest; with it 22 m behind 4.0e-3 (drained) and 1.6e-2 (k = 1e-8,
// at the wall column), where 109 and 73 particles passed 1e-3 (docs/cases/selborne.md "Domain
// width"). Bound 2e-3: softening by at most 2 kPa of c (-1 MPa per unit eps_p), a fifth of the
// weathered clay's 10 kPa.
TEST(SelborneCase, TheCutAloneLeavesTheStrataIntact) {
  const std::string dir = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/";
  for (const char* file : {"selborne-2d-drained.toml", "selborne-2d.toml"}) {
    const auto spec = scene::read_case(config::Document::load(dir + file));
    auto host = generate_bodies<2>(spec.in<2>().bodies, Real(spec.demo.spacing));
    auto c = scene::make_water_case<2>(spec, host, exec::Backend::serial);
    ASSERT_GT(scene::geostatic_and_excavate<2>(spec, c, Real(spec.time.dt)), 0) << file;
    const auto h = c.solid.stepper->host_copy();
    const auto eps_p = h.get<Real>("eps_p");
    const auto body = h.get<Index>("body");
    const auto x = h.get<Vec2>(field::position);
    double worst = 0;
    Index at = -1, over = 0;
    for (Index i = 0; i < h.size(); ++i) {
      if (body[i] != 0) continue;  // the ground (the base is body 1)
      if (eps_p[i] > 1e-3) ++over;
      if (eps_p[i] > worst) worst = eps_p[i], at = i;
    }
    ASSERT_GE(at, 0) << file << ": nothing yielded at all (a cut in these strata yields a little)";
    std::printf("[ measured ] %s: largest eps_p after the cut %.2e at (%.2f, %.2f); %d particles past 1e-3\n", file, worst,
                double(x[at][0]), double(x[at][1]), int(over));
    EXPECT_LT(worst, 2e-3) << file;
  }
}

// The drained variant (cases/selborne/selborne-2d-drained.toml, docs/cases/selborne.md "Drained
// recharge") is the committed case with two changes only: every stratum's k (1e-2 for 1e-8) and
// the zone's depth (y 9.5-10.5 for 7.5-8.5). Anything else drifting apart between the two files
// (a material, the stage, the cut, the tables) would make the comparison in the report unfair.
TEST(SelborneCase, DrainedVariantDiffersOnlyInPermeabilityAndZoneDepth) {
  const std::string dir = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/";
  const auto a = scene::read_case(config::Document::load(dir + "selborne-2d.toml"));
  const auto b = scene::read_case(config::Document::load(dir + "selborne-2d-drained.toml"));
  ASSERT_EQ(a.solid.materials.size(), b.solid.materials.size());
  for (std::size_t k = 0; k < a.solid.materials.size(); ++k) {
    EXPECT_EQ(a.solid.materials[k].name, b.solid.materials[k].name);
    EXPECT_EQ(a.solid.materials[k].E, b.solid.materials[k].E);
    EXPECT_EQ(a.solid.materials[k].cohesion, b.solid.materials[k].cohesion);
    EXPECT_EQ(a.solid.materials[k].friction_deg, b.solid.materials[k].friction_deg);
    EXPECT_EQ(a.solid.materials[k].softening, b.solid.materials[k].softening);
    EXPECT_EQ(a.water.material_permeability[k], 1e-8);
    EXPECT_EQ(b.water.material_permeability[k], 1e-2);
  }
  EXPECT_EQ(a.water.geostatic_iterations, b.water.geostatic_iterations);
  EXPECT_EQ(a.water.geostatic_permeability, b.water.geostatic_permeability);
  EXPECT_EQ(a.water.excavation_relaxation_iterations, b.water.excavation_relaxation_iterations);
  EXPECT_EQ(a.time.dt, b.time.dt);
  EXPECT_EQ(a.time.steps, b.time.steps);
  ASSERT_EQ(a.in<2>().zones.size(), 1u);
  ASSERT_EQ(b.in<2>().zones.size(), 1u);
  EXPECT_EQ(a.in<2>().zones[0].times, b.in<2>().zones[0].times);
  EXPECT_EQ(a.in<2>().zones[0].pressures, b.in<2>().zones[0].pressures);
  EXPECT_EQ(a.in<2>().zones[0].linear, b.in<2>().zones[0].linear);
  EXPECT_EQ(a.in<2>().zones[0].lo[0], b.in<2>().zones[0].lo[0]);
  EXPECT_EQ(a.in<2>().zones[0].hi[0], b.in<2>().zones[0].hi[0]);
  EXPECT_DOUBLE_EQ(b.in<2>().zones[0].lo[1] - a.in<2>().zones[0].lo[1], 2.0);
  EXPECT_DOUBLE_EQ(b.in<2>().zones[0].hi[1] - a.in<2>().zones[0].hi[1], 2.0);
  auto ha = generate_bodies<2>(a.in<2>().bodies, Real(a.demo.spacing));
  auto hb = generate_bodies<2>(b.in<2>().bodies, Real(b.demo.spacing));
  EXPECT_EQ(ha.size(), hb.size());
}

// The 3D extrusion (cases/selborne/selborne-3d-drained.toml, for the GPU) is the drained slice:
// the same materials, k, stage, steps and zone in the x-y plane, and 8 particle layers of the
// slice's lattice (4 m at d = 0.5).
TEST(SelborneCase, ThreeDExtrusionIsTheDrainedSlice) {
  const std::string dir = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/";
  const auto a = scene::read_case(config::Document::load(dir + "selborne-2d-drained.toml"));
  const auto b = scene::read_case(config::Document::load(dir + "selborne-3d-drained.toml"));
  EXPECT_EQ(b.dimension, 3);
  ASSERT_EQ(a.solid.materials.size(), b.solid.materials.size());
  for (std::size_t k = 0; k < a.solid.materials.size(); ++k) {
    EXPECT_EQ(a.solid.materials[k].cohesion, b.solid.materials[k].cohesion);
    EXPECT_EQ(a.solid.materials[k].friction_deg, b.solid.materials[k].friction_deg);
    EXPECT_EQ(a.water.material_permeability[k], b.water.material_permeability[k]);
  }
  EXPECT_EQ(a.water.geostatic_iterations, b.water.geostatic_iterations);
  EXPECT_EQ(a.water.excavation_relaxation_iterations, b.water.excavation_relaxation_iterations);
  EXPECT_EQ(a.time.dt, b.time.dt);
  EXPECT_EQ(a.time.steps, b.time.steps);
  ASSERT_EQ(b.in<3>().zones.size(), 1u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(a.in<2>().zones[0].lo[k], b.in<3>().zones[0].lo[k]);
    EXPECT_EQ(a.in<2>().zones[0].hi[k], b.in<3>().zones[0].hi[k]);
  }
  EXPECT_EQ(a.in<2>().zones[0].pressures, b.in<3>().zones[0].pressures);
  const auto ha = generate_bodies<2>(a.in<2>().bodies, Real(a.demo.spacing));
  const auto hb = generate_bodies<3>(b.in<3>().bodies, Real(b.demo.spacing));
  EXPECT_EQ(hb.size(), 8 * ha.size());
}
