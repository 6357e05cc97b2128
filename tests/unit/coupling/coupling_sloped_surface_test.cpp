// Stability of the pressure force at a sloped free surface (docs/fluid.md, "Pressure force at
// Dirichlet particles"). A saturated elastic slope (20 m x 10 m, 1:2 face, d = 0.5 m, k = 1e-8 m/s)
// after a drained geostatic stage, loaded by a Dirichlet zone 10 kPa above hydrostatic under the
// toe, has no damping but also no energy source: its kinetic energy must not grow. With the
// corrected gradient at the Dirichlet rows it grows (the instability that broke the Selborne runs,
// measured: x20 in 20 s); with the pair gradient plus the missing hydrostatic part (the default) it decays.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "geosph_test/case_driver.hpp"
#include "geosph_test/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

const char* slope_case = R"([case]
name = "sloped-surface"
dimension = 2
[particles]
spacing = 0.5
[[materials]]
name = "soil"
model = "elastic"
E = 20e6
nu = 0.4
[solid]
gravity = [0.0, -9.81]
cfl = 0.45
[[bodies]]
name = "ground"
density = 2000
material = "soil"
shape = { type = "polygon", vertices = [0.0, 0.0, 20.0, 0.0, 20.0, 10.0, 15.0, 10.0, 5.0, 5.0, 0.0, 5.0] }
[[bodies]]
name = "base"
density = 2000
material = "soil"
shape = { type = "box", min = [0.0, -1.0], max = [20.0, 0.0] }
[[constraints]]
body = "base"
region = { type = "box", min = [-1.0, -2.0], max = [21.0, 0.0] }
fix = ["x", "y"]
[[constraints]]
body = "ground"
region = { type = "box", min = [-1.0, -1.0], max = [0.5, 11.0] }
fix = ["x"]
[[constraints]]
body = "ground"
region = { type = "box", min = [19.5, -1.0], max = [21.0, 11.0] }
fix = ["x"]
[water]
porosity = 0.5
permeability = 1e-8
# the Dirichlet-row gradients compared are the approximate projection's (the exact one uses the
# corrected gradient at every row: docs/fluid.md, "Exact projection")
projection = "approximate"
geostatic_iterations = 2000
geostatic_permeability = 0.1
[[water.bodies]]
name = "base"
dry = true
[[water.walls]]
region = { type = "box", min = [-1.0, -1.0], max = [0.5, 11.0] }
hold = ["x"]
[[water.walls]]
region = { type = "box", min = [19.5, -1.0], max = [21.0, 11.0] }
hold = ["x"]
[[water.zones]]
min = [3.0, 2.5]
max = [7.0, 3.5]
times = [0.0]
pressures = [30e3]
[time]
dt = 1e-3
steps = 20000
[output]
snapshot_every = 0
checkpoint_every = 0
probe_every = 50
)";

struct Energy {
  double early = 0, late = 0;  // max kinetic energy for t <= 3 s and for t >= 17 s
};

Energy run_slope(const fs::path& dir, const std::string& gradient) {
  fs::create_directories(dir);
  const fs::path c = dir / "case.toml";
  std::ofstream(c) << slope_case;
  const auto r = geosph_test::shell(geosph_test::geosph_program.string() + " run " + c.string() + " --device serial --quiet --overwrite --out " +
                                    (dir / "out").string() + " --set water.dirichlet_gradient=" + gradient);
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir / "out" / "probes.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) cols.push_back(line);
  const auto ke = std::find(cols.begin(), cols.end(), "kinetic_energy") - cols.begin();
  EXPECT_LT(ke, std::ptrdiff_t(cols.size())) << "no kinetic_energy column";
  Energy e;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) v.push_back(std::stod(line));
    if (v.size() != cols.size()) continue;
    if (v[0] <= 3.0) e.early = std::max(e.early, v[std::size_t(ke)]);
    if (v[0] >= 17.0) e.late = std::max(e.late, v[std::size_t(ke)]);
  }
  return e;
}

}  // namespace

TEST(CouplingSlopedSurface, PressureForceAtTheSurfaceInjectsNoEnergy) {
  ASSERT_TRUE(fs::exists(geosph_test::geosph_program)) << "the geosph program is not built: " << geosph_test::geosph_program;
  geosph_test::TempDir dir;
  const Energy ph = run_slope(dir.path() / "pair_hydrostatic", "pair_hydrostatic");
  const Energy corr = run_slope(dir.path() / "corrected", "corrected");
  std::printf("[ measured ] sloped surface, max kinetic energy [J/m] t<=3 s / t>=17 s: pair_hydrostatic %.3g / %.3g, "
              "corrected %.3g / %.3g\n",
              ph.early, ph.late, corr.early, corr.late);
  // Stable: no source, so the late energy stays below the early one; 0.1 leaves room for the
  // beating of the slope's modes (measured ratio 1e-5: the soil's own damping wins).
  EXPECT_GT(ph.early, 0.0);
  EXPECT_LT(ph.late, 0.1 * ph.early);
  // The comparison: the corrected gradient at the surface rows pumps energy (measured x20).
  EXPECT_GT(corr.late, 3.0 * corr.early);
}
