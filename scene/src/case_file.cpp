#include "geosph/scene/case_spec.hpp"

#include <algorithm>
#include <cmath>

#include "geosph/fluid/uwp.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/core/math/time_table.hpp"
#include "geosph/solid/tl/materials.hpp"
#include "geosph/solid/tl/detail/passes.hpp"

namespace geosph::scene {

namespace {
using config::Bound;
using config::Node;

template <int D>
Vec<D> vec(const Node& n, std::string_view key) {
  const auto v = n.get<std::vector<double>>(key);
  if (v.size() != std::size_t(D))
    n.fail(key, "expected " + std::to_string(D) + " numbers (the case is " + std::to_string(D) +
                    "D), got " + std::to_string(v.size()));
  Vec<D> out;
  for (int k = 0; k < D; ++k) out[k] = Real(v[k]);
  return out;
}

int axis_of(const Node& n) {
  const auto a = n.get_choice_or("axis", "z", {"x", "y", "z"});
  return a == "x" ? 0 : a == "y" ? 1 : 2;
}

template <int D>
shapes::Shape<D> read_shape(const Node& s) {
  using namespace shapes;
  const std::string type = D == 2 ? s.get_choice("type", {"box", "disc", "ring", "polygon"})
                                  : s.get_choice("type", {"box", "cylinder", "hollow_cylinder", "extruded_polygon"});
  shapes::Shape<D> shape;
  if (type == "box") {
    shape = Box<D>{vec<D>(s, "min"), vec<D>(s, "max")};
  } else if (type == "disc" || type == "ring" || type == "cylinder" || type == "hollow_cylinder") {
    Round<D> r;
    r.centre = vec<D>(s, "centre");
    r.radius = Real(s.get<double>("radius", Bound<double>::positive()));
    if (type == "ring" || type == "hollow_cylinder")
      r.inner_radius = Real(s.get<double>("inner_radius", Bound<double>::in_open(0.0, double(r.radius))));
    if constexpr (D == 3) {
      r.axis = axis_of(s);
      r.length = Real(s.get<double>("length", Bound<double>::positive()));
    }
    shape = r;
  } else {
    Polygon<D> p;
    const auto flat = s.get<std::vector<double>>("vertices");
    if (flat.size() < 6 || flat.size() % 2)
      s.fail("vertices", "expected a flat list x0, y0, x1, y1, ... of at least 3 vertices");
    for (std::size_t k = 0; k < flat.size(); k += 2) p.vertices.emplace_back(Real(flat[k]), Real(flat[k + 1]));
    if constexpr (D == 3) {
      p.z0 = Real(s.get<double>("z0"));
      p.z1 = Real(s.get<double>("z1"));
      if (!(p.z1 > p.z0)) s.fail("z1", "must be greater than z0");
    }
    shape = p;
  }
  try {
    validate(shape, "shape");
  } catch (const std::invalid_argument& e) {
    s.fail("type", e.what());
  }
  return shape;
}

MaterialSpec read_material(const Node& m, std::string name) {
  MaterialSpec mat;
  mat.name = std::move(name);
  mat.model = m.get_choice("model", {"elastic", "rankine", "mohr_coulomb", "drucker_prager"});
  mat.E = m.get<double>("E", Bound<double>::positive());
  mat.nu = m.get<double>("nu", Bound<double>::in_open(-1.0, 0.5));
  if (mat.model == "rankine") mat.tensile_strength = m.get<double>("tensile_strength", Bound<double>::non_negative());
  if (mat.model == "mohr_coulomb" || mat.model == "drucker_prager") {
    mat.cohesion = m.get<double>("cohesion", Bound<double>::non_negative());
    mat.friction_deg = m.get<double>("friction_angle", Bound<double>::in(0.0, 89.0));
    mat.dilatancy_deg = m.get_or<double>("dilatancy_angle", 0.0, Bound<double>::in(0.0, mat.friction_deg));
  }
  if (mat.model != "elastic") {
    mat.softening = m.get_or<double>("softening", 0.0);
    mat.residual = m.get_or<double>("residual_strength", 0.0, Bound<double>::non_negative());
    mat.eps_limit = m.get_or<double>("eps_limit", 0.0, Bound<double>::non_negative());
  }
  mat.ambient_pressure = m.get_or<double>("ambient_pressure", 0.0, Bound<double>::non_negative());
  return mat;
}

/// A time table of D-vectors: `times` (strictly increasing, at most TimeTable::capacity) and
/// `values_key` (D numbers per time, flat), `interpolation` linear (default) or step.
VectorTableSpec read_vector_table(const Node& t, std::string_view values_key, int D) {
  VectorTableSpec v;
  v.times = t.get<std::vector<double>>("times");
  v.values = t.get<std::vector<double>>(values_key);
  if (v.times.empty()) t.fail("times", "expected at least one time");
  if (v.times.size() > std::size_t(TimeTable::capacity))
    t.fail("times", "at most " + std::to_string(TimeTable::capacity) + " entries");
  for (std::size_t k = 1; k < v.times.size(); ++k)
    if (!(v.times[k] > v.times[k - 1])) t.fail("times", "must increase strictly");
  if (v.values.size() != v.times.size() * std::size_t(D))
    t.fail(values_key, "expected " + std::to_string(D) + " numbers per time (flat: x0, y0" + (D == 3 ? ", z0" : "") +
                           ", x1, ...), " + std::to_string(v.times.size() * std::size_t(D)) + " in all; got " +
                           std::to_string(v.values.size()));
  v.linear = t.get_choice_or("interpolation", "linear", {"linear", "step"}) == "linear";
  return v;
}

Index axes_mask(const Node& t, std::string_view key, int D);

template <int D>
std::vector<BodySpec<D>> read_bodies(const Node& root, const SolidSpec& solid, std::vector<BodyExtra>& extra) {
  std::vector<BodySpec<D>> out;
  const auto bodies = root.tables("bodies");
  if (bodies.empty()) root.fail("bodies", "a case needs at least one [[bodies]] table");
  Index id = 0;
  for (const auto& b : bodies) {
    BodySpec<D> spec;
    spec.name = b.get<std::string>("name");
    for (const auto& o : out)
      if (o.name == spec.name) b.fail("name", "body '" + spec.name + "' is defined twice");
    spec.density = Real(b.get<double>("density", Bound<double>::positive()));
    spec.shape = read_shape<D>(b.table("shape"));
    spec.id = id++;
    BodyExtra e;
    // kind = "sample" (deformable, the default), "tool" or "membrane"; `tool = true` is the
    // older spelling of kind = "tool".
    const bool tool_flag = b.get_or<bool>("tool", false);
    const std::string kind = b.get_choice_or("kind", tool_flag ? "tool" : "sample", {"sample", "tool", "membrane"});
    if (tool_flag && kind != "tool") b.fail("tool", "tool = true contradicts kind = \"" + kind + "\"");
    e.tool = kind == "tool";
    e.membrane = kind == "membrane";
    if (e.membrane) e.membrane_pressure = b.get<double>("pressure", Bound<double>::non_negative());
    e.velocity = b.get_or<std::vector<double>>("velocity", std::vector<double>(D, 0.0));
    if (e.velocity.size() != std::size_t(D)) b.fail("velocity", "expected " + std::to_string(D) + " numbers");
    if (b.has("velocity_table")) {
      if (kind != "tool") b.fail("velocity_table", "only a tool has a velocity program (a sample's `velocity` is its initial velocity)");
      if (b.has("velocity")) b.fail("velocity_table", "give either `velocity` (constant) or `velocity_table`, not both");
      e.velocity_table = read_vector_table(b.table("velocity_table"), "velocities", D);
      e.velocity.assign(std::size_t(D), 0.0);
      for (int k = 0; k < D; ++k) e.velocity[std::size_t(k)] = e.velocity_table.values[std::size_t(k)];
    }
    if (b.has("force_control")) {
      if (kind != "tool") b.fail("force_control", "only a tool can be force-controlled");
      const Node fc = b.table("force_control");
      e.force_free = axes_mask(fc, "free", D);
      e.force_table = read_vector_table(fc, "forces", D);
      for (int k = 0; k < D; ++k)
        if (!(e.force_free >> k & 1))
          for (std::size_t t = 0; t < e.force_table.times.size(); ++t)
            if (e.force_table.values[t * std::size_t(D) + std::size_t(k)] != 0)
              fc.fail("forces", std::string("component ") + "xyz"[k] + " is not in `free`: its force must be 0 (its velocity is prescribed)");
    }
    if (b.has("material")) {
      if (!solid.enabled) b.fail("material", "the case defines no [material] or [[materials]]");
      const auto name = b.get<std::string>("material");
      Index k = -1;
      for (std::size_t m = 0; m < solid.materials.size(); ++m)
        if (solid.materials[m].name == name) k = Index(m);
      if (k < 0) {
        std::string names;
        for (const auto& m : solid.materials) names += (names.empty() ? "" : ", ") + m.name;
        b.fail("material", "no material named '" + name + "' (defined: " + names + ")");
      }
      e.material = k;
    }
    if (b.has("geostatic_stress")) {
      if (kind != "sample") b.fail("geostatic_stress", "only a sample body has an initial stress");
      if (b.has("initial_stress")) b.fail("geostatic_stress", "give either initial_stress or geostatic_stress, not both");
      const Node g = b.table("geostatic_stress");
      e.geostatic = true;
      e.geostatic_surface = g.get<double>("surface");
      e.geostatic_k0 = g.get<double>("k0", Bound<double>::in(0.0, 10.0));
    }
    if (b.has("initial_stress")) {
      if (kind != "sample") b.fail("initial_stress", "only a sample body has an initial stress");
      e.initial_stress = b.get<std::vector<double>>("initial_stress");
      if (e.initial_stress.size() != 3)
        b.fail("initial_stress", "expected 3 numbers: the Cauchy stress xx, yy, zz in Pa (tension positive; zz is the "
                                 "out-of-plane stress in 2D)");
    }
    extra.push_back(e);
    out.push_back(std::move(spec));
  }
  return out;
}

template <int D>
std::vector<ConstraintSpec<D>> read_constraints(const Node& root, const std::vector<BodySpec<D>>& bodies,
                                                const std::vector<BodyExtra>& extra) {
  std::vector<ConstraintSpec<D>> out;
  for (const auto& t : root.tables("constraints")) {
    ConstraintSpec<D> c;
    const auto name = t.get<std::string>("body");
    c.body = -1;
    for (const auto& b : bodies)
      if (b.name == name) c.body = b.id;
    if (c.body < 0) t.fail("body", "no body named '" + name + "'");
    if (extra[std::size_t(c.body)].tool || extra[std::size_t(c.body)].membrane)
      t.fail("body", "constraints hold velocity components of a sample body; '" + name + "' is a tool or membrane");
    c.region = read_shape<D>(t.table("region"));
    const auto fix = t.get<std::vector<std::string>>("fix");
    if (fix.empty()) t.fail("fix", "expected at least one of \"x\", \"y\"" + std::string(D == 3 ? ", \"z\"" : ""));
    for (const auto& a : fix) {
      const int k = a == "x" ? 0 : a == "y" ? 1 : a == "z" ? 2 : -1;
      if (k < 0 || k >= D) t.fail("fix", "unknown component '" + a + "' (expected x, y" + (D == 3 ? ", z" : "") + ")");
      c.mask |= Index(1) << k;
    }
    out.push_back(std::move(c));
  }
  return out;
}
Index axes_mask(const Node& t, std::string_view key, int D) {
  const auto fix = t.get<std::vector<std::string>>(key);
  if (fix.empty()) t.fail(key, "expected at least one of \"x\", \"y\"" + std::string(D == 3 ? ", \"z\"" : ""));
  Index mask = 0;
  for (const auto& a : fix) {
    const int k = a == "x" ? 0 : a == "y" ? 1 : a == "z" ? 2 : -1;
    if (k < 0 || k >= D) t.fail(key, "unknown component '" + a + "' (expected x, y" + (D == 3 ? ", z" : "") + ")");
    mask |= Index(1) << k;
  }
  return mask;
}

template <int D>
std::vector<std::string> body_names(const std::vector<BodySpec<D>>& bodies) {
  std::vector<std::string> names;
  for (const auto& b : bodies) names.push_back(b.name);
  return names;
}

Index body_index(const Node& t, std::string_view key, const std::vector<std::string>& names) {
  const auto name = t.get<std::string>(key);
  for (std::size_t b = 0; b < names.size(); ++b)
    if (names[b] == name) return Index(b);
  t.fail(key, "no body named '" + name + "'");
  return -1;
}

/// [[solid.friction_pairs]]: a contact coefficient for one pair of bodies (a body with itself: its
/// debris), beside [solid] contact_friction for the others (docs/case-file.md).
std::vector<solid::ContactFrictionPair> read_friction_pairs(const Node& root, const std::vector<std::string>& names,
                                                            const std::vector<BodyExtra>& extra, double mu_default) {
  std::vector<solid::ContactFrictionPair> out;
  const auto sol = root.optional_table("solid");
  if (!sol) return out;
  for (const auto& t : sol->tables("friction_pairs")) {
    const auto pair = t.get<std::vector<std::string>>("bodies");
    if (pair.size() != 2) t.fail("bodies", "expected two body names (the same name twice: a body's debris on itself)");
    solid::ContactFrictionPair fp;
    Index ids[2];
    for (int k = 0; k < 2; ++k) {
      ids[k] = -1;
      for (std::size_t b = 0; b < names.size(); ++b)
        if (names[b] == pair[std::size_t(k)]) ids[k] = Index(b);
      if (ids[k] < 0) t.fail("bodies", "no body named '" + pair[std::size_t(k)] + "'");
      if (ids[k] >= solid::ContactFriction::body_capacity)
        t.fail("bodies", "body '" + pair[std::size_t(k)] + "' is body " + std::to_string(ids[k] + 1) + "; friction pairs name the first " +
                             std::to_string(solid::ContactFriction::body_capacity) + " bodies only");
    }
    for (int k = 0; k < 2; ++k)
      if (extra[std::size_t(ids[k])].membrane)
        t.fail("bodies", "'" + pair[std::size_t(k)] + "' is a membrane: its ghosts carry a prescribed stress and take no part in contact friction");
    if (ids[0] == ids[1] && extra[std::size_t(ids[0])].tool)
      t.fail("bodies", "a rigid tool has no contact with itself");
    fp.a = ids[0];
    fp.b = ids[1];
    const bool rough = t.get_or<bool>("rough", false);
    if (rough == t.has("mu")) t.fail(rough ? "mu" : "bodies", "give either `mu` (0 <= mu < 1) or `rough = true`");
    if (!rough) {
      fp.mu = Real(t.get<double>("mu", Bound<double>::non_negative()));
      if (!(fp.mu < 1)) t.fail("mu", "must be below 1 (mu = sin of the contact layer's friction angle; docs/solid.md)");
    }
    for (const auto& o : out)
      if ((o.a == fp.a && o.b == fp.b) || (o.a == fp.b && o.b == fp.a))
        t.fail("bodies", "the pair '" + pair[0] + "', '" + pair[1] + "' is given twice");
    out.push_back(fp);
  }
  std::vector<Real> distinct;  // the coefficients the solid keeps (friction.hpp level_capacity)
  auto keep = [&](Real m) {
    bool seen = m < 0;
    for (Real d : distinct) seen = seen || d == m;
    if (!seen) distinct.push_back(m);
  };
  keep(Real(mu_default));
  for (const auto& o : out) keep(o.mu);
  if (int(distinct.size()) > solid::ContactFriction::level_capacity)
    sol->fail("friction_pairs", "at most " + std::to_string(solid::ContactFriction::level_capacity) +
                                    " distinct coefficients (contact_friction included)");
  return out;
}

/// `profile = { axis, coordinates, <values_key> }`: `width` values per coordinate (flat).
ProfileSpec read_profile(const Node& p, std::string_view values_key, std::size_t width, int D) {
  ProfileSpec v;
  const auto a = D == 2 ? p.get_choice("axis", {"x", "y"}) : p.get_choice("axis", {"x", "y", "z"});
  v.axis = a == "x" ? 0 : a == "y" ? 1 : 2;
  v.width = width;
  v.coordinates = p.get<std::vector<double>>("coordinates");
  v.values = p.get<std::vector<double>>(values_key);
  if (v.coordinates.size() < 2) p.fail("coordinates", "expected at least 2 coordinates");
  for (std::size_t k = 1; k < v.coordinates.size(); ++k)
    if (!(v.coordinates[k] > v.coordinates[k - 1])) p.fail("coordinates", "must increase strictly");
  if (v.values.size() != v.coordinates.size() * width)
    p.fail(values_key, "expected " + std::to_string(width) + " numbers per coordinate (flat), " +
                           std::to_string(v.coordinates.size() * width) + " in all; got " + std::to_string(v.values.size()));
  return v;
}

/// [[initial_stress]]: stresses of sample particles by region (after the bodies' own).
template <int D>
std::vector<InitialStressSpec<D>> read_initial_stress(const Node& root, const CaseSpec& c, const std::vector<BodySpec<D>>& bodies) {
  std::vector<InitialStressSpec<D>> out;
  const std::vector<std::string> names = body_names(bodies);
  for (const auto& t : root.tables("initial_stress")) {
    InitialStressSpec<D> r;
    r.body = body_index(t, "body", names);
    if (c.body_extra[std::size_t(r.body)].tool || c.body_extra[std::size_t(r.body)].membrane)
      t.fail("body", "only a sample body has an initial stress");
    r.region = read_shape<D>(t.table("region"));
    if (int(t.has("stress")) + int(t.has("geostatic")) + int(t.has("profile")) != 1)
      t.fail("stress", "give one of `stress` (3 numbers), `geostatic = { surface, k0 }` or `profile = { axis, coordinates, stresses }`");
    if (t.has("profile")) {
      r.profile = read_profile(t.table("profile"), "stresses", 3, D);
    } else if (t.has("stress")) {
      r.stress = t.get<std::vector<double>>("stress");
      if (r.stress.size() != 3) t.fail("stress", "expected 3 numbers: the Cauchy stress xx, yy, zz in Pa (tension positive)");
    } else {
      const Node g = t.table("geostatic");
      r.geostatic = true;
      r.surface = g.get<double>("surface");
      r.k0 = g.get<double>("k0", Bound<double>::in(0.0, 10.0));
    }
    out.push_back(std::move(r));
  }
  return out;
}

/// [[initial_velocity]]: velocities of sample particles by region or by a profile along an axis.
template <int D>
std::vector<InitialVelocitySpec<D>> read_initial_velocity(const Node& root, const std::vector<BodySpec<D>>& bodies,
                                                          const std::vector<BodyExtra>& extra) {
  std::vector<InitialVelocitySpec<D>> out;
  const std::vector<std::string> names = body_names(bodies);
  for (const auto& t : root.tables("initial_velocity")) {
    InitialVelocitySpec<D> v;
    v.body = body_index(t, "body", names);
    if (extra[std::size_t(v.body)].tool || extra[std::size_t(v.body)].membrane)
      t.fail("body", "an initial velocity is for a sample body (a tool's velocity is its program)");
    if (t.has("region")) {
      v.has_region = true;
      v.region = read_shape<D>(t.table("region"));
    }
    if (t.has("velocity") == t.has("profile")) t.fail("velocity", "give either `velocity` (D numbers) or `profile`");
    if (t.has("velocity")) {
      v.velocity = t.get<std::vector<double>>("velocity");
      if (v.velocity.size() != std::size_t(D)) t.fail("velocity", "expected " + std::to_string(D) + " numbers");
    } else {
      v.profile = read_profile(t.table("profile"), "velocities", std::size_t(D), D);
    }
    out.push_back(std::move(v));
  }
  return out;
}

/// [[region_probes]]: means over the particles of a region (solid cases).
template <int D>
std::vector<RegionProbeSpec<D>> read_region_probes(const Node& root, const CaseSpec& c) {
  std::vector<RegionProbeSpec<D>> out;
  for (const auto& t : root.tables("region_probes")) {
    if (!c.solid.enabled) t.fail("name", "region probes need a solid case ([material] or [[materials]])");
    RegionProbeSpec<D> r;
    r.name = t.get<std::string>("name");
    for (const auto& o : out)
      if (o.name == r.name) t.fail("name", "region probe '" + r.name + "' is defined twice");
    r.region = read_shape<D>(t.table("region"));
    out.push_back(std::move(r));
  }
  if (out.size() > 30) root.fail("region_probes", "at most 30 region probes");
  return out;
}

/// [[loads]]: surface pressures on regions of sample bodies.
template <int D>
std::vector<SurfaceLoadSpec<D>> read_loads(const Node& root, const SolidSpec& solid, const std::vector<BodySpec<D>>& bodies,
                                           const std::vector<BodyExtra>& extra) {
  std::vector<SurfaceLoadSpec<D>> out;
  const std::vector<std::string> names = body_names(bodies);
  for (const auto& t : root.tables("loads")) {
    if (!solid.enabled) t.fail("body", "loads need a solid case ([material] or [[materials]])");
    SurfaceLoadSpec<D> l;
    l.name = t.get<std::string>("name");
    for (const auto& o : out)
      if (o.name == l.name) t.fail("name", "load '" + l.name + "' is defined twice");
    l.body = body_index(t, "body", names);
    if (extra[std::size_t(l.body)].tool || extra[std::size_t(l.body)].membrane)
      t.fail("body", "a surface load acts on a sample body ('" + names[std::size_t(l.body)] +
                         "' is a tool or membrane: drive a tool with velocity_table or force_control)");
    l.region = read_shape<D>(t.table("region"));
    if (t.has("pressure")) {
      if (t.has("times") || t.has("pressures")) t.fail("pressure", "give either `pressure` (constant) or `times` and `pressures`, not both");
      l.times = {0.0};
      l.pressures = {t.get<double>("pressure")};
    } else {
      l.times = t.get<std::vector<double>>("times");
      l.pressures = t.get<std::vector<double>>("pressures");
      try {
        TimeTable::from(l.times, l.pressures, true);
      } catch (const std::invalid_argument& e) {
        t.fail("times", e.what());
      }
    }
    l.linear = t.get_choice_or("interpolation", "linear", {"linear", "step"}) == "linear";
    out.push_back(std::move(l));
  }
  if (out.size() > std::size_t(solid::SurfacePressures::capacity))
    root.fail("loads", "at most " + std::to_string(solid::SurfacePressures::capacity) + " surface loads");
  return out;
}

template <int D>
std::vector<MaterialRegionSpec<D>> read_material_regions(const Node& root, const SolidSpec& solid,
                                                         const std::vector<BodySpec<D>>& bodies,
                                                         const std::vector<BodyExtra>& extra) {
  std::vector<MaterialRegionSpec<D>> out;
  const std::vector<std::string> names = body_names(bodies);
  for (const auto& t : root.tables("material_regions")) {
    if (!solid.enabled) t.fail("material", "the case defines no [material] or [[materials]]");
    MaterialRegionSpec<D> r;
    r.body = body_index(t, "body", names);
    if (extra[std::size_t(r.body)].tool || extra[std::size_t(r.body)].membrane)
      t.fail("body", "material regions apply to sample bodies");
    const auto name = t.get<std::string>("material");
    r.material = -1;
    for (std::size_t m = 0; m < solid.materials.size(); ++m)
      if (solid.materials[m].name == name) r.material = Index(m);
    if (r.material < 0) t.fail("material", "no material named '" + name + "'");
    r.region = read_shape<D>(t.table("region"));
    out.push_back(std::move(r));
  }
  return out;
}

/// [water] and its sub-tables, [[excavation]], [[probes]] (docs/case-file.md "Pore water").
template <int D>
void read_water(const Node& root, CaseSpec& c) {
  SceneLists<D>& lists = c.in<D>();  // the bodies read, the water's lists filled here
  const auto& bodies = lists.bodies;
  auto& zones = lists.zones;
  auto& walls = lists.walls;
  auto& sealed = lists.sealed;
  auto& exc = lists.excavation;
  auto& probes = lists.probes;
  const std::vector<std::string> names = body_names(bodies);
  for (const auto& t : root.tables("excavation")) exc.push_back({read_shape<D>(t.table("region"))});
  for (const auto& t : root.tables("probes")) {
    PointProbeSpec<D> p;
    p.name = t.get<std::string>("name");
    for (const auto& o : probes)
      if (o.name == p.name) t.fail("name", "probe '" + p.name + "' is defined twice");
    p.point = vec<D>(t, "point");
    p.fields = t.get_or<std::vector<std::string>>("fields", {});
    probes.push_back(std::move(p));
  }
  const auto wt = root.optional_table("water");
  auto& w = c.water;
  if (!wt) {
    if (!exc.empty())
      root.tables("excavation")[0].fail("region", "excavation happens at the end of the geostatic stage of a case with [water] "
                                                  "(water.geostatic_iterations); a dry case has none");
    return;
  }
  if (!c.solid.enabled) wt->fail("rho_w", "[water] needs a solid case ([material] or [[materials]])");
  if (c.solid.stage_iterations > 0)
    root.table("solid").fail("stage_iterations", "a case with [water] has its own stage: water.geostatic_iterations");
  for (const auto& t : root.tables("initial_stress"))
    if (t.has("geostatic"))
      t.fail("geostatic", "is the dry lithostatic stress; a case with [water] builds its effective stress in its geostatic stage");
  if (const auto sol = root.optional_table("solid"); sol && sol->has("stage_damping"))
    sol->fail("stage_damping", "a case with [water] has its own stage: water.geostatic_damping");
  if (!exc.empty()) {
    // Excavation renumbers the particles after the stage, so the initial velocities (given by
    // particle before it) could not be given back: the run would start at rest, unlike the case.
    bool moving = !root.tables("initial_velocity").empty();
    for (const auto& e : c.body_extra)
      if (!e.tool && !e.membrane)
        for (double v : e.velocity) moving = moving || v != 0;
    if (moving)
      root.tables("excavation")[0].fail("region", "a case with [[excavation]] starts at rest after its stage; initial velocities "
                                                  "(body `velocity`, [[initial_velocity]]) are not kept across an excavation");
  }
  for (std::size_t b = 0; b < c.body_extra.size(); ++b)
    if (c.body_extra[b].geostatic)
      root.tables("bodies")[b].fail("geostatic_stress", "is the dry lithostatic stress; a case with [water] builds its "
                                                        "effective stress in its geostatic stage (water.geostatic_iterations)");
  w.enabled = true;
  w.rho_w = wt->get_or<double>("rho_w", 1000.0, Bound<double>::positive());
  double g = 0;
  for (double v : c.solid.gravity) g += v * v;
  w.g_ref = wt->get_or<double>("g_ref", g > 0 ? std::sqrt(g) : 9.81, Bound<double>::positive());
  // n0 in [0, 1): 0 is a dry skeleton in the mixture sense, 1 no skeleton at all.
  w.porosity = wt->get<double>("porosity", Bound<double>::in_open(0.0, 1.0));
  w.permeability = wt->get<double>("permeability", Bound<double>::non_negative());
  w.free_surface = wt->get_or<bool>("free_surface", true);
  w.surface_shift = wt->get_or<double>("surface_shift", 0.1, Bound<double>::in_open(0.0, 1.0));
  w.dirichlet_gradient = wt->get_choice_or("dirichlet_gradient", "pair_hydrostatic", {"pair_hydrostatic", "corrected", "pair"});
  w.projection = wt->get_choice_or("projection", "auto", {"approximate", "exact", "auto"});
  w.projection_stabilisation = wt->get_or<double>("projection_stabilisation", 0.2, Bound<double>::in(0.0, 1.0));
  w.projection_inner_rtol = wt->get_or<double>("projection_inner_rtol", 0.1, Bound<double>::in_open(0.0, 1.0));
  if (wt->has("cavitation_pressure")) {
    if (w.projection == "exact") wt->fail("cavitation_pressure", "works with projection = \"approximate\" only");
    w.cavitation = true;
    w.cavitation_pressure = wt->get<double>("cavitation_pressure", Bound<double>::less_than(0.0));
  }
  w.geostatic_iterations = wt->get_or<std::int64_t>("geostatic_iterations", 0, Bound<std::int64_t>::at_least(0));
  w.geostatic_damping = wt->get_or<double>("geostatic_damping", 0.02, Bound<double>::in(0.0, 1.0));
  w.excavation_relaxation_iterations =
      wt->get_or<std::int64_t>("excavation_relaxation_iterations", 0, Bound<std::int64_t>::at_least(0));
  if (wt->has("geostatic_permeability"))
    w.geostatic_permeability = wt->get<double>("geostatic_permeability", Bound<double>::positive());
  if (wt->has("excavation_relaxation_permeability"))
    w.excavation_relaxation_permeability = wt->get<double>("excavation_relaxation_permeability", Bound<double>::positive());
  w.material_porosity.assign(c.solid.materials.size(), w.porosity);
  w.material_permeability.assign(c.solid.materials.size(), w.permeability);
  w.body_porosity.assign(bodies.size(), -1.0);
  w.body_dry.assign(bodies.size(), false);
  for (std::size_t b = 0; b < bodies.size(); ++b) w.body_dry[b] = c.body_extra[b].tool || c.body_extra[b].membrane;
  for (const auto& m : wt->tables("materials")) {
    const auto name = m.get<std::string>("name");
    std::size_t k = c.solid.materials.size();
    for (std::size_t j = 0; j < c.solid.materials.size(); ++j)
      if (c.solid.materials[j].name == name) k = j;
    if (k == c.solid.materials.size()) m.fail("name", "no material named '" + name + "'");
    if (m.has("porosity")) w.material_porosity[k] = m.get<double>("porosity", Bound<double>::in_open(0.0, 1.0));
    if (m.has("permeability")) w.material_permeability[k] = m.get<double>("permeability", Bound<double>::non_negative());
  }
  for (const auto& t : wt->tables("bodies")) {
    const Index b = body_index(t, "name", names);
    w.body_dry[std::size_t(b)] = t.get_or<bool>("dry", w.body_dry[std::size_t(b)]);
    if (!w.body_dry[std::size_t(b)] && (c.body_extra[std::size_t(b)].tool || c.body_extra[std::size_t(b)].membrane))
      t.fail("dry", "tools and membranes are always dry (no pore water in a rigid tool or a ghost)");
    if (t.has("porosity")) w.body_porosity[std::size_t(b)] = t.get<double>("porosity", Bound<double>::in_open(0.0, 1.0));
  }
  w.ppe_rtol = fluid::PpeOptions{}.rtol;  // with or without [water.ppe] (1e-5 in a float build)
  if (auto p = wt->optional_table("ppe")) {
    w.ppe_solver = p->get_choice_or("solver", "default", {"default", "petsc", "hypre", "eigen-cg"});
    if (w.ppe_solver == "default") w.ppe_solver.clear();
    w.ppe_options = p->get_or<std::string>("options", "");
    w.ppe_rtol = p->get_or<double>("rtol", fluid::PpeOptions{}.rtol, Bound<double>::in_open(0.0, 1.0));
    w.ppe_max_iterations = p->get_or<std::int64_t>("max_iterations", 2000, Bound<std::int64_t>::at_least(1));
    w.ppe_setup_interval = p->get_or<std::int64_t>("setup_interval", 1, Bound<std::int64_t>::at_least(1));
    w.ppe_warm_start = p->get_or<bool>("warm_start", true);
  }
  for (const auto& z : wt->tables("zones")) {
    PressureZoneSpec<D> s;
    s.lo = vec<D>(z, "min");
    s.hi = vec<D>(z, "max");
    for (int k = 0; k < D; ++k)
      if (!(s.hi[k] > s.lo[k])) z.fail("max", "must exceed min in every component");
    s.times = z.get<std::vector<double>>("times");
    s.pressures = z.get<std::vector<double>>("pressures");
    if (s.times.empty() || s.times.size() != s.pressures.size())
      z.fail("pressures", "expected as many pressures as times (at least one)");
    if (s.times.size() > std::size_t(fluid::TimeTable::capacity))
      z.fail("times", "at most " + std::to_string(fluid::TimeTable::capacity) + " entries");
    for (std::size_t k = 1; k < s.times.size(); ++k)
      if (!(s.times[k] > s.times[k - 1])) z.fail("times", "must increase strictly");
    s.linear = z.get_choice_or("interpolation", "step", {"step", "linear"}) == "linear";
    zones.push_back(std::move(s));
  }
  if (zones.size() > 8) wt->fail("zones", "at most 8 pressure zones");
  for (const auto& t : wt->tables("walls")) walls.push_back({read_shape<D>(t.table("region")), axes_mask(t, "hold", D)});
  for (const auto& t : wt->tables("impermeable_faces")) sealed.push_back({read_shape<D>(t.table("region"))});
  if (!sealed.empty() && w.projection == "exact")
    wt->fail("impermeable_faces", "impermeable faces work with projection = \"approximate\" only (docs/fluid.md)");
}

/// The tables of dimension D into c.in<D>(): the bodies first, since they fill c.body_extra and
/// every later table names its body.
template <int D>
void read_lists(const Node& root, CaseSpec& c) {
  SceneLists<D>& l = c.in<D>();
  l.bodies = read_bodies<D>(root, c.solid, c.body_extra);
  if (c.solid.enabled) c.solid.friction_pairs = read_friction_pairs(root, body_names(l.bodies), c.body_extra, c.solid.contact_friction);
  l.constraints = read_constraints<D>(root, l.bodies, c.body_extra);
  l.material_regions = read_material_regions<D>(root, c.solid, l.bodies, c.body_extra);
  l.loads = read_loads<D>(root, c.solid, l.bodies, c.body_extra);
  l.initial_velocity = read_initial_velocity<D>(root, l.bodies, c.body_extra);
  l.region_probes = read_region_probes<D>(root, c);
  l.initial_stress = read_initial_stress<D>(root, c, l.bodies);
  read_water<D>(root, c);
}
}  // namespace

CaseSpec read_case(const config::Document& doc) {
  const Node root = doc.root();
  CaseSpec c;
  const Node meta = root.table("case");
  c.name = meta.get<std::string>("name");
  // The name makes the default output directory (out/<name>): a name, not a path.
  if (c.name.empty()) meta.fail("name", "must not be empty");
  if (c.name.size() > 100) meta.fail("name", "at most 100 characters (it names the output directory)");
  if (c.name.find_first_of("/\\") != std::string::npos || c.name == "." || c.name == ".." ||
      c.name.find_first_of(std::string("\0", 1)) != std::string::npos)
    meta.fail("name", "is a name, not a path: no '/', '\\', '.' or '..' (give the output directory with --out)");
  // (a directory name that shell tools misread: control characters, blanks only, a leading '-')
  for (const char ch : c.name)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) meta.fail("name", "must not hold control characters (a line break, a tab)");
  if (c.name.find_first_not_of(" \t") == std::string::npos) meta.fail("name", "must not be blanks only");
  if (c.name.front() == '-') meta.fail("name", "must not start with '-' (it names the output directory, which a command would read as an option)");
  c.dimension = int(meta.get<std::int64_t>("dimension", Bound<std::int64_t>::in(2, 3)));
  c.allow_distant_bodies = meta.get_or<bool>("allow_distant_bodies", false);

  const Node part = root.table("particles");
  c.demo.spacing = part.get<double>("spacing", Bound<double>::positive());
  // h_inf / d below 1 finds no neighbour on a lattice; far above 3 is no longer this method.
  c.demo.radius_factor = part.get_or<double>("radius_factor", 1.99, Bound<double>::in(1.0, 4.0));
  c.demo.skin_factor = part.get_or<double>("skin_factor", 0.25, Bound<double>::in(0.0, 2.0));

  if (auto m = root.optional_table("motion")) {
    c.demo.motion.angular_velocity = m->get_or<double>("angular_velocity", 0.0);
    const std::vector<double> zero(std::size_t(c.dimension), 0.0);
    const auto centre = m->get_or<std::vector<double>>("centre", zero);
    const auto vel = m->get_or<std::vector<double>>("velocity", zero);
    if (centre.size() != std::size_t(c.dimension)) m->fail("centre", "expected " + std::to_string(c.dimension) + " numbers");
    if (vel.size() != std::size_t(c.dimension)) m->fail("velocity", "expected " + std::to_string(c.dimension) + " numbers");
    for (int k = 0; k < c.dimension; ++k) {
      c.demo.motion.centre[k] = centre[k];
      c.demo.motion.velocity[k] = vel[k];
    }
  }

  const auto single = root.optional_table("material");
  const auto many = root.tables("materials");
  if (single && !many.empty()) root.fail("materials", "give either one [material] table or [[materials]] tables, not both");
  if (single) c.solid.materials.push_back(read_material(*single, "default"));
  for (const auto& m : many) {
    auto mat = read_material(m, m.get<std::string>("name"));
    for (const auto& o : c.solid.materials)
      if (o.name == mat.name) m.fail("name", "material '" + mat.name + "' is defined twice");
    if (!c.solid.materials.empty() && mat.model != c.solid.materials.front().model)
      m.fail("model", "every material of a case uses one model family (here '" + c.solid.materials.front().model +
                          "'); an elastic part can be a '" + c.solid.materials.front().model +
                          "' material that never yields");
    c.solid.materials.push_back(std::move(mat));
  }
  if (int(c.solid.materials.size()) > solid::max_materials)
    root.fail("materials", "at most " + std::to_string(solid::max_materials) + " materials per case");
  if (!c.solid.materials.empty()) {
    c.solid.enabled = true;
    const auto sol = root.optional_table("solid");
    c.solid.hourglass = sol ? sol->get_or<double>("hourglass", 0.1, Bound<double>::in(0.0, 10.0)) : 0.1;
    c.solid.cfl = sol ? sol->get_or<double>("cfl", 0.3, Bound<double>::in_open(0.0, 1.0)) : 0.3;
    c.solid.contact_yield = sol ? sol->get_or<bool>("contact_yield", false) : false;
    c.solid.detachment_keeps_stress = sol ? sol->get_or<bool>("detachment_keeps_stress", false) : false;
    c.solid.detach_fragments = sol ? sol->get_or<bool>("detach_fragments", false) : false;
    c.solid.damage_before_forces =
        sol && sol->get_choice_or("damage_update", "end_of_step", {"end_of_step", "before_forces"}) == "before_forces";
    c.solid.pairs_once = !sol || sol->get_choice_or("force_pass", "pairs_once", {"pairs_once", "gather"}) == "pairs_once";
    if (sol) {
      const std::string w = sol->get_choice_or("pair_weights", "automatic", {"automatic", "kept", "evaluated"});
      c.solid.pair_weights = w == "kept"        ? solid::PairWeightStorage::kept
                             : w == "evaluated" ? solid::PairWeightStorage::evaluated
                                                : solid::PairWeightStorage::automatic;
    }
    c.solid.gravity = sol ? sol->get_or<std::vector<double>>("gravity", std::vector<double>(std::size_t(c.dimension), 0.0))
                          : std::vector<double>(std::size_t(c.dimension), 0.0);
    if (c.solid.gravity.size() != std::size_t(c.dimension)) sol->fail("gravity", "expected " + std::to_string(c.dimension) + " numbers");
    if (sol && sol->has("contact_friction")) {
      c.solid.contact_friction = sol->get<double>("contact_friction", Bound<double>::non_negative());
      if (!(c.solid.contact_friction < 1))
        sol->fail("contact_friction", "must be below 1 (mu = sin of the contact layer's friction angle; docs/solid.md)");
    }
    if (sol && sol->has("artificial_viscosity")) {
      const Node av = sol->table("artificial_viscosity");
      c.solid.viscosity_alpha = av.get_or<double>("alpha", 0.0, Bound<double>::in(0.0, 10.0));
      c.solid.viscosity_beta = av.get_or<double>("beta", 0.0, Bound<double>::in(0.0, 10.0));
    }
    if (sol) {
      c.solid.stage_iterations = sol->get_or<std::int64_t>("stage_iterations", 0, Bound<std::int64_t>::at_least(0));
      c.solid.stage_damping = sol->get_or<double>("stage_damping", 0.02, Bound<double>::in(0.0, 1.0));
    }
  }

  const Node time = root.table("time");
  c.solid.dt_given = !c.solid.enabled || time.has("dt");
  c.time.dt = c.solid.dt_given ? time.get<double>("dt", Bound<double>::positive()) : 0.0;
  if (c.solid.enabled) c.solid.force_dt = time.get_or<bool>("force_dt", false);
  c.time.steps = time.get<std::int64_t>("steps", Bound<std::int64_t>::at_least(0));

  if (auto out = root.optional_table("output")) {
    c.output.snapshot_every = out->get_or<std::int64_t>("snapshot_every", 0, Bound<std::int64_t>::at_least(0));
    c.output.fields = out->get_or<std::vector<std::string>>("fields", {});
    c.output.probe_every = out->get_or<std::int64_t>("probe_every", 1, Bound<std::int64_t>::at_least(1));
    c.output.checkpoint_every = out->get_or<std::int64_t>("checkpoint_every", 0, Bound<std::int64_t>::at_least(0));
    c.output.overlap = out->get_choice_or("overlap", "auto", {"auto", "on", "off"});
  }

  if (c.dimension == 2)
    read_lists<2>(root, c);
  else
    read_lists<3>(root, c);
  // Keys of one kind of case are errors in the other, never silently ignored: the kinematic demo
  // (no material) moves by [motion] alone; a solid or water case by its physics.
  if (c.solid.enabled && root.optional_table("motion"))
    root.fail("motion", "[motion] prescribes the rigid motion of the kinematic demo (a case without materials); a solid "
                        "case moves by its physics (tools: `velocity`, `velocity_table`)");
  if (!c.solid.enabled) {
    const std::string why = "needs a solid case ([material] or [[materials]]); this kinematic demo moves by [motion] alone";
    for (const char* k : {"constraints", "initial_stress", "initial_velocity"})
      if (!root.tables(k).empty()) root.fail(k, why);
    for (const auto& b : root.tables("bodies"))
      for (const char* k : {"kind", "tool", "pressure", "velocity", "velocity_table", "force_control", "initial_stress", "geostatic_stress"})
        if (b.has(k)) b.fail(k, why);
  }
  if (c.solid.enabled) {
    bool sample = false;
    for (const auto& e : c.body_extra) sample = sample || (!e.tool && !e.membrane);
    if (!sample) root.fail("bodies", "a solid case needs at least one sample body (kind = \"sample\")");
  }
  doc.check_no_unknown_keys();
  return c;
}

std::vector<double> ProfileSpec::at(double c) const {
  std::size_t j = 0;
  while (j + 2 < coordinates.size() && c > coordinates[j + 1]) ++j;
  const double s = std::clamp((c - coordinates[j]) / (coordinates[j + 1] - coordinates[j]), 0.0, 1.0);
  std::vector<double> out(width);
  for (std::size_t k = 0; k < width; ++k) out[k] = (1 - s) * values[j * width + k] + s * values[(j + 1) * width + k];
  return out;
}

}  // namespace geosph::scene
