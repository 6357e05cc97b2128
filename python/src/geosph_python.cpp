// The Python module geosph (docs/api/python.md): a saturated 2D soil column whose pore pressure a
// Python object gives. Its evaluate(t, x) -> (p, grad_p) is called once per step through
// PythonPorePressure, a coupling::PorePressureModel<2> (geosph/coupling/seepage.hpp), and
// coupling::ExternalSeepage turns it into the force on the skeleton, f_ext = -V grad p. Only public
// headers are used, as by a program built against the installed package (docs/api/package.md).
//
// The GIL is held throughout: the model is called from the thread that called step(), outside the
// solid's OpenMP loops.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "geosph/core/math/tensor.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/solid/constitutive/elastic.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "geosph/core/config/document.hpp"
#include "geosph/scene/case_spec.hpp"
#include "geosph/scene/particles.hpp"
#include "geosph/scene/solid_scene.hpp"
#include "geosph/scene/water_case.hpp"

namespace py = pybind11;
using namespace geosph;

namespace {

/// A copy of a host particle field as a numpy array: (n,) for scalars and index fields, (n, D)
/// for vectors, (n, D, D) for tensors (geosph's D x D matrices are column-major in memory).
template <int D>
py::array field_array(const ParticleSet<D>& h, const std::string& name) {
  if (!h.has(name)) throw py::key_error("geosph: no particle field '" + name + "'");
  const auto& f = h.raw(name);
  const auto n = py::ssize_t(h.size());
  if (f.info.type == FieldType::index) {
    py::array_t<Index> a(n);
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = f.indices.host(Index(i));
    return std::move(a);
  }
  const int c = f.info.components;
  if (c == 1) {
    py::array_t<Real> a(n);
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = f.reals.host(Index(i));
    return std::move(a);
  }
  if (c == D) {
    py::array_t<Real> a({n, py::ssize_t(D)});
    auto w = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) w(i, k) = f.reals.host(Index(D * i + k));
    return std::move(a);
  }
  py::array_t<Real> a({n, py::ssize_t(D), py::ssize_t(D)});
  auto w = a.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i)
    for (int r = 0; r < D; ++r)
      for (int k = 0; k < D; ++k) w(i, r, k) = f.reals.host(Index(D * D * i + r + D * k));
  return std::move(a);
}

/// A dry solid case from a case file (docs/case-file.md), built by the scene module as `geosph
/// run` builds it (docs/api/scene.md): particles, materials, tools and their programs, loads,
/// supports, initial state, the self-weight stage. Stepping, fields and tool forces from Python;
/// no output files (the program writes those).
class SolidCaseBase {
 public:
  virtual ~SolidCaseBase() = default;
  virtual void step(Real dt, int count) = 0;
  virtual py::array field(const std::string& name) const = 0;
  virtual std::vector<std::string> field_names() const = 0;
  virtual py::array_t<double> body_force(const std::string& tool) = 0;
  virtual std::vector<std::string> tools() const = 0;
  virtual double time() const = 0;
  virtual Index size() const = 0;
  virtual double stable_dt() const = 0;
  virtual double kinetic_energy() = 0;
  virtual double dt() const = 0;
};

template <int D>
class SolidCaseD final : public SolidCaseBase {
 public:
  SolidCaseD(const scene::CaseSpec& spec, exec::Backend backend, bool stage, const std::string& file)
      : host0_(scene::generate_particles<D>(spec)) {
    s_ = scene::make_solid_scene<D>(spec, host0_, backend);  // host0_ gets the kinds and velocities
    // The step as the program takes it (scene::run_dt, method.md section 7).
    try {
      dt_ = scene::run_dt(spec, stable_dt());
    } catch (const std::invalid_argument& e) {
      throw py::value_error("geosph.SolidCase: " + file + ": " + e.what());
    }
    if (stage) scene::run_self_weight_stage<D>(spec, s_, host0_, Real(dt_));
  }
  double dt() const override { return dt_; }
  void step(Real dt, int count) override {
    for (int k = 0; k < count; ++k) s_.step(dt);
    if (!std::isfinite(s_.solid.stepper->kinetic_energy()))
      throw std::runtime_error("geosph: the state is not finite after step " + std::to_string(s_.loop->steps()));
  }
  py::array field(const std::string& name) const override { return field_array<D>(s_.solid.stepper->host_copy(), name); }
  std::vector<std::string> field_names() const override {
    std::vector<std::string> names;
    for (const auto& f : s_.solid.stepper->particles().fields()) names.push_back(f.name);
    return names;
  }
  py::array_t<double> body_force(const std::string& tool) override {
    Index id = -1;
    try {
      id = s_.tool(tool);
    } catch (const std::invalid_argument& e) {
      throw py::key_error(std::string("geosph: ") + e.what());
    }
    const Vec<D> f = s_.body_force(id);
    py::array_t<double> a(D);
    auto w = a.mutable_unchecked<1>();
    for (int k = 0; k < D; ++k) w(k) = double(f[k]);
    return a;
  }
  std::vector<std::string> tools() const override {
    std::vector<std::string> names;
    for (const auto& t : s_.solid.tools) names.push_back(t.first);
    return names;
  }
  double time() const override { return s_.time(); }
  Index size() const override { return s_.solid.stepper->particles().size(); }
  double stable_dt() const override { return double(s_.solid.stable_dt); }
  double kinetic_energy() override { return s_.solid.stepper->kinetic_energy(); }

 private:
  ParticleSet<D> host0_;
  scene::SolidScene<D> s_;
  double dt_ = 0;
};

class SolidCase {
 public:
  SolidCase(const std::string& file, const std::vector<std::string>& overrides, const std::string& space, bool stage) {
    const auto doc = config::Document::load(file, overrides);
    spec_ = scene::read_case(doc);
    if (spec_.water.enabled)
      throw py::value_error("geosph.SolidCase: " + file + " has [water]: use geosph.WaterCase");
    if (!spec_.solid.enabled)
      throw py::value_error("geosph.SolidCase: " + file + " has no materials (the kinematic demo): nothing to solve");
    const exec::Backend b = space == "openmp" ? exec::Backend::openmp : space == "serial" ? exec::Backend::serial
                                                                                          : throw py::value_error("geosph: space must be 'serial' or 'openmp', not '" + space + "'");
    if (spec_.dimension == 2)
      c_ = std::make_unique<SolidCaseD<2>>(spec_, b, stage, file);
    else
      c_ = std::make_unique<SolidCaseD<3>>(spec_, b, stage, file);
    dt_ = c_->dt();
  }
  /// `count` steps of dt (the case's step when dt is None).
  void step(int count, std::optional<double> dt) {
    if (count < 0) throw py::value_error("geosph: count must be >= 0");
    c_->step(Real(dt.value_or(dt_)), count);
  }
  SolidCaseBase& c() { return *c_; }
  const SolidCaseBase& c() const { return *c_; }
  const scene::CaseSpec& spec() const { return spec_; }
  double dt() const { return dt_; }

 private:
  scene::CaseSpec spec_;
  std::unique_ptr<SolidCaseBase> c_;
  double dt_ = 0;
};

/// A coupled soil-water case ([water]) from a case file, built by the scene module as `geosph
/// run` builds it: the solid case, the u-w-p pore water, the coupled stepper, then (unless
/// stage=False) the geostatic stage and the excavation. Stepping, fields and the PPE's last report
/// from Python; no output files.
class WaterCaseBase {
 public:
  virtual ~WaterCaseBase() = default;
  virtual void step(Real dt, int count) = 0;
  virtual py::array field(const std::string& name) const = 0;
  virtual std::vector<std::string> field_names() const = 0;
  virtual double time() const = 0;
  virtual Index size() const = 0;
  virtual double stable_dt() const = 0;
  virtual double kinetic_energy() = 0;
  virtual double dt() const = 0;
  virtual Index excavated() const = 0;
  virtual py::dict ppe() const = 0;
  virtual std::string projection() const = 0;
};

template <int D>
class WaterCaseD final : public WaterCaseBase {
 public:
  WaterCaseD(const scene::CaseSpec& spec, exec::Backend backend, bool stage, const std::string& file)
      : host0_(scene::generate_particles<D>(spec)) {
    c_ = scene::make_water_case<D>(spec, host0_, backend);
    try {
      dt_ = scene::run_dt(spec, double(c_.solid.stable_dt));
    } catch (const std::invalid_argument& e) {
      throw py::value_error("geosph.WaterCase: " + file + ": " + e.what());
    }
    if (stage) excavated_ = scene::geostatic_and_excavate<D>(spec, c_, Real(dt_));
  }
  double dt() const override { return dt_; }
  void step(Real dt, int count) override {
    for (int k = 0; k < count; ++k) {
      c_.step(dt);
      if (!std::isfinite(c_.last.relative_residual))
        throw std::runtime_error("geosph: the PPE's residual is not finite at step " + std::to_string(c_.coupled->steps()));
    }
    if (!std::isfinite(c_.solid.stepper->kinetic_energy()))
      throw std::runtime_error("geosph: the state is not finite after step " + std::to_string(c_.coupled->steps()));
  }
  py::array field(const std::string& name) const override { return field_array<D>(c_.solid.stepper->host_copy(), name); }
  std::vector<std::string> field_names() const override {
    std::vector<std::string> names;
    for (const auto& f : c_.solid.stepper->particles().fields()) names.push_back(f.name);
    return names;
  }
  double time() const override { return c_.coupled->time(); }
  Index size() const override { return c_.solid.stepper->particles().size(); }
  double stable_dt() const override { return double(c_.solid.stable_dt); }
  double kinetic_energy() override { return c_.solid.stepper->kinetic_energy(); }
  Index excavated() const override { return excavated_; }
  py::dict ppe() const override {
    py::dict d;
    d["iterations"] = c_.last.iterations;
    d["relative_residual"] = c_.last.relative_residual;
    d["dirichlet_rows"] = c_.last.dirichlet;
    d["backend"] = c_.last.backend;
    return d;
  }
  std::string projection() const override {
    return std::string(c_.params.projection == fluid::Projection::exact ? "exact" : "approximate") + " (" +
           c_.projection.reason + ")";
  }

 private:
  ParticleSet<D> host0_;
  scene::WaterCase<D> c_;
  double dt_ = 0;
  Index excavated_ = 0;
};

class WaterCase {
 public:
  WaterCase(const std::string& file, const std::vector<std::string>& overrides, const std::string& space, bool stage) {
    const auto doc = config::Document::load(file, overrides);
    spec_ = scene::read_case(doc);
    if (!spec_.water.enabled)
      throw py::value_error("geosph.WaterCase: " + file + " has no [water] (use geosph.SolidCase for a dry case)");
    const exec::Backend b = space == "openmp" ? exec::Backend::openmp : space == "serial" ? exec::Backend::serial
                                                                                          : throw py::value_error("geosph: space must be 'serial' or 'openmp', not '" + space + "'");
    if (spec_.dimension == 2)
      c_ = std::make_unique<WaterCaseD<2>>(spec_, b, stage, file);
    else
      c_ = std::make_unique<WaterCaseD<3>>(spec_, b, stage, file);
    dt_ = c_->dt();
  }
  void step(int count, std::optional<double> dt) {
    if (count < 0) throw py::value_error("geosph: count must be >= 0");
    c_->step(Real(dt.value_or(dt_)), count);
  }
  WaterCaseBase& c() { return *c_; }
  const WaterCaseBase& c() const { return *c_; }
  const scene::CaseSpec& spec() const { return spec_; }
  double dt() const { return dt_; }

 private:
  scene::CaseSpec spec_;
  std::unique_ptr<WaterCaseBase> c_;
  double dt_ = 0;
};

using RealArray = py::array_t<Real, py::array::c_style | py::array::forcecast>;
using Provides = coupling::PorePressureModel<2>::Provides;

Provides parse_provides(const std::string& s) {
  if (s == "pressure") return Provides::pressure;
  if (s == "pressure_and_gradient") return Provides::pressure_and_gradient;
  if (s == "force_density") return Provides::force_density;
  throw py::value_error("geosph: provides must be 'pressure', 'pressure_and_gradient' or 'force_density', not '" + s + "'");
}

/// The trampoline: a pore-pressure model that calls a Python object. evaluate(t, x) gets the
/// current positions as an (n, 2) array (a copy) and returns (p, g): p of shape (n,), g of shape
/// (n, 2) or None. Without an attribute `provides` on the object, g = None means "pressure" (the
/// SPH gradient of p over the wet neighbours is taken) and an array "pressure_and_gradient";
/// with provides = "force_density" g is the force per unit volume on the skeleton [N/m^3].
class PythonPorePressure final : public coupling::PorePressureModel<2> {
 public:
  explicit PythonPorePressure(py::object model) : model_(std::move(model)) {
    if (!py::hasattr(model_, "evaluate")) throw py::type_error("geosph: the pore-pressure model has no method evaluate(t, x)");
    evaluate_ = model_.attr("evaluate");
    if (py::hasattr(model_, "provides")) {
      fixed_ = true;
      provides_ = parse_provides(py::str(model_.attr("provides")));
    }
  }
  Provides provides() const override { return provides_; }

  void evaluate(double t, const std::vector<Vec2>& x, std::vector<Real>& p, std::vector<Vec2>& g) override {
    const auto n = py::ssize_t(x.size());
    RealArray xa({n, py::ssize_t(2)});
    auto xw = xa.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) xw(i, 0) = x[std::size_t(i)](0), xw(i, 1) = x[std::size_t(i)](1);
    py::object r = evaluate_(t, xa);
    if (!py::isinstance<py::tuple>(r) || py::len(r) != 2)
      throw py::type_error("geosph: evaluate(t, x) must return a tuple (p, grad_p)");
    auto pair = r.cast<py::tuple>();
    RealArray pa = RealArray::ensure(pair[0]);
    if (!pa || pa.ndim() != 1 || pa.shape(0) != n)
      throw py::value_error("geosph: evaluate(t, x) returned p that is not a float array of shape (" + std::to_string(n) + ",)");
    auto pr = pa.unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) p[std::size_t(i)] = pr(i);
    const bool has_g = !pair[1].is_none();
    if (!fixed_) provides_ = has_g ? Provides::pressure_and_gradient : Provides::pressure;
    if (provides_ != Provides::pressure && !has_g)
      throw py::value_error("geosph: the model provides a gradient or force density but returned None for it");
    if (has_g) {
      RealArray ga = RealArray::ensure(pair[1]);
      if (!ga || ga.ndim() != 2 || ga.shape(0) != n || ga.shape(1) != 2)
        throw py::value_error("geosph: evaluate(t, x) returned grad_p that is not a float array of shape (" + std::to_string(n) + ", 2)");
      auto gr = ga.unchecked<2>();
      for (py::ssize_t i = 0; i < n; ++i) g[std::size_t(i)] = Vec2(gr(i, 0), gr(i, 1));
    }
  }

 private:
  py::object model_, evaluate_;
  bool fixed_ = false;
  Provides provides_ = Provides::pressure;
};

/// The column of the in-tree test CouplingExternal.* and of the package consumer: oedometric (x
/// held everywhere), two dry support rows below y = 0 held in y, the soil above wet, every
/// particle of saturated mass rho_sat V0 (the water moves with the skeleton, docs/coupling.md).
struct ColumnSpec {
  double height = 0.3, spacing = 0.01;
  int width_cells = 4;
  double E = 5e7, nu = 0.3, rho_s = 2650, porosity = 0.4, rho_w = 1000, g = 9.81;
  double rho_sat() const { return (1 - porosity) * rho_s + porosity * rho_w; }
};

ParticleSet<2> saturated_column_particles(const ColumnSpec& s) {
  const double d = s.spacing;
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, Real(-2 * d)), Vec2(Real(s.width_cells * d), Real(s.height))},
                                 Real(s.rho_sat()), 0, "column"}},
                               Real(d));
  fluid::add_water_fields<2>(ps, Real(s.porosity));
  auto fixed = ps.add<Index>(solid::field::fixed);
  auto wet = ps.get<Index>(fluid::field::wet);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) {
    fixed[i] = 1;  // v_x held
    if (X[i](1) < 0) {
      fixed[i] |= 2;  // support rows: v_y held, dry
      wet[i] = 0;
    }
  }
  return ps;
}

class SaturatedColumn {
 public:
  SaturatedColumn(const ColumnSpec& s, const std::string& space) : spec_(s), openmp_(space == "openmp") {
    if (space != "serial" && space != "openmp") throw py::value_error("geosph: space must be 'serial' or 'openmp', not '" + space + "'");
    if (!(s.spacing > 0 && s.height >= 2 * s.spacing && s.width_cells >= 1))
      throw py::value_error("geosph: the column needs spacing > 0, height >= 2 spacing, width_cells >= 1");
    const auto ps = saturated_column_particles(s);
    solid::SolidParams p;
    p.spacing = Real(s.spacing);
    p.gravity = Vec3(0, Real(-s.g), 0);
    const solid::ElasticOnly model{solid::Elastic::from_E_nu(Real(s.E), Real(s.nu))};
    solid_ = openmp_ ? solid::make_tl_solid<2, exec::OpenMP>(ps, model, p) : solid::make_tl_solid<2, exec::Serial>(ps, model, p);
    rebuild_stepper();
  }

  /// None: no pore pressure (the skeleton carries the saturated weight).
  void set_pore_pressure_model(py::object model) {
    std::unique_ptr<coupling::ExternalSeepage<2>> seep;
    if (!model.is_none()) {
      auto& ps = solid_->particles();
      auto force = openmp_ ? fluid::make_pressure_force<2, exec::OpenMP>(ps, Real(spec_.spacing), Real(1.99))
                           : fluid::make_pressure_force<2, exec::Serial>(ps, Real(spec_.spacing), Real(1.99));
      seep = std::make_unique<coupling::ExternalSeepage<2>>(ps, std::make_shared<PythonPorePressure>(model), std::move(force));
    } else if (solid_->particles().has(solid::field::external_force)) {
      // The solid adds f_ext to its forces while the field exists: the old model's must go.
      auto fe = solid_->particles().get<Vec2>(solid::field::external_force);  // host spaces only
      for (Index i = 0; i < fe.size(); ++i) fe[i] = Vec2::Zero();
    }
    const double t = stepper_->time();
    const auto n = stepper_->steps();
    stepper_.reset();  // it points to the old seepage model
    seep_ = std::move(seep);
    rebuild_stepper();
    stepper_->set_clock(t, n);
    model_ = model;
  }

  Real stable_dt(Real cfl) const { return solid_->stable_dt(cfl); }
  void geostatic(int iterations, Real dt, Real damping) { stepper_->geostatic(iterations, dt, damping); }
  void step(Real dt, int count) {
    for (int k = 0; k < count; ++k) stepper_->step(dt);
  }

  /// A copy of one particle field: Real -> (n,), Vec2 -> (n, 2), Mat2 -> (n, 2, 2) [row, column],
  /// Index -> (n,) int32.
  py::array field(const std::string& name) const { return field_array<2>(solid_->host_copy(), name); }

  std::vector<std::string> field_names() const {
    std::vector<std::string> names;
    for (const auto& f : solid_->particles().fields()) names.push_back(f.name);
    return names;
  }

  /// The effective (Cauchy) stress sigma' = tau / J, (n, 2, 2); compression negative.
  py::array_t<Real> effective_stress() const {
    const auto h = solid_->host_copy();
    auto tau = h.get<Mat2>(solid::field::kirchhoff_stress);
    auto F = h.get<Mat2>(solid::field::deformation_gradient);
    const auto n = py::ssize_t(h.size());
    py::array_t<Real> a({n, py::ssize_t(2), py::ssize_t(2)});
    auto w = a.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const Real J = math::det<2>(F[Index(i)]);
      for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k) w(i, r, k) = tau[Index(i)](r, k) / J;
    }
    return a;
  }

  Index size() const { return solid_->particles().size(); }
  double time() const { return stepper_->time(); }
  std::int64_t steps() const { return stepper_->steps(); }
  double kinetic_energy() { return solid_->kinetic_energy(); }
  const ColumnSpec& spec() const { return spec_; }
  py::object model() const { return model_; }

 private:
  void rebuild_stepper() {
    stepper_ = openmp_ ? coupling::make_coupled_stepper<2, exec::OpenMP>(*solid_, seep_.get())
                       : coupling::make_coupled_stepper<2, exec::Serial>(*solid_, seep_.get());
  }

  ColumnSpec spec_;
  bool openmp_;
  std::unique_ptr<solid::SolidStepper<2>> solid_;
  std::unique_ptr<coupling::ExternalSeepage<2>> seep_;  // on solid_'s particles
  std::unique_ptr<coupling::CoupledStepper<2>> stepper_;  // on solid_ and seep_
  py::object model_ = py::none();
};

}  // namespace

PYBIND11_MODULE(geosph, m) {
  m.doc() = "geosph: couple a Python pore-pressure model to SPH soil (docs/api/python.md)";
  m.attr("__version__") = GEOSPH_PYTHON_VERSION;
  m.attr("real") = std::is_same_v<Real, float> ? "float" : "double";

  py::class_<SaturatedColumn>(m, "SaturatedColumn", R"doc(
A saturated 2D soil column (plane strain, linear elastic Hencky skeleton): width_cells x height/spacing
particles of the soil (y from 0 to height, wet) on two dry support rows (y < 0, held in y); x held
everywhere (lateral walls); gravity -g along y; particle mass rho_sat V0 with
rho_sat = (1 - porosity) rho_s + porosity rho_w. Its pore pressure comes from `model`, any object
with evaluate(t, x) -> (p, grad_p): x an (n, 2) array of current positions, p of shape (n,),
grad_p of shape (n, 2) or None (then the SPH gradient of p is taken). An attribute
provides = 'pressure' | 'pressure_and_gradient' | 'force_density' fixes the meaning of grad_p.
The skeleton feels f = -V grad p each step.)doc")
      .def(py::init([](double height, double spacing, int width_cells, double E, double nu, double rho_s, double porosity,
                       double rho_w, double g, py::object model, const std::string& space) {
             ColumnSpec s;
             s.height = height, s.spacing = spacing, s.width_cells = width_cells, s.E = E, s.nu = nu;
             s.rho_s = rho_s, s.porosity = porosity, s.rho_w = rho_w, s.g = g;
             auto c = std::make_unique<SaturatedColumn>(s, space);
             c->set_pore_pressure_model(std::move(model));
             return c;
           }),
           py::kw_only(), py::arg("height") = 0.3, py::arg("spacing") = 0.01, py::arg("width_cells") = 4,
           py::arg("E") = 5e7, py::arg("nu") = 0.3, py::arg("rho_s") = 2650.0, py::arg("porosity") = 0.4,
           py::arg("rho_w") = 1000.0, py::arg("g") = 9.81, py::arg("model") = py::none(), py::arg("space") = "serial")
      .def("set_pore_pressure_model", &SaturatedColumn::set_pore_pressure_model, py::arg("model"),
           "Replace the pore-pressure model (None: no pore pressure); the clock is kept.")
      .def_property_readonly("model", &SaturatedColumn::model)
      .def("stable_dt", &SaturatedColumn::stable_dt, py::arg("cfl") = Real(0.3), "cfl * d / c_p [s]")
      .def("geostatic", &SaturatedColumn::geostatic, py::arg("iterations"), py::arg("dt"), py::arg("damping") = Real(0.02),
           "Damped geostatic stage (dynamic relaxation): `iterations` coupled steps with v scaled by 1 - damping "
           "after each, then v = 0; the clock is reset to 0.")
      .def("step", &SaturatedColumn::step, py::arg("dt"), py::arg("count") = 1, "`count` coupled steps of dt")
      .def("field", &SaturatedColumn::field, py::arg("name"),
           "A copy of a particle field: x, X, v (n, 2); tau (Kirchhoff), F (n, 2, 2); p, m, V0 (n,); fixed, wet (n,) ...")
      .def("field_names", &SaturatedColumn::field_names)
      .def("effective_stress", &SaturatedColumn::effective_stress, "sigma' = tau / J, (n, 2, 2), compression negative")
      .def("kinetic_energy", &SaturatedColumn::kinetic_energy)
      .def_property_readonly("size", &SaturatedColumn::size)
      .def_property_readonly("time", &SaturatedColumn::time)
      .def_property_readonly("steps", &SaturatedColumn::steps)
      .def_property_readonly("height", [](const SaturatedColumn& c) { return c.spec().height; })
      .def_property_readonly("spacing", [](const SaturatedColumn& c) { return c.spec().spacing; })
      .def_property_readonly("width_cells", [](const SaturatedColumn& c) { return c.spec().width_cells; })
      .def_property_readonly("porosity", [](const SaturatedColumn& c) { return c.spec().porosity; })
      .def_property_readonly("rho_s", [](const SaturatedColumn& c) { return c.spec().rho_s; })
      .def_property_readonly("rho_w", [](const SaturatedColumn& c) { return c.spec().rho_w; })
      .def_property_readonly("rho_sat", [](const SaturatedColumn& c) { return c.spec().rho_sat(); })
      .def_property_readonly("g", [](const SaturatedColumn& c) { return c.spec().g; });
  py::class_<SolidCase>(m, "SolidCase", R"doc(
A dry solid case read from a case file (docs/case-file.md) with optional --set style overrides,
built by the scene module as `geosph run` builds it (particles, materials, tools and their
programs, loads, supports, initial state, then the self-weight stage when the case has one).
No output files are written. Cases with [water] are refused: geosph.WaterCase runs them.)doc")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&, bool>(), py::arg("case_file"),
           py::arg("overrides") = std::vector<std::string>{}, py::arg("space") = "openmp", py::arg("stage") = true)
      .def("step", &SolidCase::step, py::arg("count") = 1, py::arg("dt") = py::none(),
           "`count` steps of dt (default: the case's time.dt, or the stable bound when it gives none)")
      .def("field", [](const SolidCase& c, const std::string& n) { return c.c().field(n); }, py::arg("name"),
           "A copy of a particle field: (n,), (n, D) or (n, D, D)")
      .def("field_names", [](const SolidCase& c) { return c.c().field_names(); })
      .def("body_force", [](SolidCase& c, const std::string& tool) { return c.c().body_force(tool); }, py::arg("tool"),
           "The contact force on a tool [N; N/m in 2D], shape (D,)")
      .def_property_readonly("tools", [](const SolidCase& c) { return c.c().tools(); })
      .def_property_readonly("time", [](const SolidCase& c) { return c.c().time(); })
      .def_property_readonly("size", [](const SolidCase& c) { return c.c().size(); })
      .def_property_readonly("dt", &SolidCase::dt)
      .def_property_readonly("stable_dt", [](const SolidCase& c) { return c.c().stable_dt(); })
      .def_property_readonly("dimension", [](const SolidCase& c) { return c.spec().dimension; })
      .def_property_readonly("name", [](const SolidCase& c) { return c.spec().name; })
      .def("kinetic_energy", [](SolidCase& c) { return c.c().kinetic_energy(); });
  py::class_<WaterCase>(m, "WaterCase", R"doc(
A coupled soil-water case ([water], docs/case-file.md "Pore water") read from a case file with
optional --set style overrides, built by the scene module as `geosph run` builds it: the solid,
the u-w-p pore water on its particles, the coupled stepper; then, unless stage=False, the
geostatic stage and the excavation ([[excavation]]). No output files are written.)doc")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&, bool>(), py::arg("case_file"),
           py::arg("overrides") = std::vector<std::string>{}, py::arg("space") = "openmp", py::arg("stage") = true)
      .def("step", &WaterCase::step, py::arg("count") = 1, py::arg("dt") = py::none(),
           "`count` coupled steps of dt (default: the case's time.dt, or the stable bound when it gives none)")
      .def("field", [](const WaterCase& c, const std::string& n) { return c.c().field(n); }, py::arg("name"),
           "a copy of one particle field (p: the pore pressure [Pa]; tau: Kirchhoff stress of the skeleton)")
      .def("field_names", [](const WaterCase& c) { return c.c().field_names(); })
      .def_property_readonly("time", [](const WaterCase& c) { return c.c().time(); })
      .def_property_readonly("size", [](const WaterCase& c) { return c.c().size(); })
      .def_property_readonly("dt", &WaterCase::dt)
      .def_property_readonly("stable_dt", [](const WaterCase& c) { return c.c().stable_dt(); })
      .def_property_readonly("dimension", [](const WaterCase& c) { return c.spec().dimension; })
      .def_property_readonly("name", [](const WaterCase& c) { return c.spec().name; })
      .def_property_readonly("excavated", [](const WaterCase& c) { return c.c().excavated(); },
                             "particles the excavation removed after the stage")
      .def_property_readonly("projection", [](const WaterCase& c) { return c.c().projection(); },
                             "the PPE's projection and why (water.projection)")
      .def("ppe", [](const WaterCase& c) { return c.c().ppe(); }, "the last PPE solve: iterations, relative_residual, ...")
      .def("kinetic_energy", [](WaterCase& c) { return c.c().kinetic_energy(); });
}
