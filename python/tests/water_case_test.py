"""A coupled case file run from Python through the scene module (ctest python_water_case).

geosph.WaterCase builds a saturated column as `geosph run` builds it: 4 particles wide at
d = 0.25 m, 6 m of clay (n0 0.5, rho_s 2000) on a dry fixed base, lateral walls, a drained
geostatic stage (3000 iterations at k = 0.1 m/s), then the excavation of the top metre. The
column is the one of the C++ test CouplingCase.GeostaticStageAndExcavationKeepStressesExactly.
Checks:
  (1) after stage and excavation the skeleton carries the buoyant weight: sigma'_yy at 1.125,
      3.125 and 5.125 m below the original top within 5% of -(rho_sat - rho_w) g depth (the C++
      test's mark: the surface row holds p = 0 at d/2 below the top, 1.2 kPa against 10-60 kPa;
      measured there within 2%), and 16 particles were excavated (4 rows of 4);
  (2) 200 coupled steps after it (at the clay's own k = 1e-8: undrained, so the cut's unloading
      is taken by the pore pressure and sigma' below the new surface stays; the 1.125 m row is
      the new surface row, p = 0 there, and carries almost nothing: not checked) keep that state
      at 3.125 and 5.125 m (|v| small against g t) and the PPE reports a converged solve;
  (3) the projection is reported: the default `auto` keeps the approximate one for this case (it
      has a cut) and says why; set, it says "as set"; the column without the cut takes the exact
      one at this b = dt n0 g / k = 2e5;
  (4) bad use raises: a dry case (ValueError), an unknown field (KeyError).
Exits 1 on any failed check.
"""
import pathlib
import sys
import tempfile

import numpy as np

import geosph
from checks import check, exit_code, raises

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The column of the C++ test, with a longer stage, the cut and the steps of this test.
COLUMN = (ROOT / "tests/data/saturated-column-2d.toml").read_text()
COLUMN = COLUMN.replace("geostatic_iterations = 1500", "geostatic_iterations = 3000")
COLUMN = COLUMN.replace("[time]\nsteps = 0\n", "[time]\nsteps = 200\ndt = 4e-4\n")
COLUMN += '\n[[excavation]]\nregion = { type = "box", min = [-1.0, 5.0], max = [2.0, 7.0] }\n'
assert "geostatic_iterations = 3000" in COLUMN and "dt = 4e-4" in COLUMN

def buoyant_profile(c):
    x, tau, wet = c.field("x"), c.field("tau"), c.field("wet")
    out = []
    for depth in (1.125, 3.125, 5.125):
        rows = (wet == 1) & (np.abs(x[:, 1] - (6 - depth)) < 0.13)
        out.append((depth, tau[rows, 1, 1].mean(), -(0.5 * 1000 + 0.5 * 2000 - 1000) * 9.81 * depth))
    return out


with tempfile.TemporaryDirectory() as tmp:
    case = pathlib.Path(tmp) / "column.toml"
    case.write_text(COLUMN)
    c = geosph.WaterCase(str(case), space="serial")
    print(f"geosph {geosph.__version__}: {c.size} particles after the cut, dt {c.dt:g} s; {c.projection}")
    check(c.excavated == 16, "the excavation removed the top 4 rows of 4", c.excavated, 16)
    check(c.size == 6 * 4 * 4 + 2 * 4 - 16, "particles left (soil 96 + base 8 - 16)", c.size, 88)
    for depth, s, ref in buoyant_profile(c):
        check(abs(s / ref - 1) <= 0.05, f"after the stage: sigma'_yy at {depth} m / buoyant weight", round(s / ref, 4), 1.0)
    c.step(200)
    vmax = float(np.linalg.norm(c.field("v"), axis=1).max())
    check(vmax <= 0.01 * 9.81 * 200 * c.dt, "200 steps later: max |v| / (g t) <= 1%", vmax / (9.81 * 200 * c.dt), "<= 0.01")
    for depth, s, ref in buoyant_profile(c)[1:]:  # the 1.125 m row is the new surface row now
        check(abs(s / ref - 1) <= 0.05, f"200 steps later: sigma'_yy at {depth} m / buoyant weight", round(s / ref, 4), 1.0)
    ppe = c.ppe()
    check(ppe["iterations"] > 0 and ppe["relative_residual"] <= 1e-8, "the last PPE solve converged",
          (ppe["iterations"], ppe["relative_residual"]), "<= 1e-8 (rtol 1e-10)")
    check(abs(c.time - 200 * c.dt) < 1e-12, "the clock: 200 dt", c.time, 200 * c.dt)
    check(c.projection.startswith("approximate (auto") and "[[excavation]]" in c.projection,
          "the default auto with a cut", c.projection, "approximate (auto ... [[excavation]] ...)")
    given = geosph.WaterCase(str(case), ['water.projection="approximate"'], space="serial", stage=False)
    check(given.projection.startswith("approximate (as set"), "projection as set", given.projection, "approximate (as set ...)")
    uncut = pathlib.Path(tmp) / "uncut.toml"
    uncut.write_text(COLUMN[:COLUMN.index("\n[[excavation]]")])
    auto = geosph.WaterCase(str(uncut), space="serial", stage=False)
    check(auto.projection.startswith("exact (auto"), "auto at b = 2e5 without the cut", auto.projection, "exact (auto ...)")
    check(raises(KeyError, lambda: c.field("no_such_field")), "an unknown field (KeyError)", "raised", "raised")
    check(raises(ValueError, lambda: geosph.WaterCase(str(ROOT / "cases/brazilian/ring-2d-ci.toml"))),
          "a dry case is refused (ValueError)", "raised", "raised")

sys.exit(exit_code("python water case"))
