#include "runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "build_info.hpp"
#include "exit_codes.hpp"
#include "overlapped_output.hpp"
#include "probe_watchdog.hpp"
#include "geosph/core/io/checkpoint.hpp"
#include "geosph/core/io/probe_csv.hpp"
#include "geosph/core/io/run_json.hpp"
#include "geosph/core/io/snapshot.hpp"
#include "geosph/core/particles/finite_check.hpp"
#include "geosph/core/particles/particle_io.hpp"
#include "geosph/core/particles/placement.hpp"
#include "geosph/core/particles/reorder.hpp"
#include "geosph/solid/constitutive/elastic.hpp"
#include "geosph/scene/particles.hpp"
#include "geosph/scene/solid_scene.hpp"
#include "geosph/scene/water_case.hpp"
#include "geosph/core/exec/counters.hpp"
#include "geosph/core/exec/pass_times.hpp"
#include "geosph/fluid/ppe.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/scene/probes.hpp"
#include "geosph/scene/ranks.hpp"
#include "geosph/scene/water_ranks.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/core/exec/with_backend.hpp"

namespace geosph::app {

// The program is the scene module's client: case description, builders and probes.
using namespace geosph::scene;

namespace {
using clock_type = std::chrono::steady_clock;

double since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

std::string hms(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--:--";
  const long t = long(s + 0.5);
  return fmt::format("{:02d}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

struct Failure : std::runtime_error {
  int code;
  // On ranks: whether this rank prints it (a failure every rank meets alike: rank 0 alone; one
  // that agreed() shared: rank 0 where it met it, else the ranks that did).
  bool print = true;
  bool shared = false;  // made by agreed() (else met by every rank alike, printed by rank 0)
  Failure(int c, const std::string& m) : std::runtime_error(m), code(c) {}
};

/// On MPI ranks, a Failure one rank meets is every rank's: fn runs on every rank (on rank 0
/// alone with `root_only`: the output directory's files), the ranks agree on the largest exit
/// code, and every rank throws it, so none waits in a collective the others left. One rank:
/// fn, as it is.
template <class Fn>
void agreed(const par::Communicator& comm, bool root_only, Fn&& fn) {
  if (comm.size() == 1) {
    fn();
    return;
  }
  int code = 0;
  std::string what;
  if (!root_only || comm.rank() == 0) try {
      fn();
    } catch (const Failure& f) {
      code = f.code, what = f.what();
    } catch (const std::exception& e) {
      code = exit_internal, what = e.what();
    }
  const int all = int(comm.max(double(code)));
  if (all == 0) return;
  const bool rank0_met = comm.max(comm.rank() == 0 && code != 0 ? 1.0 : 0.0) > 0;
  Failure f(all, code != 0 ? what : "another rank stopped the run (its message names why)");
  f.print = comm.rank() == 0 ? code != 0 || !rank0_met : code != 0 && !rank0_met;
  f.shared = true;
  throw f;
}

/// A Failure every rank meets alike, from an error decided over the ranks (CollectiveError,
/// CollectiveRefusal): said once, by rank 0, with the same exit code everywhere.
inline Failure everyones_failure(const par::Communicator& comm, int code, const std::string& what) {
  Failure f(code, what);
  f.shared = true;
  f.print = comm.rank() == 0;
  return f;
}

/// An output file that could not be written, met in the time loop (ends the run with exit 3).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// What the run loop needs of a case, whatever physics it has.
template <int D>
struct Runnable {
  virtual ~Runnable() = default;
  virtual void step(double dt) = 0;
  virtual ParticleSet<D> host_copy() const = 0;
  /// The named fields (all when empty) of the state on the host, where there is no state_set():
  /// on ranks the gathered set, only what the output writes.
  virtual ParticleSet<D> host_fields(const std::vector<std::string>& names) const {
    (void)names;
    return host_copy();
  }
  virtual bool all_finite() = 0;
  /// The first non-finite value of the state's fields (the watchdog), or none (demo: none).
  virtual NonFiniteValue non_finite() { return {}; }
  /// The largest particle speed (0 where the motion is prescribed: the kinematic demo).
  virtual double speed_max() { return 0; }
  virtual Index size() const = 0;
  virtual std::vector<std::string> probe_columns() const = 0;
  /// Probe columns that read NaN by design now (a point probe whose particle was excavated): the
  /// watchdog passes over them.
  virtual std::vector<std::string> vanished_probe_columns() const { return {}; }
  virtual std::vector<double> probe_values() = 0;  // without time and step
  virtual void record(io::RunJson& info) const = 0;
  /// What a resumed run needs beyond the fields (a checkpoint's string metadata).
  virtual std::map<std::string, std::string> checkpoint_metadata() const { return {}; }
  /// What the steppers hold, by physics (`check`'s bytes per particle).
  virtual std::vector<exec::MemoryPart> memory_use() const { return {}; }
  /// The energy watchdog (EnergyWatchdog): "" while the scene holds no energy it was not given,
  /// else what it gained; and why it is off for this scene ("" when on).
  virtual std::string energy_gain(double dt) {
    (void)dt;
    return "";
  }
  virtual std::string energy_watchdog_off() const { return "not a dry solid case"; }
  /// On ranks: the steps between the scene's checks of how far the particles have moved (0: one rank).
  virtual int rebalance_check_every() const { return 0; }
  /// The steppers' particle set (nullptr: only host_copy): output and checks read it without a
  /// copy where it lives in host memory (with_host_fields).
  virtual const ParticleSet<D>* state_set() const { return nullptr; }
  /// The fields of the state, without copying it.
  virtual std::vector<FieldInfo> field_infos() const {
    if (const ParticleSet<D>* ps = state_set()) return ps->fields();
    return host_copy().fields();
  }
};

/// The named fields of the run's state (all of them when `names` is empty) as a host-memory set
/// of their own: the copy a snapshot of a state in device memory needs, and the copy an
/// overlapped write (output.overlap) needs of any state, since the write outlives its step.
template <int D>
ParticleSet<D> owned_host_fields(const Runnable<D>& r, const std::vector<std::string>& names) {
  const ParticleSet<D>* ps = r.state_set();
  if (!ps) return r.host_fields(names);
  ParticleSet<D> out(exec::MemorySpace::host, ps->size());
  for (const auto& info : ps->fields()) {
    if (!names.empty() && std::find(names.begin(), names.end(), info.name) == names.end()) continue;
    out.add_raw(info);
    auto& dst = out.raw(info.name);
    const auto& src = ps->raw(info.name);
    if (info.type == FieldType::real)
      exec::deep_copy(dst.reals, src.reals);
    else
      exec::deep_copy(dst.indices, src.indices);
  }
  return out;
}

/// Calls fn with a host-memory set that holds the named fields of the run's state (all of them
/// when `names` is empty): the stepper's own set where it lives in host memory (no copy), else a
/// copy of those fields alone. A full host copy of a 1e7-particle 3D set is about 5 GB: made for
/// every snapshot and checkpoint it set the peak memory of a host run at 1.8 times what its
/// steppers hold (docs/speed-accuracy.md, "Bytes per particle").
template <int D, class Fn>
void with_host_fields(const Runnable<D>& r, const std::vector<std::string>& names, Fn&& fn) {
  const ParticleSet<D>* ps = r.state_set();
  if (ps && ps->space() == exec::MemorySpace::host) {
    fn(*ps);
    return;
  }
  fn(owned_host_fields(r, names));
}

/// run.json's `performance.pass_times` (`--pass-times`; exec/pass_times.hpp): the time loop's
/// passes by call site, per step, largest first, and on a GPU the device's time between them
/// (reductions, copies, libraries' kernels, idle); printed too where `print`. On ranks, rank 0's.
void record_pass_times(io::RunJson& info, const exec::PassTimes& t, std::int64_t steps, bool print) {
  const double per = steps > 0 ? 1e3 / double(steps) : 0.0;  // seconds in the loop -> ms a step
  info.set("performance.pass_times.busy_ms_per_step", t.busy_seconds * per);
  info.set("performance.pass_times.between_ms_per_step", t.between_seconds * per);
  info.set("performance.pass_times.launches_per_step", steps > 0 ? double(t.launches()) / double(steps) : 0.0);
  if (print)
    fmt::print("pass times, ms a step of the time loop ({} steps): passes {:.4f}, between them {:.4f}\n", steps,
               t.busy_seconds * per, t.between_seconds * per);
  for (std::size_t k = 0; k < t.sites.size(); ++k) {
    const auto& s = t.sites[k];
    const std::string key = "performance.pass_times.sites." + std::to_string(k + 1);
    info.set(key + ".site", s.site);
    info.set(key + ".launches", s.launches);
    info.set(key + ".ms_per_step", s.seconds * per);
    if (print && k < 16) fmt::print("  {:9.4f}  {:6d} launches  {}\n", s.seconds * per, s.launches, s.site);
  }
}

/// The energy watchdog of a dry solid scene (issue 23; docs/speed-accuracy.md, "The extremes"). A
/// stable step can only lose mechanical energy, to plasticity, damping, viscosity, the hourglass
/// springs and the collision stress (none of which is in the sum), so the kinetic plus stored
/// elastic energy E = KE + sum V0 psi(B_e) can grow only by the work of gravity,
/// W_g = sum m g . (x - x_start). An unstable step (a time.force_dt above the bound) makes energy
/// from nothing: the run stops when the gain E(t) - E(start) - W_g(t) exceeds the larger of the
/// largest |W_g| so far, E(start) and the round-off floor: the kinetic energy of the sample's mass
/// moving one ulp of its largest coordinate per step, 0.5 M (eps x_max / dt)^2 (negligible in
/// double; in float it is what the positions' rounding alone makes: measured on the extremes
/// block, 1e-6 J/m against 1e-5 J/m of floor). Measured (docs): the 4-bound ringing gained 478
/// times the allowance; stable runs at most 0.015 of it. Off where other work
/// enters the scene: moving or force-driven tools, surface loads, an ambient pressure, membranes
/// (and water: not a dry case).
template <int D>
struct EnergyWatchdog {
  std::string off;  // why it is off, "" when on
  Vec<D> g = Vec<D>::Zero();
  Index bodies = 0;
  bool started = false;
  double e0 = 0, w0 = 0, w_max = 0;
  double mass = 0, x_max = 0;  // the deformable bodies' mass, the largest |coordinate| (round-off floor)
  std::vector<double> body_mass;  // per body (constant in a dry scene): one reduction fewer a body and row
  std::vector<bool> tool;         // per body: a tool (at rest where the watchdog is on: no work)
  double ratio_max = 0;  // the largest gain / allowed seen (run.json run.energy_gain_ratio_max)

  static EnergyWatchdog from(const CaseSpec& spec, const ParticleSet<D>& host) {
    EnergyWatchdog w;
    const auto m = host.template get<Real>(field::mass);
    const auto X = host.template get<Vec<D>>(field::ref_position);
    const auto body = host.template get<Index>(field::body);
    w.bodies = Index(spec.in<D>().bodies.size());
    w.body_mass.assign(std::size_t(w.bodies), 0.0);
    w.tool.assign(std::size_t(w.bodies), false);
    for (std::size_t b = 0; b < spec.body_extra.size() && b < w.tool.size(); ++b) w.tool[b] = spec.body_extra[b].tool;
    for (Index i = 0; i < host.size(); ++i) {
      const auto b = std::size_t(body[i]);
      if (b < w.body_mass.size()) w.body_mass[b] += double(m[i]);
      if (b < spec.body_extra.size() && (spec.body_extra[b].tool || spec.body_extra[b].membrane)) continue;
      w.mass += double(m[i]);
      w.x_max = std::max(w.x_max, double(X[i].cwiseAbs().maxCoeff()));
    }
    for (int k = 0; k < D; ++k) w.g[k] = Real(spec.solid.gravity[std::size_t(k)]);
    for (const auto& e : spec.body_extra) {
      bool moving = e.velocity_table.given() || e.force_free != 0;
      for (double v : e.velocity) moving = moving || v != 0;
      if (e.tool && moving) w.off = "a tool moves or is force-driven (its work is not summed)";
      if (e.membrane) w.off = "membranes (their pressure's work is not summed)";
    }
    for (const auto& m : spec.solid.materials)
      if (m.ambient_pressure != 0) w.off = "an ambient pressure (its work is not summed)";
    if (!spec.in<D>().loads.empty()) w.off = "surface loads (their work is not summed)";
    return w;
  }
  double gravity_work(solid::SolidStepper<D>& s) const {
    double w = 0;
    if (g.squaredNorm() == 0) return 0;
    // (the bodies at rest, tools, do no work: skipped without a reduction)
    for (Index b = 0; b < bodies; ++b)
      if (body_mass[std::size_t(b)] > 0 && !tool[std::size_t(b)]) w += body_mass[std::size_t(b)] * double(g.dot(s.body_displacement(b)));
    return w;
  }
  /// "" or the gain, at a probe row.
  std::string check(solid::SolidStepper<D>& s, double dt) {
    if (!off.empty()) return "";
    const double e = s.kinetic_energy() + s.strain_energy(), w = gravity_work(s);
    if (!started) {
      started = true;
      e0 = e, w0 = w;
      return "";
    }
    w_max = std::max(w_max, std::abs(w - w0));
    const double ulp_speed = double(std::numeric_limits<Real>::epsilon()) * x_max / dt;
    const double floor = 0.5 * mass * ulp_speed * ulp_speed;
    const double gain = e - e0 - (w - w0), allowed = std::max({w_max, e0, floor});
    if (allowed > 0) ratio_max = std::max(ratio_max, gain / allowed);
    const char* unit = D == 2 ? "J/m" : "J";
    if (gain > allowed && gain > 0)
      return fmt::format("its kinetic + elastic energy grew by {:.3g} {} more than gravity's work ({:.3g} {}) and its start "
                         "({:.3g} {}) can give",
                         gain, unit, w - w0, unit, e0, unit);
    return "";
  }
};

template <int D>
struct DemoRun final : Runnable<D> {
  std::unique_ptr<DemoStepper<D>> s;
  // Neighbour builds before this process (a resumed run's count goes on from its checkpoint's;
  // the resume's own first build counts as one, as the uninterrupted run's next build would).
  std::int64_t builds_before = 0;
  std::map<std::string, std::string> checkpoint_metadata() const override {
    return {{"demo.neighbour_builds", std::to_string(builds_before + s->neighbour_builds())}};
  }
  void step(double dt) override { s->step(dt); }
  ParticleSet<D> host_copy() const override { return s->host_copy(); }
  bool all_finite() override { return s->all_finite(); }
  Index size() const override { return s->size(); }
  std::vector<std::string> probe_columns() const override {
    return {"neighbour_builds", "neighbour_entries", "density_min", "density_mean", "density_max"};
  }
  std::vector<double> probe_values() override {
    const auto st = s->density_stats();
    return {double(builds_before + s->neighbour_builds()), double(s->neighbour_entries()), st.min, st.mean, st.max};
  }
  void record(io::RunJson& info) const override {
    info.set("run.modules_built", std::string("core (particles, neighbours, io); demo kinematics"));
    info.set("performance.phases.neighbours", s->times().neighbours);
    info.set("performance.phases.motion", s->times().motion);
    info.set("performance.phases.gather", s->times().gather);
    info.set("neighbours.builds", s->neighbour_builds());
    info.set("neighbours.entries", s->neighbour_entries());
  }
};

/// The solid's phase timings in run.json (the dry and the wet runs, on one rank or on ranks).
template <int D>
void record_solid_phases(io::RunJson& info, const solid::SolidStepper<D>& s) {
  const auto& t = s.times();
  info.set("performance.phases.neighbours", t.neighbours);
  info.set("performance.phases.stress_pass", t.stress);
  info.set("performance.phases.force_pass", t.forces);
  info.set("performance.phases.integrate", t.integrate);
}

/// probes.csv's columns of a dry solid case (after time and step), on one rank or on ranks.
template <int D>
std::vector<std::string> dry_probe_columns(const SceneProbes<D>& scene, const PointProbes<D>& points) {
  std::vector<std::string> cols{"kinetic_energy", "uncorrected_particles"};
  scene.columns(cols);
  points.columns(cols);
  return cols;
}

/// On ranks: the first non-finite value of the ranks' owned state, the one a one-rank run would
/// name: the lowest global id with a non-finite value in the first field (in the set's order, the
/// same on every rank) that has one anywhere. Collective.
template <int D>
NonFiniteValue ranked_non_finite(const par::Communicator& comm, const ParticleSet<D>& ps) {
  NonFiniteValue here = first_non_finite<D>(ps);
  const std::vector<FieldInfo> infos = ps.fields();
  constexpr double per_field = 1099511627776.0;  // 2^40 ids a field: key = field * 2^40 + id, exact in a double
  double key = std::numeric_limits<double>::infinity();
  if (here) {
    std::size_t k = 0;
    while (k < infos.size() && infos[k].name != here.field) ++k;
    // the lowest global id among this rank's non-finite values of that field (a rare path: the
    // field is read on the host)
    const ParticleSet<D> h = ps.space() == exec::MemorySpace::host ? ParticleSet<D>() : ps.to_host();
    const ParticleSet<D>& hp = ps.space() == exec::MemorySpace::host ? ps : h;
    const auto& raw = hp.raw(here.field);
    const auto gid = hp.template get<Index>(global_id_field);
    const int c = raw.info.components;
    Index best_gid = std::numeric_limits<Index>::max();
    int best_c = 0;
    for (Index i = 0; i < hp.size(); ++i)
      for (int a = 0; a < c; ++a)
        if (!std::isfinite(double(raw.reals.data()[i * c + a])) && gid[i] < best_gid) best_gid = gid[i], best_c = a;
    here.component = best_c;
    key = double(k) * per_field + double(best_gid);
  }
  const double best = comm.min(key);
  if (!std::isfinite(best)) return {};
  const double component = comm.min(key == best ? double(here.component) : std::numeric_limits<double>::infinity());
  NonFiniteValue out;
  const auto k = std::size_t(std::floor(best / per_field));
  out.field = k < infos.size() ? infos[k].name : "?";
  out.particle = Index(best - double(k) * per_field);
  out.component = int(component);
  return out;
}

/// On ranks: the point probes' values (`points.index`: global ids), each read on the rank that
/// owns its particle (`owned_index(gid)`, -1 elsewhere), zeros on the others, summed over the
/// ranks; appended to v. Collective.
template <int D, class OwnedIndex>
void ranked_point_values(const par::Communicator& comm, const PointProbes<D>& points, OwnedIndex&& owned_index,
                         const ParticleSet<D>& ps, std::vector<double>& v) {
  std::vector<double> at_points;
  for (std::size_t p = 0; p < points.names.size(); ++p) {
    const PointProbes<D> one{{points.names[p]}, {points.index[p] >= 0 ? owned_index(points.index[p]) : Index(-1)}, points.water,
                             {{points.fields.names[p]}, {points.fields.fields[p]}}};
    std::vector<std::string> cols;
    one.columns(cols);
    std::vector<double> vals;
    if (one.index[0] >= 0) one.values(ps, vals);
    else vals.assign(cols.size(), 0.0);
    at_points.insert(at_points.end(), vals.begin(), vals.end());
  }
  at_points = comm.sum(at_points);
  v.insert(v.end(), at_points.begin(), at_points.end());
}

template <int D>
struct SolidRun final : Runnable<D> {
  SolidScene<D> sc;       // the case and its time loop (clock, loads, tools' programs, stage)
  SolidCase<D>& c{sc.solid};  // (the run is held by pointer and never moved)
  // [[probes]]: the particle nearest to each point at the start (by X, constant in a solid case,
  // so a resumed run finds the same ones); scene::PointProbes has the columns.
  PointProbes<D> points;
  SceneProbes<D> scene;  // energies, momentum, tools, loads, region means
  EnergyWatchdog<D> energy;
  std::string energy_gain(double dt) override { return energy.check(*c.stepper, dt); }
  std::string energy_watchdog_off() const override { return energy.off; }
  void step(double dt) override { sc.step(Real(dt)); }
  ParticleSet<D> host_copy() const override { return c.stepper->host_copy(); }
  const ParticleSet<D>* state_set() const override { return &c.stepper->particles(); }
  std::vector<exec::MemoryPart> memory_use() const override { return c.stepper->memory_use(); }
  // Kinetic energy is a sum over every velocity: NaN or inf anywhere shows in it.
  bool all_finite() override { return std::isfinite(c.stepper->kinetic_energy()); }
  NonFiniteValue non_finite() override { return first_non_finite<D>(c.stepper->particles()); }
  double speed_max() override { return c.stepper->speed_max(); }
  Index size() const override { return c.stepper->particles().size(); }
  std::vector<std::string> probe_columns() const override { return dry_probe_columns<D>(scene, points); }
  std::vector<double> probe_values() override {
    std::vector<double> v{c.stepper->kinetic_energy(), double(c.stepper->uncorrected_count())};
    scene.values(*c.stepper, v);
    points.values(c.stepper->particles(), v);
    return v;
  }
  void record(io::RunJson& info) const override {
    info.set("run.modules_built", std::string("core; solid (TL") + (c.stepper->has_contact() ? " + UL contact" : "") + ")");
    info.set("run.stable_dt", double(c.stable_dt));
    record_solid_phases<D>(info, *c.stepper);
    info.set("neighbours.tl_entries", c.stepper->tl_entries());
    info.set("neighbours.ul_builds", c.stepper->ul_builds());
    info.set("neighbours.ul_refilters", c.stepper->ul_refilters());
    if (energy.off.empty()) info.set("run.energy_gain_ratio_max", energy.ratio_max);
  }
};

/// A dry solid case on MPI ranks (`mpirun -n N geosph run CASE`; docs/parallel.md "The program on
/// ranks"): scene::RankedSolidScene steps each rank's particles and rebalances them as the mass
/// moves. Every probe value is a sum or a maximum over the ranks (a point probe's particle is read
/// on the rank that owns it, found by its global id), and the output is gathered on rank 0 in one
/// rank's particle order: snapshots, checkpoints and probes.csv read as a one-rank run's, and a
/// checkpoint resumes on any number of ranks.
template <int D>
struct RankedSolidRun final : Runnable<D> {
  std::unique_ptr<RankedSolidScene<D>> ranked;
  Index particles = 0;   // over the ranks
  double reach = 0;      // the halo's width
  PointProbes<D> points;  // index: each probe particle's global id
  SceneProbes<D> scene;
  EnergyWatchdog<D> energy;
  solid::SolidStepper<D>& s() const { return ranked->stepper(); }
  const par::Communicator& comm() const { return ranked->communicator(); }
  std::string energy_gain(double dt) override { return energy.check(s(), dt); }
  std::string energy_watchdog_off() const override { return energy.off; }
  void step(double dt) override { ranked->step(Real(dt)); }
  int rebalance_check_every() const override { return ranked->check_every; }
  ParticleSet<D> host_copy() const override { return ranked->gather_on_root(); }  // collective
  ParticleSet<D> host_fields(const std::vector<std::string>& names) const override { return ranked->gather_on_root(names); }
  std::vector<FieldInfo> field_infos() const override {
    std::vector<FieldInfo> out;
    for (const auto& f : s().particles().fields())
      if (!rank_only_field(f.name)) out.push_back(f);
    return out;
  }
  std::vector<exec::MemoryPart> memory_use() const override { return s().memory_use(); }
  bool all_finite() override { return std::isfinite(s().kinetic_energy()); }
  NonFiniteValue non_finite() override { return ranked_non_finite<D>(comm(), s().particles()); }
  double speed_max() override { return s().speed_max(); }
  Index size() const override { return particles; }
  std::vector<std::string> probe_columns() const override { return dry_probe_columns<D>(scene, points); }
  std::vector<double> probe_values() override {
    std::vector<double> v{s().kinetic_energy(), double(s().uncorrected_count())};
    scene.values(s(), v);
    ranked_point_values<D>(comm(), points, [&](Index gid) { return ranked->owned_index(gid); }, s().particles(), v);
    return v;
  }
  void record(io::RunJson& info) const override {
    info.set("run.modules_built", std::string("core; solid (TL") + (s().has_contact() ? " + UL contact" : "") + "); parallel (MPI ranks)");
    info.set("run.stable_dt", double(ranked->scene().solid.stable_dt));
    info.set("run.ranks", comm().size());
    info.set("run.rebalances", ranked->rebalances());
    info.set("run.halo_reach", reach);
    record_solid_phases<D>(info, s());  // rank 0's
    info.set("neighbours.tl_entries", comm().sum(std::int64_t(s().tl_entries())));
    info.set("neighbours.ul_builds", s().ul_builds());
    info.set("neighbours.ul_refilters", s().ul_refilters());
    if (energy.off.empty()) info.set("run.energy_gain_ratio_max", energy.ratio_max);
  }
};

/// A coupled soil-water case ([water]): the u-w-p pore water on the solid's particles; on one
/// rank (`own`) or, under mpirun, on the ranks (scene::RankedWaterScene; docs/parallel.md "Wet
/// cases on ranks"): then the probe values are the ranks' sums and maxima, a point probe's
/// particle is read on the rank that owns it, and the output is gathered on rank 0 in one rank's
/// particle order, as for RankedSolidRun.
template <int D>
struct WaterRun final : Runnable<D> {
  WaterCase<D> own;
  std::unique_ptr<RankedWaterScene<D>> ranked;
  Index particles = 0;  // on ranks: over the ranks
  double reach = 0;     // on ranks: the halo's width
  WaterCase<D>& c() { return ranked ? ranked->water_case() : own; }
  const WaterCase<D>& c() const { return ranked ? ranked->water_case() : own; }
  solid::SolidStepper<D>& s() const { return *c().solid.stepper; }
  void step(double dt) override {
    if (ranked) ranked->step(Real(dt));
    else own.step(Real(dt));
  }
  ParticleSet<D> host_copy() const override { return ranked ? ranked->gather_on_root() : s().host_copy(); }  // (ranks: collective)
  ParticleSet<D> host_fields(const std::vector<std::string>& names) const override {
    return ranked ? ranked->gather_on_root(names) : s().host_copy();
  }
  const ParticleSet<D>* state_set() const override { return ranked ? nullptr : &s().particles(); }
  int rebalance_check_every() const override { return ranked ? ranked->check_every : 0; }
  std::vector<FieldInfo> field_infos() const override {
    std::vector<FieldInfo> out;
    for (const auto& f : s().particles().fields())
      if (!rank_only_field(f.name)) out.push_back(f);
    return out;
  }
  std::vector<exec::MemoryPart> memory_use() const override {
    auto parts = s().memory_use();
    for (auto& p : c().water->memory_use()) parts.push_back(std::move(p));
    return parts;
  }
  bool all_finite() override { return std::isfinite(s().kinetic_energy()) && std::isfinite(c().last.relative_residual); }
  NonFiniteValue non_finite() override {
    return ranked ? ranked_non_finite<D>(ranked->communicator(), s().particles()) : first_non_finite<D>(s().particles());
  }
  double speed_max() override { return s().speed_max(); }
  Index size() const override { return ranked ? particles : s().particles().size(); }
  SceneProbes<D> scene;  // energies, momentum, tools, loads, region means (with the mean pore pressure)
  PointProbeFields<D> point_fields;
  // [[probes]] at the particles the water case follows (an excavation or a resume changes them;
  // on ranks their global ids).
  PointProbes<D> points() const { return PointProbes<D>{c().probe_names, c().probe_index, true, point_fields}; }
  std::vector<std::string> probe_columns() const override {
    std::vector<std::string> cols{"kinetic_energy", "uncorrected_particles", "ppe_iterations", "ppe_relative_residual",
                                  "ppe_dirichlet_rows", "p_max", "displacement_max"};
    scene.columns(cols);
    points().columns(cols);
    return cols;
  }
  std::vector<std::string> vanished_probe_columns() const override { return points().vanished_columns(); }
  std::vector<double> probe_values() override {
    const auto& last = c().last;  // (the PPE's counts and residual are the ranks' already)
    std::vector<double> v{s().kinetic_energy(), double(s().uncorrected_count()), double(last.iterations), last.relative_residual,
                          double(last.dirichlet)};
    v.push_back(std::max(0.0, s().field_max(fluid::field::pressure)));
    v.push_back(s().displacement_max());
    scene.values(s(), v);
    if (ranked)
      ranked_point_values<D>(ranked->communicator(), points(), [&](Index gid) { return ranked->owned_index(gid); }, s().particles(), v);
    else
      points().values(s().particles(), v);
    return v;
  }
  std::map<std::string, std::string> checkpoint_metadata() const override {
    return {{"water.probe_particles", probe_particles(c())}};  // (on ranks the global ids: the gathered set's indices)
  }
  void record(io::RunJson& info) const override {
    const auto& w = c();
    const bool gpu = w.backend == exec::Backend::cuda;
    info.set("run.modules_built", std::string("core; solid (TL") + (s().has_contact() ? " + UL contact" : "") +
                                      "); fluid (u-w-p, PPE '" + fluid::ppe_backend(w.params.ppe, gpu) + "' via linalg); coupling" +
                                      (ranked ? "; parallel (MPI ranks)" : ""));
    info.set("run.stable_dt", double(w.solid.stable_dt));
    if (ranked) {
      info.set("run.ranks", ranked->communicator().size());
      info.set("run.rebalances", ranked->rebalances());
      info.set("run.halo_reach", reach);
    }
    info.set("water.ppe_solver", fluid::ppe_backend(w.params.ppe, gpu));
    info.set("water.ppe_memory", fluid::ppe_memory(fluid::ppe_backend(w.params.ppe, gpu), gpu));
    info.set("water.geostatic_steps", w.geostatic_steps);
    info.set("water.excavated_particles", w.removed);
    info.set("water.ppe_solves", w.ppe_solves);
    info.set("water.ppe_amg_setups", w.ppe_setups);
    info.set("water.ppe_floating_rows", w.ppe_floating_rows);
    info.set("water.ppe_floating_steps", w.ppe_floating_steps);
    info.set("water.ppe_iterations_mean", w.ppe_solves > 0 ? double(w.ppe_iterations) / double(w.ppe_solves) : 0.0);
    info.set("water.projection", w.params.projection == fluid::Projection::exact ? std::string("exact") : std::string("approximate"));
    info.set("water.projection_choice", w.projection.reason);
    if (w.params.projection == fluid::Projection::exact)
      info.set("water.ppe_outer_iterations_mean",
               w.ppe_solves > 0 ? double(w.ppe_outer_iterations) / double(w.ppe_solves) : 0.0);
    record_solid_phases<D>(info, s());  // (on ranks rank 0's, as the PPE's phases)
    info.set("performance.phases.ppe_assembly", w.ppe_assembly);
    info.set("performance.phases.amg_setup", w.ppe_setup);
    info.set("performance.phases.ppe_solve", w.ppe_solve);
    info.set("performance.phases.geostatic_stage", w.geostatic_seconds);
    info.set("performance.phases.excavation", w.excavation_seconds);
    info.set("neighbours.tl_entries", ranked ? ranked->communicator().sum(std::int64_t(s().tl_entries())) : std::int64_t(s().tl_entries()));
    info.set("neighbours.ul_builds", s().ul_builds());
    info.set("neighbours.ul_refilters", s().ul_refilters());
  }
};

/// What a case's particles will need, told from its shapes before anything is generated or
/// allocated (issue 26: a case too large for the machine is refused with the estimate).
struct MemoryEstimate {
  double particles = 0;  // sum over the bodies of volume / d^D
  double bytes = 0;
  // What the contact (U) list may add during the run: it starts with the pairs that can be
  // contact pairs (across bodies' faces) and takes in every pair in reach of a particle once it
  // detaches (solid ContactCandidate), up to the list of every pair.
  double contact_growth = 0;
  /// The most the run may hold: the set-up's peak or the steps' with a full contact list.
  double peak() const;
};

template <int D>
MemoryEstimate estimate_memory(const CaseSpec& spec, exec::Backend backend) {
  MemoryEstimate e;
  const double d = spec.demo.spacing;
  for (const auto& b : spec.in<D>().bodies) e.particles += shapes::volume<D>(b.shape) / std::pow(d, D);
  // Per particle, as the steppers hold it (their memory_use, `check`'s "memory held by the
  // steppers"; docs/speed-accuracy.md "Bytes per particle"). A list of radius r d has about
  // ball(r) entries of 4 bytes a particle, with the 10% headroom of a new list.
  const double R = sizeof(Real), I = sizeof(Index), V = D * R, M = D * D * R;
  const auto ball = [](double r) { return D == 3 ? 4.18879 * r * r * r : 3.14159 * r * r; };
  const auto list = [&](double r) { return I * (1 + 1.1 * ball(r)); };
  // The neighbours of an interior particle of the lattice the shapes are filled with (8 in 2D
  // and 26 in 3D at 1.99 d, against ball's 12.4 and 33.0).
  const auto lattice_neighbours = [](double r) {
    const int m = int(std::ceil(r));
    double count = -1;  // (not the particle itself)
    for (int a = -m; a <= m; ++a)
      for (int b = -m; b <= m; ++b)
        for (int c = (D == 3 ? -m : 0); c <= (D == 3 ? m : 0); ++c) count += (a * a + b * b + c * c < r * r) ? 1 : 0;
    return count;
  };
  const double rf = spec.demo.radius_factor, skin = spec.demo.skin_factor;
  // The particles: x, X, v; m, V0; body, kinematic, material, fixed.
  double per = 3 * V + 2 * R + 4 * I;
  if (spec.solid.enabled) {
    // F, Be, tau, P, L (Be_zz, tau_zz in 2D), eps_p, damage, corrected, a; the kept T moments,
    // F^{n+1} and P L, joined counts, correction flags; the T list (and its pair weights, 2 reals
    // an entry).
    per += 5 * M + (D == 2 ? 2 * R : 0) + 2 * R + I + V + 3 * M + 2 * I + list(rf);
    if (solid::keeps_pair_weights(spec.solid.pair_weights, backend != exec::Backend::cuda))
      per += 2 * R * lattice_neighbours(rf);  // (arrays of the list's own length)
    // The GPU's pairs-once force pass: each T row's first higher neighbour, its force sums.
    if (backend == exec::Backend::cuda && spec.solid.pairs_once) per += I + V;
    // The GPU's neighbour passes read F_j, X_j, x_j from component-major copies (TLState::F_pair,
    // X_pair, x_pair).
    if (backend == exec::Backend::cuda) per += M + 2 * V;
    // Contact (several bodies, or damage): Bc, tau_c, Lc (Bc_zz); the U list with its cell list
    // (keys, order, sorted x) and the positions at its last build.
    // The list starts with its offsets and the pairs across faces (left out of the estimate: a
    // surface's share); the pairs inside bodies come with detachment (contact_growth).
    if (spec.in<D>().bodies.size() > 1 || spec.solid.any_damage()) {
      // The list's detachment flags (2 I) too; its refilter's second list and rows to walk come
      // with the first detachment (old and new list side by side while it runs).
      per += 3 * M + (D == 2 ? R : 0) + I + 8 + I + 2 * V + 2 * I;
      e.contact_growth = e.particles * 2 * list(rf + skin);
    }
  } else {
    per += list(rf + skin) + 8 + I + 2 * V;  // the kinematic demo's list
  }
  if (spec.water.enabled) {
    // The water's fields (8 scalars, 6 vectors, 5 flags), its U list, its flags; the PPE's wet
    // list, matrix (a column id and a value per entry), assembly arrays and row vectors.
    per += 8 * R + 6 * V + 5 * I + list(rf + skin) + 8 + I + 2 * V + 2 * I + R;
    per += list(rf) + ball(rf) * (8 + R) + 4 * (8 + R) + 5 * I + R;
  }
  e.bytes = e.particles * per;
  return e;
}

/// The memory a run on `backend` can use: what the machine has free (the GPU's too on cuda), at
/// most GEOSPH_MEMORY_LIMIT_MIB when set (a share of a shared machine). 0: unknown.
/// `device_free`: the GPU's free bytes when already asked (>= 0; DeviceContextQuery; infinity: the
/// host's memory alone), else asked here.
double memory_available(exec::Backend backend, double device_free = -1) {
  double avail = double(exec::available_bytes(exec::MemorySpace::host));
  if (backend == exec::Backend::cuda) {
    const double dev = device_free >= 0 ? device_free : double(exec::available_bytes(exec::MemorySpace::device));
    if (dev > 0) avail = avail > 0 ? std::min(avail, dev) : dev;
  }
  if (const char* lim = std::getenv("GEOSPH_MEMORY_LIMIT_MIB"); lim && *lim) {
    const double mib = std::atof(lim);
    if (mib > 0) avail = avail > 0 ? std::min(avail, mib * (1 << 20)) : mib * (1 << 20);
  }
  return avail;
}

/// The set-up's peak against what the steppers then hold: the generated host set stays beside
/// the solid's copy of it, and the list builds have temporaries. Measured (docs/speed-accuracy.md,
/// "The extremes", the dry elastic 3D block): the process's peak resident memory 1.19 times the
/// steppers' bytes at 1e7 particles (`check`), 1.23 at 1e6 (`run`, with its snapshots and
/// checkpoint); 1.74-1.78 before output and check stopped copying the whole set.
constexpr double set_up_peak_factor = 1.3;

double MemoryEstimate::peak() const { return std::max(set_up_peak_factor * bytes, bytes + contact_growth); }

/// Refuses a case whose set-up or steps would exceed the memory available (the estimate times
/// set_up_peak_factor, or with the contact list at every pair in reach), before generating a
/// particle.
template <int D>
void refuse_too_large(const CaseSpec& spec, const RunOptions& opt, exec::Backend backend, double device_free = -1) {
  const auto e = estimate_memory<D>(spec, backend);
  const double avail = memory_available(backend, device_free);
  if (avail > 0 && e.peak() > avail)
    throw Failure(exit_bad_input, fmt::format("{}: the case needs about {:.3g} GiB at its peak ({:.3g} particles at spacing "
                                              "{:g} m, {:.3g} GiB held by the run), more than the {:.3g} GiB available{}; use a "
                                              "larger spacing or a larger machine",
                                              opt.case_file.string(), e.peak() / double(1 << 30), e.particles,
                                              spec.demo.spacing, e.bytes / double(1 << 30),
                                              avail / double(1 << 30),
                                              backend != exec::Backend::cuda ? ""
                                              : std::isinf(device_free)      ? " (host)"
                                                                             : " (host and GPU)"));
}

/// The first key that makes the particle set and differs between two effective case texts
/// (`[particles]`, and per body its name, shape, density, kind/tool and material), as
/// "bodies[k].shape"; "" when they agree or a text cannot be read (an older record).
std::string particle_set_difference(const std::string& was_text, const std::string& now_text) {
  toml::table was, now;
  try {
    was = toml::parse(was_text);
    now = toml::parse(now_text);
  } catch (const std::exception&) {
    return "";
  }
  for (const char* k : {"spacing", "radius_factor", "skin_factor"})
    if (was["particles"][k] != now["particles"][k]) return std::string("particles.") + k;
  const toml::array* wb = was["bodies"].as_array();
  const toml::array* nb = now["bodies"].as_array();
  if (!wb || !nb) return "";
  if (wb->size() != nb->size()) return "number of bodies (" + std::to_string(wb->size()) + ", now " + std::to_string(nb->size()) + ")";
  for (std::size_t b = 0; b < wb->size(); ++b) {
    const toml::table* tw = (*wb)[b].as_table();
    const toml::table* tn = (*nb)[b].as_table();
    if (!tw || !tn) continue;
    for (const char* k : {"name", "shape", "density", "kind", "tool", "material"})
      if ((*tw)[k] != (*tn)[k]) return "bodies[" + std::to_string(b) + "]." + k;
  }
  return "";
}

/// The keys (dotted paths, array items by index) whose values differ between two effective case
/// texts, for run.json of a resumed run ("time.steps", "output.snapshot_every"); empty when a
/// text cannot be read.
std::vector<std::string> config_differences(const std::string& was_text, const std::string& now_text) {
  std::map<std::string, std::string> was, now;
  auto flatten = [](const toml::node& node, const std::string& at, std::map<std::string, std::string>& out,
                    const auto& self) -> void {
    if (const toml::table* t = node.as_table()) {
      for (const auto& [k, v] : *t) self(v, at.empty() ? std::string(k.str()) : at + "." + std::string(k.str()), out, self);
    } else if (const toml::array* a = node.as_array(); a && a->is_array_of_tables()) {
      for (std::size_t i = 0; i < a->size(); ++i) self(*a->get(i), at + "[" + std::to_string(i) + "]", out, self);
    } else {
      std::ostringstream ss;
      node.visit([&](const auto& v) { ss << v; });
      out[at] = ss.str();
    }
  };
  try {
    flatten(toml::parse(was_text), "", was, flatten);
    flatten(toml::parse(now_text), "", now, flatten);
  } catch (const std::exception&) {
    return {"(the checkpoint's case record cannot be read)"};
  }
  std::vector<std::string> keys;
  for (const auto& [k, v] : now)
    if (const auto it = was.find(k); it == was.end() || it->second != v) keys.push_back(k);
  for (const auto& [k, v] : was)
    if (!now.count(k)) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  return keys;
}

/// A 64-bit FNV-1a hash (hex) of a text: the checkpoint's record of its configuration text, so
/// that an edited record is noticed. Not cryptographic (nothing here needs to resist forgery).
std::string text_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

/// A field's layout as the checkpoint record writes it: "real:2", "index:1".
std::string field_layout(const io::OwnedField& f) {
  return std::string(f.type == io::FieldRef::Type::real ? "real:" : "index:") + std::to_string(f.components);
}
std::string field_layout(const io::FieldRef& f) {
  return std::string(f.type == io::FieldRef::Type::real ? "real:" : "index:") + std::to_string(f.components);
}

/// The entries of a checkpoint record's "fields" attribute ("x:real:2,v:real:2,...").
std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= list.size()) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    if (comma > at) out.push_back(list.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

/// A checkpoint checked against its own record (issue 26): the fields it lists are the fields it
/// holds, each of the recorded particle count, and its configuration text hashes to the recorded
/// hash. An older checkpoint without the record passes (the case checks still apply).
void check_checkpoint_record(const io::Checkpoint& c, const std::string& ck) {
  if (const auto it = c.metadata.find("fields"); it != c.metadata.end()) {
    // Entries "name:real:2" / "name:index:1": the name and the layout the writer gave it.
    std::vector<std::string> listed;
    for (const std::string& entry : split_names(it->second)) {
      const std::size_t colon = entry.find(':');
      const std::string name = entry.substr(0, colon);
      listed.push_back(name);
      const io::OwnedField* f = c.find(name);
      if (!f)
        throw Failure(exit_bad_input, fmt::format("{}: the checkpoint records the field '{}' but holds no such dataset "
                                                  "(an edited or cut file)", ck, name));
      if (colon != std::string::npos && entry.substr(colon + 1) != field_layout(*f))
        throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's field '{}' is {} where its record says {} "
                                                  "(an edited file)", ck, name, field_layout(*f), entry.substr(colon + 1)));
    }
    for (const auto& f : c.fields)
      if (std::find(listed.begin(), listed.end(), f.name) == listed.end())
        throw Failure(exit_bad_input, fmt::format("{}: the checkpoint holds a field '{}' its record does not list "
                                                  "(an edited file)", ck, f.name));
  }
  if (const auto it = c.metadata.find("particles"); it != c.metadata.end()) {
    char* end = nullptr;
    const long long n = std::strtoll(it->second.c_str(), &end, 10);
    if (end == it->second.c_str() || *end != '\0' || n < 0)
      throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's particle count '{}' is not a count (an edited file)",
                                                ck, it->second));
    for (const auto& f : c.fields)
      if (f.n != n)
        throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's field '{}' has {} particles, its record {}", ck,
                                                  f.name, f.n, n));
  }
  if (const auto it = c.metadata.find("config_hash"); it != c.metadata.end()) {
    const auto cfg = c.metadata.find("config");
    if (cfg == c.metadata.end() || text_hash(cfg->second) != it->second)
      throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's configuration record does not match its hash "
                                                "(an edited file)", ck));
  }
}

/// A checkpoint field of the wrong type or shape for the case, found while the case was built.
std::string misfit_message(const RunOptions& opt, const FieldLayoutError& e) {
  return opt.resume->string() + ": the checkpoint's fields do not fit this case (" + e.what() +
         "): written by another case or build, or edited";
}

/// A run resumed in place: --resume names the checkpoint in the output directory itself, so the
/// run continues that directory's snapshot series and probe file instead of starting new ones.
bool resumes_in_place(const RunOptions& opt) {
  if (!opt.resume) return false;
  std::error_code ec;
  const std::filesystem::path from = opt.resume->has_parent_path() ? opt.resume->parent_path() : ".";
  return std::filesystem::equivalent(from, opt.out_dir, ec) && !ec;
}

template <int D>
ParticleSet<D> initial_particles(const CaseSpec& spec, const RunOptions& opt, double& time, std::int64_t& step,
                                 std::map<std::string, std::string>& metadata, std::vector<std::string>& field_names) {
  time = 0;
  step = 0;
  metadata.clear();
  field_names.clear();
  if (!opt.resume) {
    try {
      return generate_particles<D>(spec);
    } catch (const std::invalid_argument& e) {
      throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
    }
  }
  // Only a sealed checkpoint is handed to HDF5, which does not defend itself against a damaged
  // file: an unsealed one (written before the seal) cannot be checked, so it is not resumed.
  if (std::filesystem::exists(*opt.resume) && !io::is_sealed_checkpoint(*opt.resume))
    throw Failure(exit_bad_input, opt.resume->string() + ": not a sealed geosph checkpoint (one written before "
                                  "checkpoints were sealed, or another file): its integrity cannot be checked, so "
                                  "it is not resumed (docs/output-format.md, \"The seal\")");
  io::Checkpoint c;
  try {
    c = io::read_checkpoint(*opt.resume);
  } catch (const std::exception& e) {
    throw Failure(exit_io_error, e.what());
  }
  if (!c.conversion_note.empty() && par::Communicator::world().rank() == 0)  // (every rank reads it; one says so)
    fmt::print(stderr, "geosph: note: {}\n", c.conversion_note);
  check_checkpoint_record(c, opt.resume->string());
  // A checkpoint belongs to one case: its name, dimension and particle spacing (the spacing makes
  // the particle set; steps, output and solver keys may change on a resume).
  const std::string ck = opt.resume->string();
  if (c.dimension != D)
    throw Failure(exit_bad_input, fmt::format("{}: the checkpoint is {}D, the case {}D", ck, c.dimension, D));
  if (const auto it = c.metadata.find("case"); it != c.metadata.end() && it->second != spec.name)
    throw Failure(exit_bad_input, fmt::format("{}: the checkpoint belongs to case '{}', not '{}' (case.name)", ck, it->second, spec.name));
  if (const auto it = c.metadata.find("config"); it != c.metadata.end()) {
    double spacing = 0;
    try {
      const auto was = config::Document::parse(it->second, ck + " (its case)");
      spacing = was.root().table("particles").get<double>("spacing");
    } catch (const std::exception&) {
      spacing = 0;  // an older or foreign record: nothing to compare
    }
    if (spacing > 0 && spacing != spec.demo.spacing)
      throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's particles.spacing is {:g}, the case's {:g}: a resume "
                                                "cannot change the particle set", ck, spacing, spec.demo.spacing));
    const std::string differs = particle_set_difference(it->second, opt.effective_config);
    if (!differs.empty())
      throw Failure(exit_bad_input, fmt::format("{}: the checkpoint's {} differs from the case's: a resume cannot change the "
                                                "particle set (bodies, shapes, densities, kinds, materials by body, the "
                                                "lattice); steps, output, loads and solver keys may change",
                                                ck, differs));
  }
  if (const auto it = c.metadata.find("bodies"); it != c.metadata.end() && it->second != std::to_string(body_names<D>(spec).size()))
    throw Failure(exit_bad_input, fmt::format("{}: the checkpoint has {} bodies, the case {}", ck, it->second,
                                              body_names<D>(spec).size()));
  time = c.time;
  step = c.step;
  metadata = c.metadata;
  for (const auto& f : c.fields) field_names.push_back(f.name);
  ParticleSet<D> ps;
  try {
    ps = particles_from_checkpoint<D>(c, opt.resume->string());
  } catch (const std::invalid_argument& e) {
    throw Failure(exit_bad_input, e.what());
  }
  // A state with a non-finite value is no point to go on from (a run writes none: a stopped run
  // keeps its last good checkpoint): bad input, named, before anything is built or written (a NaN
  // position reached the neighbour search and stopped the set-up unnamed, exit 1).
  if (const NonFiniteValue bad = first_non_finite<D>(ps))
    throw Failure(exit_bad_input, fmt::format("{}: non-finite value in field '{}' (component {}) of particle {}: a checkpoint "
                                              "of a state that went bad, or a damaged one; resume from an earlier one",
                                              ck, bad.field, bad.component, bad.particle));
  return ps;
}

/// The step of a solid or coupled run: the stable bound when the case gives no dt; the case's dt
/// when it is within the bound or forced; otherwise a bad-input failure (method.md §7).
double checked_dt(const CaseSpec& spec, const RunOptions& opt, double bound) {
  try {
    return run_dt(spec, bound);
  } catch (const std::invalid_argument& e) {
    throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
  }
}

void check_backend(exec::Backend b) {
  if (b != exec::Backend::cuda) return;
#if !defined(GEOSPH_HAVE_CUDA)
  throw Failure(exit_no_device, "--device cuda: this geosph was built without CUDA (use the 'cuda' preset)");
#else
  if (!exec::cuda_available()) throw Failure(exit_no_device, "--device cuda: no CUDA device is visible");
#endif
}

/// The device's check and its free memory, asked in a thread (one GPU process, `--device cuda`):
/// the first CUDA calls create the device context, 0.23-0.32 s of the set-up on the H200
/// (docs/performance.md, issue 20's whole-run row), which then passes while the host generates the
/// particles. The case is first held to the host's memory alone (before a particle is made, as
/// always), then, once the particles are made and before anything is placed on the GPU, to the
/// GPU's too: nothing is written before either refusal.
class DeviceContextQuery {
 public:
  explicit DeviceContextQuery(bool ask) : asked_(ask) {
    if (ask)
      free_ = std::async(std::launch::async, [] {
        check_backend(exec::Backend::cuda);
        return double(exec::available_bytes(exec::MemorySpace::device));
      });
  }
  bool asked() const { return asked_; }
  /// The GPU's free bytes (waits for the thread; its Failure, no device, is thrown here).
  double free_bytes() { return free_.get(); }

 private:
  bool asked_;
  std::future<double> free_;
};

/// An earlier run in the output directory is refused before anything else happens.
void refuse_earlier_run(const RunOptions& opt) {
  if (resumes_in_place(opt)) return;  // the continuation of that run (issue 26)
  if (std::filesystem::exists(opt.out_dir / "run.json") && !opt.overwrite)
    throw Failure(exit_io_error, "output directory '" + opt.out_dir.string() +
                                     "' holds an earlier run (run.json); pass --overwrite or another --out");
}

/// probes.csv names each column once: a tool, a load, a point probe and a region probe that share
/// a name (or a probe field named like a fixed column) would write two columns of one name.
template <int D>
void check_probe_columns(const RunOptions& opt, const Runnable<D>& r) {
  std::vector<std::string> cols = r.probe_columns();
  cols.push_back("time");
  cols.push_back("step");
  std::sort(cols.begin(), cols.end());
  for (std::size_t k = 1; k < cols.size(); ++k)
    if (cols[k] == cols[k - 1])
      throw Failure(exit_bad_input, opt.case_file.string() + ": probes.csv would have two columns '" + cols[k] +
                                        "': give the tools, [[loads]], [[probes]] and [[region_probes]] distinct names "
                                        "(and a probe's `fields` none of its fixed columns)");
}

/// The output directory is made only once the case has passed every validation (issue 26: a
/// rejected run leaves no directory behind).
void create_out_dir(const RunOptions& opt) {
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw Failure(exit_io_error, "cannot create output directory '" + opt.out_dir.string() + "': " + ec.message());
}

// The snapshot fields (position first), checked against the particles the run has: an unknown
// name is bad input. Called before anything expensive runs (for a water case before the
// geostatic stage), so a typo costs nothing.
template <int D>
std::vector<std::string> output_fields(const CaseSpec& spec, const RunOptions& opt, const Runnable<D>& r) {
  const std::vector<FieldInfo> infos = r.field_infos();
  auto has = [&](const std::string& n) {
    return std::any_of(infos.begin(), infos.end(), [&](const FieldInfo& i) { return i.name == n; });
  };
  std::vector<std::string> fields{field::position};
  for (const auto& f : spec.output.fields) {
    if (!has(f)) {
      std::string known;
      for (const auto& i : infos) known += (known.empty() ? "" : ", ") + i.name;
      throw Failure(exit_bad_input, opt.case_file.string() + ": output.fields: no particle field '" + f +
                                        "' in this case (fields: " + known + ")");
    }
    if (f != field::position) fields.push_back(f);
  }
  return fields;
}

/// Each point probe's `fields`, each a field of the run's particles (as output.fields).
template <int D>
PointProbeFields<D> point_probe_fields(const CaseSpec& spec, const RunOptions& opt, const ParticleSet<D>& ps) {
  const auto& probes = spec.in<D>().probes;
  PointProbeFields<D> out;
  const auto all = ps.fields();
  for (const auto& p : probes) {
    std::vector<FieldInfo> chosen;
    for (const auto& name : p.fields) {
      const FieldInfo* found = nullptr;
      for (const auto& f : all)
        if (f.name == name) found = &f;
      if (!found) {
        std::string known;
        for (const auto& f : all) known += (known.empty() ? "" : ", ") + f.name;
        throw Failure(exit_bad_input, opt.case_file.string() + ": probes '" + p.name + "'.fields: no particle field '" + name +
                                          "' in this case (fields: " + known + ")");
      }
      chosen.push_back(*found);
    }
    out.names.push_back(p.name);
    out.fields.push_back(chosen);
  }
  return out;
}

/// The scene-wide probes of a case with a solid: its tools, loads and region probes.
template <int D>
SceneProbes<D> scene_probes(const CaseSpec& spec, const SolidCase<D>& c) {
  SceneProbes<D> out;
  out.tools = c.tools;
  out.load_names = c.load_names;
  const auto& regions = spec.in<D>().region_probes;
  for (const auto& p : regions) out.region_names.push_back(p.name);
  return out;
}

/// [[probes]] of a solid case: the particle nearest to each point by X (constant in a solid
/// case, so a resumed run finds the same ones).
template <int D, class Run>
void set_solid_probes(const CaseSpec& spec, const RunOptions& opt, const ParticleSet<D>& host, Run& r, SolidCase<D>& c) {
  const auto& probes = spec.in<D>().probes;
  const auto X = host.template get<Vec<D>>(field::ref_position);
  for (const auto& p : probes) {
    Index best = -1;
    Real d2 = std::numeric_limits<Real>::max();
    for (Index i = 0; i < host.size(); ++i) {
      const Real dd = (X[i] - p.point).squaredNorm();
      if (dd < d2) d2 = dd, best = i;
    }
    if (best < 0) throw Failure(exit_bad_input, opt.case_file.string() + ": probe '" + p.name + "' finds no particle");
    r.points.names.push_back(p.name);
    r.points.index.push_back(best);
  }
  r.points.fields = point_probe_fields<D>(spec, opt, c.stepper->particles());
  r.scene = scene_probes<D>(spec, c);
}

/// `check`'s cost estimate (issue 23): particle-steps, and the wall time the run's steps would take
/// on this machine's cores, from opt.sample_steps steps timed on the set-up `check` built (OpenMP,
/// as `run --device cpu`), after one untimed step (it builds the neighbour lists, and a water
/// case's first PPE has no warm start and sets up its AMG). Output and another backend are not in
/// it; a stage's iterations are counted as steps (they cost about the same).
template <int D>
void report_cost(const CaseSpec& spec, const RunOptions& opt, Runnable<D>& r, double dt, std::int64_t stage_steps) {
  const double n = double(r.size()), steps = double(spec.time.steps), stage = double(stage_steps);
  fmt::print("cost: {:.3g} particle-steps ({:g} particles x {:g} steps{})\n", n * (steps + stage), n, steps,
             stage > 0 ? fmt::format(" + {:g} stage and relaxation iterations", stage) : std::string());
  const int k = int(std::min<double>(opt.sample_steps, steps + stage - 1));
  if (k <= 0) return;
  // A failure in the sample (a PPE that does not converge from a state no stage has prepared, a
  // forced dt that blows up) is no verdict on the case: `run` does the stage first. No estimate.
  double per = 0;
  try {
    r.step(dt);  // warm-up
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < k; ++s) r.step(dt);
    per = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / k;
  } catch (const std::exception& e) {
    fmt::print("  the sample steps stopped ({}): no estimate\n", e.what());
    return;
  }
  if (!r.all_finite()) {
    fmt::print("  {} sample steps here went non-finite: no estimate (the run would stop with a message)\n", k);
    return;
  }
  fmt::print("  {} sample steps here after a warm-up step (OpenMP, {} threads): {:.3g} ms a step, {:.3g} Mip/s: about "
             "{:.3g} s for the run's steps on these cores (output not included)\n",
             k, omp_get_max_threads(), 1e3 * per, n / per / 1e6, per * (steps + stage));
}

/// `check`'s bytes per particle (issue 23, docs/speed-accuracy.md "Bytes per particle"): what the
/// steppers hold by the physics it serves, after the set-up and the sample steps (the lists are
/// built then), against all that geosph's arrays hold (exec::allocated_bytes: the difference is
/// the generated host set `check` keeps, cell lists and scratch), and the estimate the case was
/// admitted with.
template <int D>
void report_memory(const Runnable<D>& r, double estimate_bytes) {
  const double n = double(std::max<Index>(1, r.size()));
  const auto parts = r.memory_use();
  if (parts.empty()) return;
  std::vector<std::pair<std::string, double>> by;  // in the order met
  double sum = 0;
  for (const auto& p : parts) {
    auto it = std::find_if(by.begin(), by.end(), [&](const auto& b) { return b.first == p.physics; });
    if (it == by.end()) it = by.insert(by.end(), {p.physics, 0.0});
    it->second += double(p.bytes);
    sum += double(p.bytes);
  }
  const double live = double(exec::allocated_bytes(exec::MemorySpace::host).live + exec::allocated_bytes(exec::MemorySpace::device).live);
  const double peak = double(exec::allocated_bytes(exec::MemorySpace::host).peak + exec::allocated_bytes(exec::MemorySpace::device).peak);
  std::string list;
  for (const auto& [k, b] : by) list += fmt::format("{}{} {:.0f}", list.empty() ? "" : ", ", k, b / n);
  fmt::print("memory held by the steppers: {:.1f} MiB, {:.0f} bytes a particle: {}\n", sum / (1 << 20), sum / n, list);
  fmt::print("  all of geosph's arrays: {:.1f} MiB, {:.0f} bytes a particle (the rest: the generated host set, cell "
             "lists, scratch), at most {:.1f} MiB during the set-up; the estimate: {:.0f} bytes a particle{}\n",
             live / (1 << 20), live / n, peak / (1 << 20), estimate_bytes / n,
             std::any_of(parts.begin(), parts.end(), [](const auto& p) { return p.physics == "PPE"; })
                 ? "; PETSc's or hypre's copy of the PPE matrix and the AMG hierarchy are not counted"
                 : "");
}

/// A [[probes]] table that would do nothing is an error, never silently accepted (issue 22).
template <int D>
void refuse_demo_probes(const CaseSpec& spec, const RunOptions& opt) {
  if (!spec.in<D>().probes.empty())
    throw Failure(exit_bad_input, opt.case_file.string() + ": [[probes]] need a solid or water case; this kinematic "
                                                           "demo case has no stress or displacement to probe");
}

/// How many float ulps of the largest coordinate the fastest given speed (a body's initial or a
/// tool's prescribed velocity) moves a particle in one step. Float positions of size x are
/// 2^-23 x apart (one ulp): near one ulp a step's motion is mostly rounded away. Measured (docs/performance.md,
/// "What float costs"): the 2D CI Brazilian ring at 0.94 ulps a step, B1 +29% in float; the 2D CI
/// triaxial at 32, C1-C3 unchanged. The warning sits between, at 10. Infinite where no speed is
/// given (a body at rest under gravity: its speed is not known before the run).
template <int D>
double float_ulps_per_step(const CaseSpec& spec, const ParticleSet<D>& host, double dt) {
  double v = 0;
  for (const auto& e : spec.body_extra) {
    double v2 = 0;
    for (double c : e.velocity) v2 += c * c;
    v = std::max(v, std::sqrt(v2));
  }
  const auto x = host.template get<Vec<D>>(field::position);
  double x_max = 0;
  for (Index i = 0; i < host.size(); ++i) x_max = std::max(x_max, double(x[i].cwiseAbs().maxCoeff()));
  if (!(v > 0) || !(x_max > 0)) return INFINITY;
  return v * dt / (double(std::numeric_limits<float>::epsilon()) * x_max);
}
constexpr double float_ulps_per_step_min = 10;

/// `check`: each surface load's resultant at 1 Pa on the initial configuration, the area vector
/// its region loads (p times it is the load; a region that misses part of the face shows here).
template <int D>
void report_load_areas(SolidCase<D>& c) {
  auto& s = *c.stepper;
  const Index n = s.surface_loads();
  if (n == 0) return;
  // (the load index of every particle only: a full host copy would double the set's memory)
  ParticleSet<D> h(exec::MemorySpace::host, s.particles().size());
  if (s.particles().has(solid::field::surface_load)) {
    h.template add<Index>(solid::field::surface_load);
    exec::deep_copy(h.raw(solid::field::surface_load).indices, s.particles().raw(solid::field::surface_load).indices);
  }
  for (Index k = 0; k < n; ++k) {
    for (Index j = 0; j < n; ++j) s.set_surface_pressure(j, j == k ? Real(1) : Real(0));
    s.compute_acceleration(0);
    const Vec<D> a = s.surface_load_force(k);
    Index count = 0;
    if (h.has(solid::field::surface_load)) {
      const auto l = h.template get<Index>(solid::field::surface_load);
      for (Index i = 0; i < h.size(); ++i) count += l[i] == k ? 1 : 0;
    }
    fmt::print("load '{}': {} particles; resultant at 1 Pa: ({:.4g}{}{}) {} (its loaded face; times p(t) it is the load)\n",
               c.load_names[std::size_t(k)], count, double(a[0]), D > 1 ? fmt::format(", {:.4g}", double(a[1])) : "",
               D > 2 ? fmt::format(", {:.4g}", double(a[D - 1])) : "", D == 2 ? "m (per m out of plane)" : "m^2");
  }
}

/// What a wet case cannot do on MPI ranks, refused before anything is built (exit code 2, naming
/// the key; the same on every rank): a PPE solver of one process.
template <int D>
void refuse_water_on_ranks(const CaseSpec& spec, const RunOptions& opt) {
  const auto& w = spec.water;
  const std::string where = opt.case_file.string() + ": on MPI ranks ";
  fluid::PpeOptions ppe;
  ppe.solver = w.ppe_solver;
  std::string solver;
  try {
    solver = fluid::ppe_backend(ppe, false);
  } catch (const std::invalid_argument& e) {
    throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
  }
  if (solver != "petsc" && solver != "hypre")
    throw Failure(exit_bad_input, where + "water.ppe.solver = \"" + solver + "\" (one process's solver): \"petsc\" or \"hypre\" run on ranks");
}

template <int D>
int run_dim(const CaseSpec& spec, const RunOptions& opt) {
  const auto t_start = clock_type::now();
  // Under mpirun with MPI initialised (main), the ranks of one run: a dry solid case steps on them
  // (RankedSolidRun); rank 0 alone writes the output, every rank agrees on every stop.
  const par::Communicator comm = par::Communicator::world();
  const bool ranks = comm.size() > 1, root = comm.rank() == 0;
  if (ranks) agreed(comm, false, [&] {
    const std::string where = opt.case_file.string() + ": started as " + std::to_string(comm.size()) + " MPI ranks: ";
    // A dry case's solid steps on a GPU a rank (the node's ranks take its GPUs in turn; several
    // ranks may share one); the pore water's ranked path is host memory's still (issue 25).
    if (opt.backend == exec::Backend::cuda && spec.water.enabled)
      throw Failure(exit_bad_input, where + "--device cuda on ranks runs dry cases only: the pore water on GPU ranks is not "
                                            "built yet (issue 25); run a wet case on the ranks' cores (--device cpu) or on one rank");
    if (!spec.solid.enabled) throw Failure(exit_bad_input, where + "the kinematic demo (no [solid]) runs on one rank");
  });
  // One GPU a rank: the node's ranks take its GPUs in turn (before any other CUDA call).
  const int node_rank = ranks ? comm.node_rank() : 0;
  if (ranks && opt.backend == exec::Backend::cuda) exec::select_cuda_device(node_rank);
#if defined(GEOSPH_HAVE_CUDA)
  constexpr bool cuda_build = true;
#else
  constexpr bool cuda_build = false;  // (check_backend refuses --device cuda, below)
#endif
  DeviceContextQuery device_query(cuda_build && !ranks && opt.backend == exec::Backend::cuda);
  if (!device_query.asked()) check_backend(opt.backend);
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  agreed(comm, false, [&] { refuse_earlier_run(opt); });
  // With the device asked in its thread, the host's memory now and the GPU's after the particles.
  if (!opt.resume)
    agreed(comm, false, [&] {
      refuse_too_large<D>(spec, opt, opt.backend, device_query.asked() ? std::numeric_limits<double>::infinity() : -1.0);
    });
  // The set-up's parts (run.json performance.setup_phases; issue 20's set-up target): the checks
  // above (on ranks under cuda they create the device context; on one GPU process it is made in
  // DeviceContextQuery's thread, and what is left of it after the particles is
  // device_context_wait), the particles
  // (generated and placed, or read from a checkpoint), the scene's build (upload, neighbour
  // lists, the first stress pass; the water and its geostatic stage where there is water).
  const double setup_checks = since(t_start);
  double setup_particles = 0;

  double time = 0;
  std::int64_t step = 0;
  std::map<std::string, std::string> resumed_metadata;
  std::vector<std::string> resumed_fields;
  ParticleSet<D> host0;
  {
    const auto t0 = clock_type::now();
    agreed(comm, false, [&] { host0 = initial_particles<D>(spec, opt, time, step, resumed_metadata, resumed_fields); });
    setup_particles = since(t0);
  }
  double setup_device_wait = 0;
  if (device_query.asked()) {
    const auto t0 = clock_type::now();
    const double device_free = device_query.free_bytes();
    if (!opt.resume) refuse_too_large<D>(spec, opt, opt.backend, device_free);
    setup_device_wait = since(t0);
  }
  const auto t_build = clock_type::now();
  std::unique_ptr<Runnable<D>> stepper;
  double dt = spec.time.dt;
  double geostatic_wall = 0, stage_wall = 0;
  // On ranks: the halo (the kernel's support and 3 spacings for the motion between rebalances: the
  // scenes rebalance when the particles have used half of that margin, so contact and the water's
  // neighbour lists stay inside it), the global ids, and this rank's share of the set, checked as
  // the builder checks the whole set on one rank.
  const double reach = CubicSpline<D>::from_spacing(Real(spec.demo.spacing), Real(spec.demo.radius_factor)).radius() + 3 * spec.demo.spacing;
  auto checked_share = [&] {
    add_global_ids<D>(host0);
    // What the builder checks on the whole set, checked on the whole set (every rank holds it:
    // the same verdict and the one-rank particle numbers), then the whole-set counts over the
    // shares (RankedSolidScene::check_share: collective, every rank throws alike).
    agreed(comm, false, [&] {
      try {
        if (opt.resume) check_checkpoint_particles<D>(spec, host0);
      } catch (const std::invalid_argument& e) {
        throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
      }
    });
    ParticleSet<D> share = par::strided_share(comm, host0);
    agreed(comm, false, [&] {
      try {
        RankedSolidScene<D>::check_share(comm, spec, share);
      } catch (const std::invalid_argument& e) {
        throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
      }
    });
    return share;
  };
  if (spec.water.enabled) {
    agreed(comm, false, [&] {
      if (opt.resume && !host0.has(fluid::field::porosity0))
        throw Failure(exit_bad_input, opt.resume->string() + ": the checkpoint has no pore-water fields (porosity0), the case has [water]");
      if (ranks) refuse_water_on_ranks<D>(spec, opt);
    });
    auto r = std::make_unique<WaterRun<D>>();
    // The build (on ranks collective: a fault met on one rank alone ends every rank, run_case).
    try {
      if (ranks) {
        if (!host0.has(fluid::field::porosity0)) prepare_water_host<D>(spec, host0);
        r->particles = host0.size();
        r->reach = reach;
        ParticleSet<D> share = checked_share();
        r->ranked = std::make_unique<RankedWaterScene<D>>(comm, spec, share, Real(reach), opt.backend);
      } else {
        r->own = make_water_case<D>(spec, host0, opt.backend);
      }
    } catch (const CollectiveRefusal& e) {  // (on ranks every rank refuses alike: said once)
      throw everyones_failure(comm, exit_bad_input, opt.case_file.string() + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
    } catch (const FieldLayoutError& e) {
      if (!opt.resume) throw;
      throw Failure(exit_bad_input, misfit_message(opt, e));
    }
    // (each of these the same on every rank: from the spec, the set's fields and the checkpoint)
    agreed(comm, false, [&] {
      try {
        r->scene = scene_probes<D>(spec, r->c().solid);
        r->scene.region_fields = {{"p", fluid::field::pressure}};
        r->point_fields = point_probe_fields<D>(spec, opt, r->s().particles());
        check_probe_columns<D>(opt, *r);
        if (opt.resume) {
          const auto it = resumed_metadata.find("water.probe_particles");
          if (it == resumed_metadata.end())
            throw std::invalid_argument("the checkpoint " + opt.resume->string() + " has no 'water.probe_particles' attribute");
          set_probe_particles<D>(r->c(), it->second, ranks ? r->particles : Index(-1));
        }
      } catch (const std::invalid_argument& e) {
        throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
      }
      dt = checked_dt(spec, opt, double(r->c().solid.stable_dt));  // (on ranks the bound over the ranks)
      output_fields<D>(spec, opt, *r);
    });
    // A resumed run continues the recharge clock; its stage and excavation are in the checkpoint.
    if (opt.resume) r->c().coupled->set_clock(time, step);
    // Geostatic stage (no simulated time) and excavation, before the first output.
    const auto t_geo = clock_type::now();
    if (!opt.resume) try {
      Index removed = 0;
      if (ranks) {
        r->ranked->run_geostatic_stage(Real(dt));  // (the stage, the excavation, then the initial velocities)
        removed = r->ranked->water_case().removed;
        r->particles = r->ranked->particles();
      } else {
        removed = geostatic_and_excavate<D>(spec, r->own, Real(dt));
        // The stage ends at rest; the run starts from the case's initial velocities (a case with
        // an excavation has none: case_file.cpp refuses them, the particles are renumbered).
        if (spec.water.geostatic_iterations > 0 && removed == 0) restore_initial_velocities<D>(host0, r->s());
      }
      if (!opt.quiet && root)
        fmt::print(stderr, "geosph: geostatic stage {} iterations in {:.1f} s; {} particles excavated\n",
                   spec.water.geostatic_iterations, since(t_geo), removed);
    } catch (const CollectiveError& e) {  // (decided over the ranks: a halo outrun, a PPE solve failed)
      throw everyones_failure(comm, exit_run_failed, std::string("geostatic stage / excavation: ") + e.what());
    } catch (const std::runtime_error& e) {
      throw Failure(exit_run_failed, std::string("geostatic stage / excavation: ") + e.what());
    }
    geostatic_wall = since(t_geo);
    stepper = std::move(r);
  } else if (ranks) {
    auto r = std::make_unique<RankedSolidRun<D>>();
    r->particles = host0.size();
    r->reach = reach;
    ParticleSet<D> share = checked_share();
    // The build (collective): a fault met here on one rank alone ends every rank (run_case).
    try {
      r->ranked = std::make_unique<RankedSolidScene<D>>(comm, spec, share, Real(r->reach), opt.backend);
      if (opt.resume) r->ranked->scene().loop->set_clock(time, step);
    } catch (const CollectiveRefusal& e) {
      throw everyones_failure(comm, exit_bad_input, opt.case_file.string() + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
    } catch (const FieldLayoutError& e) {
      if (!opt.resume) throw;
      throw Failure(exit_bad_input, misfit_message(opt, e));
    }
    share = ParticleSet<D>();
    // (each of these the same on every rank: checked from the whole set and the spec)
    const double bound = double(r->ranked->scene().solid.stable_dt);
    agreed(comm, false, [&] {
      set_solid_probes<D>(spec, opt, host0, *r, r->ranked->scene().solid);
      check_probe_columns<D>(opt, *r);
      r->energy = EnergyWatchdog<D>::from(spec, host0);
      dt = checked_dt(spec, opt, bound);
      output_fields<D>(spec, opt, *r);
    });
    if (!opt.resume && spec.solid.stage_iterations > 0) {
      const auto t_stage = clock_type::now();
      try {
        r->ranked->run_self_weight_stage(Real(dt));
      } catch (const CollectiveError& e) {
        throw everyones_failure(comm, exit_run_failed, e.what());
      } catch (const std::runtime_error& e) {
        throw Failure(exit_run_failed, e.what());
      }
      stage_wall = since(t_stage);
      if (!opt.quiet && root)
        fmt::print(stderr, "geosph: self-weight stage {} iterations in {:.1f} s\n", spec.solid.stage_iterations, stage_wall);
    }
    stepper = std::move(r);
  } else if (spec.solid.enabled) {
    auto r = std::make_unique<SolidRun<D>>();
    try {
      r->sc = make_solid_scene<D>(spec, host0, opt.backend);
      if (opt.resume) r->sc.loop->set_clock(time, step);
    } catch (const std::invalid_argument& e) {
      throw Failure(exit_bad_input, opt.case_file.string() + ": " + e.what());
    } catch (const FieldLayoutError& e) {
      if (!opt.resume) throw;
      throw Failure(exit_bad_input, misfit_message(opt, e));
    }
    set_solid_probes<D>(spec, opt, host0, *r, r->c);
    check_probe_columns<D>(opt, *r);
    r->energy = EnergyWatchdog<D>::from(spec, host0);
    const double bound = double(r->c.stable_dt);
    dt = checked_dt(spec, opt, bound);
    output_fields<D>(spec, opt, *r);
    // The self-weight stage (solid.stage_iterations): no simulated time; tools at rest, loads at
    // their t = 0 pressure (CoupledStepper::geostatic). A resumed run has it in its checkpoint.
    if (!opt.resume && spec.solid.stage_iterations > 0) {
      const auto t_stage = clock_type::now();
      try {
        run_self_weight_stage<D>(spec, r->sc, host0, Real(dt));  // then the case's initial velocities
      } catch (const std::runtime_error& e) {
        throw Failure(exit_run_failed, e.what());
      }
      stage_wall = since(t_stage);
      if (!opt.quiet) fmt::print(stderr, "geosph: self-weight stage {} iterations in {:.1f} s\n", spec.solid.stage_iterations, stage_wall);
    }
    stepper = std::move(r);
  } else {
    refuse_demo_probes<D>(spec, opt);
    auto r = std::make_unique<DemoRun<D>>();
    try {
      r->s = with_backend(opt.backend, [&](auto space) { return make_demo_stepper<D, decltype(space)>(host0, spec.demo); });
    } catch (const FieldLayoutError& e) {
      if (!opt.resume) throw;
      throw Failure(exit_bad_input, misfit_message(opt, e));
    }
    if (const auto it = resumed_metadata.find("demo.neighbour_builds"); it != resumed_metadata.end())
      r->builds_before = std::max(0LL, std::strtoll(it->second.c_str(), nullptr, 10));
    stepper = std::move(r);
  }
  const Index n = stepper->size();
  if (std::string(build_info::precision) == "float" && spec.solid.enabled && root) {
    const double ulps = float_ulps_per_step<D>(spec, host0, dt);
    if (ulps < float_ulps_per_step_min)
      fmt::print(stderr, "geosph: warning: the fastest given speed moves {:.3g} float ulps of the largest coordinate per "
                         "step: this float build rounds most of that motion away (docs/performance.md, \"What float "
                         "costs\"); use the double build\n", ulps);
  }
  // The steppers hold their own copies: the generated (or read) set is not needed past here, and
  // held through the run it was the set-up's whole set beside the steppers' (on ranks the whole
  // case on every rank).
  host0 = ParticleSet<D>();

  const std::vector<std::string> fields = output_fields<D>(spec, opt, *stepper);
  // A resumed run has every field the case's run keeps: one the checkpoint lacks would start
  // from its default (zero stress, no damage, ...) without a word (issue 26).
  std::vector<std::string> resumed_overrides;
  if (opt.resume) {
    for (const auto& f : stepper->field_infos())
      if (!rank_only_field(f.name) && std::find(resumed_fields.begin(), resumed_fields.end(), f.name) == resumed_fields.end())
        throw Failure(exit_bad_input, fmt::format("{}: the checkpoint has no field '{}', which this case's run keeps "
                                                  "(written by another case or build, or cut)", opt.resume->string(), f.name));
    if (const auto it = resumed_metadata.find("config"); it != resumed_metadata.end())
      resumed_overrides = config_differences(it->second, opt.effective_config);
  }

  // Resumed in place, the run continues its directory's probe file and snapshot series (the
  // probe file first: its columns must match, and nothing is removed before that is known).
  // On ranks the files are rank 0's: the others hold no series and no probe file.
  const bool in_place = resumes_in_place(opt);
  std::vector<std::string> columns{"time", "step"};
  for (const auto& c : stepper->probe_columns()) columns.push_back(c);
  std::optional<io::SnapshotSeries> snapshots;  // (made after the directory: it creates it too)
  std::int64_t last_snapshot_step = -1, last_probe_step = -1;
  std::optional<io::ProbeCsv> probes;
  agreed(comm, true, [&] {
    create_out_dir(opt);
    try {
      snapshots.emplace(opt.out_dir, D);
    } catch (const std::exception& e) {
      throw Failure(exit_io_error, e.what());
    }
    if (in_place) try {
        last_snapshot_step = snapshots->continue_after(step);  // reads only: nothing changed yet
      } catch (const std::runtime_error& e) {
        throw Failure(exit_bad_input, std::string(e.what()) + " (resume with --out another directory)");
      }
    if (!in_place) {
      probes.emplace(opt.out_dir / "probes.csv", columns);
    } else try {
        probes.emplace(io::ProbeCsv::continuing(opt.out_dir / "probes.csv", columns, step));
      } catch (const std::invalid_argument& e) {
        throw Failure(exit_bad_input, e.what());
      } catch (const std::exception& e) {
        throw Failure(exit_io_error, e.what());
      }
    if (in_place) try {
        snapshots->drop_later();  // the probe file accepted: the earlier run's later snapshots go
      } catch (const std::runtime_error& e) {
        throw Failure(exit_io_error, e.what());
      }
    last_probe_step = probes->last_step();
  });
  // (every rank takes the same path through the loop: rank 0's view of the earlier run's files)
  if (ranks) {
    last_snapshot_step = std::int64_t(comm.max(root ? double(last_snapshot_step) : -1e300));
    last_probe_step = std::int64_t(comm.max(root ? double(last_probe_step) : -1e300));
  }
  io::RunJson info;
  info.set("geosph.version", build_info::version);
  info.set("geosph.git_revision", build_info::git_revision);
  info.set("geosph.precision", build_info::precision);
  info.set("case.name", spec.name);
  info.set("case.file", opt.case_file.string());
  info.set("case.effective_config", opt.effective_config);
  info.set("case.dimension", D);
  info.set("run.device", exec::to_string(opt.backend));
  // Whether the phases below are the device's time in each (fenced) or, on a GPU, the host's.
  info.set("performance.phase_fences", exec::phase_fences());
  info.set("run.threads", opt.backend == exec::Backend::cuda ? 0 : omp_get_max_threads());
  info.set("run.particles", n);
  if (ranks) info.set("run.ranks", comm.size());
  info.set("run.dt", dt);
  if (spec.water.enabled) info.set("performance.geostatic_wall_seconds", geostatic_wall);
  if (spec.solid.stage_iterations > 0 && !spec.water.enabled) {
    info.set("solid.stage_iterations", spec.solid.stage_iterations);
    info.set("performance.stage_wall_seconds", stage_wall);
  }
  info.set("run.status", std::string("running"));
  {
    const std::string off = stepper->energy_watchdog_off();
    info.set("run.energy_watchdog", off.empty() ? std::string("on") : "off: " + off);
  }
  if (opt.resume) {
    info.set("run.resumed_from", opt.resume->string());
    info.set("run.resumed_at_step", step);
    info.set("run.resumed_in_place", in_place);
    std::string keys;
    for (const auto& k : resumed_overrides) keys += (keys.empty() ? "" : ", ") + k;
    info.set("run.resumed_overrides", keys);  // the keys that differ from the checkpoint's case
  }
  agreed(comm, true, [&] { info.write(opt.out_dir / "run.json"); });

  // An output error on rank 0 is every rank's (they agree after each write: none is left waiting).
  auto agree_output = [&](const std::string& error) {
    if (!ranks) {
      if (!error.empty()) throw OutputError(error);
      return;
    }
    if (comm.max(error.empty() ? 0.0 : 1.0) > 0) throw OutputError(error.empty() ? "rank 0 could not write the output" : error);
  };
  double t_output = 0;
  // An output point's time starts when the steps queued on the GPU have finished (without the
  // phase fences the host runs ahead of the device: their wait is the steps' time).
  auto output_clock = [&] {
    exec::fence(opt.backend);
    return clock_type::now();
  };
  // output.overlap (issue 20): snapshots copied out at their step and written by a background
  // thread while the next steps run; "auto" where the state lives in device memory (there the
  // copy is needed anyway and the host cores are idle). A failed write is found at the next
  // output point (the run stops there, run.json names the snapshot's file).
  const bool overlap = spec.output.overlap == "on" || (spec.output.overlap == "auto" && opt.backend == exec::Backend::cuda);
  double t_output_behind = 0;  // the writer thread's seconds (read only after a wait)
  std::optional<OverlappedWriter> writer;  // (after `snapshots`: joined before the series goes)
  if (overlap && root) writer.emplace();
  // Waits for the snapshot in flight; its error is every rank's (an OutputError).
  auto finish_writes = [&] {
    const auto t0 = output_clock();
    std::string error;
    if (writer) error = writer->wait();
    agree_output(error);
    t_output += since(t0);
  };
  auto write_snapshot = [&](bool failed = false) {
    const auto t0 = output_clock();
    std::string error;
    if (overlap) {
      // The write before first (its error stops the run here), then the copy: one snapshot's
      // copy at a time beside the state.
      if (root) error = writer->wait();
      agree_output(error);
      auto h = std::make_shared<const ParticleSet<D>>(owned_host_fields<D>(*stepper, fields));  // (on ranks: rank 0's)
      if (root)
        error = writer->submit([&snapshots, &t_output_behind, &fields, h, t = time, s = step, failed] {
          const auto t1 = clock_type::now();
          snapshots->write(t, s, field_refs(*h, fields), failed);
          t_output_behind += since(t1);
        });
    } else {
      with_host_fields<D>(*stepper, fields, [&](const ParticleSet<D>& h) {  // (on ranks: gathered on rank 0)
        if (root) try {
            snapshots->write(time, step, field_refs(h, fields), failed);
          } catch (const std::runtime_error& e) {
            error = e.what();
          }
      });
    }
    agree_output(error);
    t_output += since(t0);
  };
  // Writes a probe row; returns the first probe column whose value is not finite ("" if none).
  const std::vector<std::string> probe_names = stepper->probe_columns();
  auto write_probe = [&] {
    const auto t0 = output_clock();
    std::vector<double> row{time, double(step)};
    const std::vector<double> values = stepper->probe_values();
    row.insert(row.end(), values.begin(), values.end());
    const std::string bad = first_non_finite_probe(values, probe_names, stepper->vanished_probe_columns());
    std::string error;
    if (root) try {
        probes->row(row);
      } catch (const std::runtime_error& e) {
        error = e.what();
      }
    agree_output(error);
    t_output += since(t0);
    return bad;
  };
  auto write_checkpoint = [&] {
    finish_writes();  // (HDF5 is one thread's at a time; and a failed snapshot stops the run first)
    const auto t0 = output_clock();
    std::string error;
    with_host_fields<D>(*stepper, {}, [&](const ParticleSet<D>& h) {  // (on ranks: gathered on rank 0)
      if (!root) return;
      auto meta = stepper->checkpoint_metadata();
      // The case's state alone: a checkpoint of a run on ranks is one rank's (its particles in one
      // rank's order, without the ranks' own fields), so it resumes on any number of ranks.
      std::vector<io::FieldRef> refs;
      for (auto& f : field_refs(h))
        if (!rank_only_field(f.name)) refs.push_back(f);
      // What the checkpoint belongs to (checked on --resume): the case, its configuration text and
      // that text's hash, the particle and body counts and the field set.
      std::string names;
      for (const auto& f : refs) names += (names.empty() ? "" : ",") + f.name + ":" + field_layout(f);
      meta.insert({{"case", spec.name}, {"geosph", build_info::version}, {"config", opt.effective_config},
                   {"config_hash", text_hash(opt.effective_config)}, {"particles", std::to_string(h.size())},
                   {"bodies", std::to_string(spec.in<D>().bodies.size())}, {"fields", names}});
      try {
        io::write_checkpoint(opt.out_dir / "checkpoint.h5", time, step, D, refs, meta);
      } catch (const std::runtime_error& e) {
        error = e.what();
      }
    });
    agree_output(error);
    t_output += since(t0);
  };

  const double setup = since(t_start);
  const double setup_build = since(t_build);  // (to here: the scene, its probes, stages and the output files' start)
  const std::int64_t first_step = step;
  auto t_loop = clock_type::now();
  std::string status = "completed";
  int code = exit_ok;
  exec::CounterValues in_steps;  // passes, host round trips and copies of the steps alone
  std::optional<exec::PassTimes> loop_pass_times;  // --pass-times: the time loop's passes (this rank's)
  // An output that cannot be written (disk full, a directory gone or read-only) ends the run with
  // exit code 3 and run.json saying so; the files written before it stay complete.
  try {
    // (a run resumed in place has these rows already when its checkpoint step was an output step)
    if (last_snapshot_step != step) write_snapshot();
    if (!in_place || last_probe_step != step) write_probe();
    if (exec::pass_times_on()) exec::clear_pass_times();  // (the set-up's passes are not the loop's)
    t_loop = clock_type::now();
    auto last_print = t_loop;
    const bool tty = isatty(fileno(stderr)) && root;
    // The initial state passes the watchdog too (a state made non-finite by set-up: no step is run).
    if (const NonFiniteValue bad0 = stepper->non_finite(); bad0 && step < spec.time.steps) {
      status = fmt::format("stopped: non-finite value in field '{}' (component {}) of particle {} in the initial state",
                           bad0.field, bad0.component, bad0.particle);
      code = exit_run_failed;
    }
    stepper->energy_gain(dt);  // the energy watchdog's start: the state before the first step
    while (code == exit_ok && step < spec.time.steps) {
      try {
        const exec::CounterValues before = exec::counter_values();
        stepper->step(dt);
        in_steps += exec::counter_values() - before;
      } catch (const std::runtime_error& e) {
        // A state gone bad inside a pass (e.g. a non-finite position reaching the neighbour
        // search) stops the run like the watchdog does: message, last snapshot, exit code 1.
        status = fmt::format("stopped at step {} (t = {:g} s): {}", step + 1, time + dt, e.what());
        if (ranks && dynamic_cast<const CollectiveError*>(&e))
          status += fmt::format(" (the program's halo reaches {:.3g} m beyond each rank's box and the ranks rebalance every {} steps: "
                                "particles that outrun it moved faster than an unstable step or a stable one resolves)",
                                reach, stepper->rebalance_check_every());
        if (ranks && !dynamic_cast<const CollectiveError*>(&e)) {
          // Met on this rank alone, inside a step whose exchanges the other ranks wait in: no
          // collective can follow. This rank says why (run.json too) and ends every rank. (A
          // CollectiveError, decided over the ranks, stops them all as one rank's error does.)
          status += fmt::format(" (on rank {} of {})", comm.rank(), comm.size());
          fmt::print(stderr, "geosph: {}\n", status);
          info.set("run.status", status);
          info.set("run.final_step", step);
          // (through a file of its own, renamed over run.json: two ranks failing at once each
          // leave a whole file, never one written by both through run.json's .partial)
          try {
            const auto mine = opt.out_dir / ("run.rank" + std::to_string(comm.rank()) + ".json");
            info.write(mine);
            std::filesystem::rename(mine, opt.out_dir / "run.json");
          } catch (const std::exception&) {
          }
          comm.abort(exit_run_failed);
        }
        // Name what went bad where the watchdog can (the pass that threw knows only its own input).
        if (const NonFiniteValue bad = stepper->non_finite())
          status += fmt::format("; non-finite value in field '{}' (component {}) of particle {}", bad.field, bad.component,
                                bad.particle);
        code = exit_run_failed;
        write_snapshot(true);
        break;
      }
      time += dt;
      ++step;
      const bool last = step == spec.time.steps;
      if (step % spec.output.probe_every == 0 || last) {
        // The watchdog: every real field of the state (stress, B_e, plastic strain, damage, pore
        // pressure, water velocity, positions, ...), named with the particle, and the kinetic
        // energy and the PPE's residual.
        const std::string bad_probe = write_probe();  // the row is written either way (diagnosis)
        const NonFiniteValue bad = stepper->non_finite();
        // (on ranks every verdict is agreed: the values are the ranks' sums, each stop everyone's)
        auto agree = [&](bool stop) { return ranks ? comm.max(stop ? 1.0 : 0.0) > 0 : stop; };
        const bool finite = stepper->all_finite();  // (a collective on ranks: always taken)
        if (agree(bad || !bad_probe.empty() || !finite)) {
          status = bad ? fmt::format("stopped: non-finite value in field '{}' (component {}) of particle {} at step {} (t = {:g} s)",
                                     bad.field, bad.component, bad.particle, step, time)
                   : !bad_probe.empty()
                       ? fmt::format("stopped: probe '{}' is not finite at step {} (t = {:g} s)", bad_probe, step, time)
                       : fmt::format("stopped: non-finite state (kinetic energy or the PPE residual) at step {} (t = {:g} s)", step, time);
          code = exit_run_failed;
          write_snapshot(true);  // the failing state, for diagnosis
          break;
        }
        // The runaway watchdog: a particle that moves more than a particle spacing in one step
        // outruns every neighbour list and kernel, and means an unstable step (a forced dt above
        // the bound) or motion faster than the step resolves: v dt > d is v > c_p / cfl, three
        // times the p-wave speed at the default cfl. Stopped before the state turns to NaN (a
        // forced dt of 10 bounds reached 6 d a step, 2.5 MJ/m of kinetic energy, and "completed").
        auto fastest_particle = [&] {
          const auto h = stepper->host_copy();  // (on ranks: gathered on rank 0, empty elsewhere)
          if (h.size() == 0) return std::pair{Index(-1), 0.0};
          const auto v = h.template get<Vec<D>>(field::velocity);
          Index fastest = 0;
          for (Index i = 1; i < h.size(); ++i)
            if (v[i].norm() > v[fastest].norm()) fastest = i;
          return std::pair{fastest, double(v[fastest].norm())};
        };
        if (const double vmax = stepper->speed_max(); agree(vmax * dt > spec.demo.spacing)) {
          const auto [fastest, v_fastest] = fastest_particle();
          status = fmt::format("stopped: particle {} moved {:.3g} particle spacings in one step at step {} (t = {:g} s; "
                               "|v| = {:.3g} m/s at dt = {:g} s): the step is unstable (a time.force_dt above the bound?) "
                               "or the scene moves faster than the step resolves",
                               fastest, vmax * dt / spec.demo.spacing, step, time, v_fastest, dt);
          code = exit_run_failed;
          write_snapshot(true);
          break;
        }
        // The energy watchdog: a scene that holds more energy than it was given (an unstable
        // step that rings without a runaway: 4 bounds forced on the extremes block).
        if (const std::string gain = stepper->energy_gain(dt); agree(!gain.empty())) {
          const auto [fastest, v_fastest] = fastest_particle();
          status = fmt::format("stopped at step {} (t = {:g} s): the scene made energy: {}; the step is unstable (dt = {:g} s{}); "
                               "the fastest particle is {} at {:.3g} m/s",
                               step, time, gain, dt, spec.solid.force_dt ? ", time.force_dt = true" : "", fastest, v_fastest);
          code = exit_run_failed;
          write_snapshot(true);
          break;
        }
      }
      if ((spec.output.snapshot_every > 0 && step % spec.output.snapshot_every == 0) || last) write_snapshot();
      if (spec.output.checkpoint_every > 0 && step % spec.output.checkpoint_every == 0 && !last) write_checkpoint();
      // The wall limit (--wall-limit): the run stops cleanly after the step that passes it, with
      // its probe row, a snapshot and a checkpoint of that step and run.json with the performance
      // so far, so that a job's or a lease's time ends in a state to go on from. (On ranks rank
      // 0's clock decides, at the probe steps: one agreement, not one a step.)
      if (opt.wall_limit > 0 && !last && (!ranks || step % spec.output.probe_every == 0)) {
        const bool over = since(t_start) >= opt.wall_limit;
        if (ranks ? comm.max(root && over ? 1.0 : 0.0) > 0 : over) {
          // (on ranks this is a probe step, whose watchdog ran above; one rank may stop between
          // probe steps: a state gone bad is no point to go on from)
          if (step % spec.output.probe_every != 0) {
            if (const NonFiniteValue bad = stepper->non_finite()) {
              status = fmt::format("stopped: non-finite value in field '{}' (component {}) of particle {} at step {} (t = {:g} s)",
                                   bad.field, bad.component, bad.particle, step, time);
              code = exit_run_failed;
              write_snapshot(true);
              break;
            }
          }
          status = fmt::format("stopped at the wall limit ({:g} s) after step {} of {} (t = {:g} s): go on with --resume {}",
                               opt.wall_limit, step, spec.time.steps, time, (opt.out_dir / "checkpoint.h5").string());
          code = exit_wall_limit;
          if (step % spec.output.probe_every != 0) write_probe();
          if (!(spec.output.snapshot_every > 0 && step % spec.output.snapshot_every == 0)) write_snapshot();
          break;
        }
      }
      if (!opt.quiet && root && (since(last_print) > (tty ? 1.0 : 10.0) || last)) {
        last_print = clock_type::now();
        const double wall = since(t_loop), done = double(step - first_step);
        const double mips = n * done / wall / 1e6;
        const double eta = wall / done * double(spec.time.steps - step);
        fmt::print(stderr, "{}t = {:.4e} s  step {}/{}  {:.2f} Mip/s  ETA {}{}", tty ? "\r" : "", time, step,
                   spec.time.steps, mips, hms(eta), tty && !last ? "" : "\n");
      }
    }
    if (exec::pass_times_on()) loop_pass_times = exec::collect_pass_times();
    // A stopped run keeps its last periodic checkpoint: the state after a failed step is partly
    // advanced (the step threw or went non-finite midway) and is no point to resume from.
    if (code == exit_ok || code == exit_wall_limit) write_checkpoint();
    finish_writes();  // (a stopped run's failed-state snapshot)
    std::string error;
    if (root) try {
        probes->close();
      } catch (const std::runtime_error& e) {
        error = e.what();
      }
    agree_output(error);
  } catch (const OutputError& e) {
    // (a stop at the wall limit whose own checkpoint or snapshot could not be written is an
    // output failure: its "go on with --resume" would name a stale or missing checkpoint)
    if (code == exit_ok || code == exit_wall_limit) {
      status = std::string("failed: cannot write the output: ") + e.what();
      code = exit_io_error;
    } else {  // the run had stopped already; its reason stays first
      status += std::string("; and the output could not be written: ") + e.what();
    }
  }

  if (writer) (void)writer->wait();  // (after an output error elsewhere: no write still in flight)
  const double wall = since(t_start), loop = since(t_loop);
  const std::int64_t steps_run = step - first_step;
  info.set("run.steps", steps_run);
  info.set("run.final_step", step);
  info.set("run.final_time", time);
  info.set("run.status", status);
  info.set("performance.wall_seconds", wall);
  info.set("performance.mips", steps_run > 0 ? n * double(steps_run) / wall / 1e6 : 0.0);
  info.set("performance.mips_time_loop", steps_run > 0 ? n * double(steps_run) / loop / 1e6 : 0.0);
  info.set("performance.phases.setup", setup);
  info.set("performance.setup_phases.checks", setup_checks);
  info.set("performance.setup_phases.particles", setup_particles);
  if (device_query.asked()) info.set("performance.setup_phases.device_context_wait", setup_device_wait);
  info.set("performance.setup_phases.build", setup_build);
  info.set("performance.phases.output", t_output);
  info.set("run.output_overlap", overlap);
  if (overlap) info.set("performance.phases.output_behind_steps", t_output_behind);
  // Per step (the step alone: probes, watchdog and output not included). On a GPU each pass is a
  // kernel launch and each host result a wait for the device: at small sizes these, not the
  // arithmetic, set the step's time (docs/performance.md). Library kernels (hypre) not counted.
  const double per = steps_run > 0 ? 1.0 / double(steps_run) : 0.0;
  info.set("performance.per_step.passes", double(in_steps.passes) * per);
  info.set("performance.per_step.host_results", double(in_steps.host_results) * per);
  info.set("performance.per_step.copies", double(in_steps.copies) * per);
  if (loop_pass_times) record_pass_times(info, *loop_pass_times, steps_run, root);
  stepper->record(info);  // (collective on ranks)
  if (root) try {
      info.write(opt.out_dir / "run.json");
    } catch (const std::runtime_error& e) {  // the run.json of the start stays, saying "running"
      fmt::print(stderr, "geosph: error: cannot write run.json: {}\n", e.what());
      if (code == exit_ok) status = "failed: cannot write run.json";
      code = exit_io_error;
    }
  // Every rank exits with rank 0's verdict (the loop's stops are agreed; run.json is rank 0's to
  // write, and a failure there must not lose to the others' code 5 of a wall-limit stop).
  if (ranks) code = int(comm.max(root ? double(code) : -1.0));
  if (!root) return code;
  if (code != exit_ok) fmt::print(stderr, "geosph: {}\n", status);
  if (!opt.quiet)
    fmt::print(stderr, "geosph: {} particles, {} steps in {:.2f} s ({:.2f} Mip/s); results in {}\n", n, steps_run,
               wall, steps_run > 0 ? n * double(steps_run) / wall / 1e6 : 0.0, opt.out_dir.string());
  return code;
}

template <int D>
int check_dim(const CaseSpec& spec, const RunOptions& opt) {
  bool refused = false;  // a validation `run` would fail
  // The memory first, from the shapes alone: a case too large is refused before a particle is made.
  const auto mem = estimate_memory<D>(spec, opt.backend);
  const double avail = memory_available(opt.backend);
  fmt::print("case '{}' ({}D) from {}\n", spec.name, D, opt.case_file.string());
  for (const auto& b : spec.in<D>().bodies) fmt::print("  body '{}': density {:g} kg/m^3\n", b.name, double(b.density));
  fmt::print("memory estimate: {:.1f} MiB for {:.4g} particles, {:.1f} MiB at the peak (set-up, or every pair in the "
             "contact list) ({:.1f} MiB available here)\n",
             mem.bytes / (1 << 20), mem.particles, mem.peak() / (1 << 20), avail / (1 << 20));
  refuse_too_large<D>(spec, opt, opt.backend);
  auto host = generate_particles<D>(spec);  // the set-up below adds fields
  fmt::print("particles: {}\n", host.size());
  if (spec.solid.dt_given)
    fmt::print("steps: {} of dt = {:g} s (end time {:g} s)\n", spec.time.steps, spec.time.dt, spec.time.dt * spec.time.steps);
  else
    fmt::print("steps: {} of dt = the stable bound\n", spec.time.steps);
  if (spec.solid.enabled) {
    // Same bound as the solid's stable_dt: cfl d / c_p, the fastest wave over the sample bodies.
    // With water the particles carry the grains only, (1 - n0) rho_s (docs/fluid.md), as in the run.
    const auto& bodies = spec.in<D>().bodies;
    const auto& w = spec.water;
    double c_p = 0;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const auto& e = spec.body_extra[b];
      if (e.tool || e.membrane) continue;
      const auto& m = spec.solid.materials[std::size_t(e.material)];
      const double M = solid::Elastic::from_E_nu(Real(m.E), Real(m.nu)).p_modulus();  // K + 4G/3
      double grains = 1;
      if (w.enabled && !w.body_dry[b])
        grains = 1 - (w.body_porosity[b] >= 0 ? w.body_porosity[b] : w.material_porosity[std::size_t(e.material)]);
      c_p = std::max(c_p, std::sqrt(M / (grains * bodies[b].density)));
    }
    c_p *= 1 + 0.6 * spec.solid.viscosity_alpha;  // the solid's bound with artificial viscosity (stable_dt)
    const double bound = spec.solid.cfl * spec.demo.spacing / c_p;
    for (const auto& m : spec.solid.materials)
      fmt::print("material '{}': {} (E = {:g} Pa, nu = {:g}, eps_limit = {:g})\n", m.name, m.model, m.E, m.nu, m.eps_limit);
    fmt::print("contact (U set): {}\n", bodies.size() > 1 || spec.solid.any_damage() ? "yes" : "no");
    fmt::print("stable dt bound: {:.4g} s (cfl {:g} * d / c_p, c_p = {:.4g} m/s)\n", bound, spec.solid.cfl, c_p);
    const double ulps = float_ulps_per_step<D>(spec, host, spec.solid.dt_given ? spec.time.dt : bound);
    if (std::isfinite(ulps))
      fmt::print("position resolution: the fastest given speed moves {:.3g} float ulps of the largest coordinate per "
                 "step{}\n", ulps,
                 ulps < float_ulps_per_step_min
                     ? std::string(build_info::precision) == "float"
                           ? ": TOO FEW for this float build, the motion is rounded away (docs/performance.md, "
                             "\"What float costs\"); use the double build"
                           : " (too few for a float build; this build is double)"
                     : "");
    if (spec.solid.dt_given && spec.time.dt > bound) {
      fmt::print("time.dt = {:g} s is ABOVE the bound{}\n", spec.time.dt,
                 spec.solid.force_dt ? " (time.force_dt = true: `run` takes it)" : ": `run` refuses it unless time.force_dt = true");
      // check exits as run would (issue 26: a case that passes check starts under run).
      if (!spec.solid.force_dt) refused = true;
    }
    if (w.enabled) {
      // b = dt n g / k: above ~10 the PPE's approximate projection, not k, sets how far a pressure
      // change spreads (docs/fluid.md, "Consolidation at large b"; bench/consolidation).
      const double dt = spec.solid.dt_given ? spec.time.dt : bound;
      const double t_end = dt * double(spec.time.steps);
      const std::vector<double> b = water_b(spec, dt);
      for (std::size_t i = 0; i < spec.solid.materials.size(); ++i)
        if (b[i] >= 0)
          fmt::print("water, material '{}': n0 = {:g}, k = {:g} m/s, b = dt n g / k = {:.3g}\n", spec.solid.materials[i].name,
                     w.material_porosity[i], w.material_permeability[i], b[i]);
      const ProjectionChoice pc = choose_projection(spec, dt);
      fmt::print("water.projection: {} ({})\n", pc.projection == fluid::Projection::exact ? "exact" : "approximate", pc.reason);
      if (pc.b_max > 10 && pc.projection == fluid::Projection::exact)
        fmt::print("  b >> 1 with the exact projection: a pressure change stays within about 2 h of where it is "
                   "applied, plus consolidation (docs/fluid.md, \"Exact projection\"); each PPE solve costs about 15 "
                   "FCG iterations\n");
      else if (pc.b_max > 10)
        fmt::print("  b >> 1: consolidation is not resolved. Pressure changes spread about 1.9 (dt t)^(1/4) (c_p d)^(1/2) "
                   "= {:.2g} m by t = {:g} s whatever k is (docs/fluid.md, \"Consolidation at large b\"); "
                   "water.projection = \"exact\" (or \"auto\") removes this spread, but yields the surface rows of a "
                   "cut slope (docs/fluid.md, \"Which projection a case runs\")\n",
                   1.9 * std::pow(dt * t_end, 0.25) * std::sqrt(c_p * spec.demo.spacing), t_end);
    }
  } else {
    fmt::print("stable dt bound: n/a (kinematic demo case: no solid physics)\n");
  }
  if (refused) {
    fmt::print(stderr, "geosph: error: {}: time.dt = {:g} s exceeds the stable bound; lower it, or set time.force_dt = true\n",
               opt.case_file.string(), spec.time.dt);
    return exit_bad_input;
  }
  // The set-up `run` does before its first step, on the host cores: the case's own checks (its
  // modules' fields, materials, water regions), the probes and the output fields against the
  // particles the run will have (issue 26: a case that passes check starts under run). No stage
  // runs; then report_cost times a few steps (--sample-steps) on that set-up for the estimate.
  try {
    if (spec.water.enabled) {
      WaterRun<D> r;
      r.own = make_water_case<D>(spec, host, exec::Backend::openmp);
      r.point_fields = point_probe_fields<D>(spec, opt, r.s().particles());
      r.scene = scene_probes<D>(spec, r.own.solid);
      r.scene.region_fields = {{"p", fluid::field::pressure}};
      check_probe_columns<D>(opt, r);
      output_fields<D>(spec, opt, r);
      const double dt = spec.solid.dt_given ? spec.time.dt : double(r.own.solid.stable_dt);
      report_cost<D>(spec, opt, r, dt, spec.water.geostatic_iterations + spec.water.excavation_relaxation_iterations);
      report_memory<D>(r, mem.bytes);
    } else if (spec.solid.enabled) {
      SolidRun<D> r;
      r.sc = make_solid_scene<D>(spec, host, exec::Backend::openmp);  // the time loop too: the sample steps
      set_solid_probes<D>(spec, opt, host, r, r.c);
      check_probe_columns<D>(opt, r);
      output_fields<D>(spec, opt, r);
      report_load_areas<D>(r.c);
      const double dt = spec.solid.dt_given ? spec.time.dt : double(r.c.stable_dt);
      report_cost<D>(spec, opt, r, dt, spec.solid.stage_iterations);
      report_memory<D>(r, mem.bytes);
    } else {
      refuse_demo_probes<D>(spec, opt);
      DemoRun<D> r;
      r.s = with_backend(exec::Backend::openmp, [&](auto space) { return make_demo_stepper<D, decltype(space)>(host, spec.demo); });
      output_fields<D>(spec, opt, r);
    }
  } catch (const Failure& f) {
    fmt::print(stderr, "geosph: error: {}\n", f.what());
    return f.code;
  }
  fmt::print("set-up: built as `run` builds it (fields, probes and output fields checked)\n");
  return exit_ok;
}
}  // namespace

int run_case(const CaseSpec& spec, const RunOptions& opt) {
  const auto comm = par::Communicator::world();
  if (opt.profile) exec::set_phase_fences(true);
  if (opt.pass_times) exec::set_pass_times(true);
  // On ranks, a fault that reached here on some ranks only (met inside a collective stretch of
  // the set-up or the loop, not agreed) leaves the others waiting in an exchange: it is said by
  // the rank that met it and ends every rank (MPI_Abort) instead of returning to an MPI_Finalize
  // that would wait for them. Faults agreed by every rank (agreed()) return as on one rank.
  auto unagreed = [&](int code, const std::string& what) {
    fmt::print(stderr, "geosph: error: (rank {} of {}) {}\n", comm.rank(), comm.size(), what);
    std::fflush(stderr);
    comm.abort(code);
  };
  try {
    return spec.dimension == 2 ? run_dim<2>(spec, opt) : run_dim<3>(spec, opt);
  } catch (const Failure& f) {
    if (comm.size() > 1 && !f.shared) unagreed(f.code, f.what());
    // On ranks: the rank that met it says why (rank 0 also when every rank met it alike).
    if (f.print && (comm.rank() == 0 || f.shared))
      fmt::print(stderr, "geosph: error: {}{}\n", comm.rank() > 0 ? fmt::format("(rank {}) ", comm.rank()) : "", f.what());
    return f.code;
  } catch (const FieldLayoutError& e) {
    // A resumed checkpoint without a field record (an older file) whose field has another layout
    // than the case reads it with, met after set-up (the checks above catch it in a recorded one).
    if (comm.size() > 1) unagreed(opt.resume ? exit_bad_input : exit_internal, opt.resume ? misfit_message(opt, e) : e.what());
    if (!opt.resume) throw;
    fmt::print(stderr, "geosph: error: {}\n", misfit_message(opt, e));
    return exit_bad_input;
  } catch (const std::logic_error& e) {
    if (comm.size() > 1) unagreed(exit_internal, std::string("internal error (please report it): ") + e.what());
    throw;
  } catch (const std::exception& e) {
    if (comm.size() > 1) unagreed(exit_run_failed, e.what());
    throw;
  }
}

int check_case(const CaseSpec& spec, const RunOptions& opt) {
  try {
    return spec.dimension == 2 ? check_dim<2>(spec, opt) : check_dim<3>(spec, opt);
  } catch (const Failure& f) {  // what `run` refuses, with run's exit code
    fmt::print(stderr, "geosph: error: {}\n", f.what());
    return f.code;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "geosph: error: {}: {}\n", opt.case_file.string(), e.what());
    return exit_bad_input;
  }
}

}  // namespace geosph::app
