#pragma once
// Drivers of the u–w–p pore water, written once for every space; the physics is in
// fluid/uwp.hpp and fluid/operators.hpp. Instantiated in water_host.cpp and water_cuda.cu.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/neighbours/components.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/fluid/operators.hpp"
#include "geosph/fluid/ppe.hpp"
#include "geosph/linalg/csr.hpp"
#include "geosph/linalg/flexible_cg.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/fluid/water.hpp"

namespace geosph::fluid {

namespace detail {

/// Per-material water constants, plain data for kernels.
struct WaterTable {
  static constexpr int capacity = 16;
  int count = 0;
  Real rho_s[capacity] = {};
  Real k[capacity] = {};
};

template <int D>
struct ZoneTable {
  static constexpr int capacity = 8;
  int count = 0;
  PressureZone<D> zone[capacity];
};

/// Host pointer to an array's data: the array itself for host memory, else a fresh host copy.
template <class T>
struct HostData {
  exec::Array<T> copy;
  const T* ptr = nullptr;
  HostData(const exec::Array<T>& a, Index count) {
    if (a.space() == exec::MemorySpace::host) {
      ptr = a.data();
    } else {
      copy = exec::Array<T>(exec::MemorySpace::host, count, a.label() + " (host)");
      if (count > 0) exec::copy_bytes(exec::MemorySpace::host, copy.data(), a.space(), a.data(), sizeof(T) * std::size_t(count));
      ptr = copy.data();
    }
  }
};

}  // namespace detail

template <int D>
void ensure_water_fields(ParticleSet<D>& ps) {
  auto add_r = [&](const char* n) { if (!ps.has(n)) ps.template add<Real>(n); };
  auto add_i = [&](const char* n) { if (!ps.has(n)) ps.template add<Index>(n); };
  auto add_v = [&](const char* n) { if (!ps.has(n)) ps.template add<Vec<D>>(n); };
  if (!ps.has(field::wet) || !ps.has(field::porosity0))
    throw std::invalid_argument("water: the particle set has no wet/n0 fields (call add_water_fields before the solid is made)");
  add_r(field::porosity);
  add_v(field::water_velocity);
  add_r(field::pressure);
  add_i(field::water_fixed);
  add_i(field::ppe_kind);
  add_r(field::ppe_value);
  add_v(field::water_velocity_star);
  add_r(field::volume);
  add_v(field::velocity_old);
  add_v(field::water_velocity_old);
  add_r(field::ppe_diffusivity);
  add_v(field::ppe_flux);
  add_r(field::ppe_source);
  add_v(field::pressure_gradient);
  add_i(field::ppe_face);
  add_i(field::sealed);
  add_r(field::ppe_exchange);
}

template <int D, class Space>
class UwpWater final : public PoreWater<D> {
 public:
  UwpWater(ParticleSet<D>& ps, const WaterParams<D>& p)
      : ps_(ps), p_(p), w_(CubicSpline<D>::from_spacing(p.spacing, p.radius_factor)),
        ul_(w_.radius(), p.skin_factor * p.spacing), active_(Space::memory, ps.size(), "water active") {
    if (!(p.spacing > 0)) throw std::invalid_argument("water: particle spacing must be > 0");
    if (p.materials.empty()) throw std::invalid_argument("water: no water material (rho_s, k) given");
    if (int(p.materials.size()) > detail::WaterTable::capacity) throw std::invalid_argument("water: too many materials");
    if (int(p.zones.size()) > detail::ZoneTable<D>::capacity) throw std::invalid_argument("water: too many pressure zones");
    if (p.face_passes < 1) throw std::invalid_argument("water: face_passes must be >= 1");
    for (const auto& m : p.materials)
      if (!(m.rho_s > 0) || !(m.k >= 0)) throw std::invalid_argument("water: rho_s must be > 0 and k >= 0");
    for (const char* f : {field::deformation_gradient, field::material, field::kinematic, field::fixed})
      if (!ps.has(f)) throw std::invalid_argument(std::string("water: the particle set has no solid field '") + f + "'");
    ensure_water_fields(ps_);
    tab_.count = int(p.materials.size());
    for (int m = 0; m < tab_.count; ++m) {
      tab_.rho_s[m] = p.materials[std::size_t(m)].rho_s;
      tab_.k[m] = p.materials[std::size_t(m)].k;
    }
    zones_.count = int(p.zones.size());
    for (int z = 0; z < zones_.count; ++z) zones_.zone[z] = p.zones[std::size_t(z)];
    sealed_any_ = count_sealed() > 0;  // then the surface test runs every step, and the face terms apply
    eta2_ = (p.eta_factor * w_.h) * (p.eta_factor * w_.h);
    // The source's normalisation is the operator's: linalg's lattice moment (morris_lattice_normalised).
    norm_ = 1 / linalg::lattice_second_moment<D>(w_, p.spacing, p.eta_factor);
    const bool on_device = Space::memory != exec::MemorySpace::host;
    backend_ = ppe_backend(p.ppe, on_device);
    // (the memory of fluid::ppe_memory: a petsc solver left at `automatic` would solve on the host)
    solver_ = linalg::make_poisson_solver(backend_, ppe_solver_options(p.ppe, backend_, on_device));
    if (p.projection == Projection::exact) {
      if (p.cavitation) throw std::invalid_argument("water: cavitation_pressure works with projection = \"approximate\" only");
      if (p.explicit_drag) throw std::invalid_argument("water: explicit_drag works with projection = \"approximate\" only");
      if (sealed_any_) throw CollectiveRefusal("water: impermeable faces (sealed particles) work with projection = \"approximate\" only");
      if (!p.ppe.warm_start) throw std::invalid_argument("water: projection = \"exact\" needs ppe.warm_start (the last p is p_old)");
      if (!(p.projection_stabilisation >= 0)) throw std::invalid_argument("water: projection_stabilisation must be >= 0");
      if (!(p.projection_inner_rtol > 0 && p.projection_inner_rtol < 1))
        throw std::invalid_argument("water: projection_inner_rtol must be in (0, 1)");
      // The preconditioner of the outer FCG: a loose AMG-PCG solve on the compact L (its own
      // hierarchy, rebuilt with the same interval as the approximate path's).
      linalg::SolverOptions o = ppe_solver_options(p.ppe, backend_, on_device);
      o.rtol = p.projection_inner_rtol;
      o.atol = 0;
      o.max_iterations = 50;
      o.throw_on_failure = false;
      o.record_history = false;
      inner_ = linalg::make_poisson_solver(backend_, o);
    }
    const Index nmat = ps.size() > 0 ? exec::reduce_max(Space{}, exec::View<const Index>(ps_.template get<Index>(field::material))) : 0;
    if (nmat >= tab_.count)
      throw std::invalid_argument("water: a particle has material " + std::to_string(nmat) + " but only " +
                                  std::to_string(tab_.count) + " water material(s) are given");
  }

  const WaterParams<D>& params() const override { return p_; }
  Index surface_count() const override { return surface_; }

  // ---- public only because nvcc's extended lambdas may not live in private member functions ----
  void begin_step(double t) override {
    if (halo_) check_halo_covers_neighbours();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    ul_.update(Space{}, x, nbr::AllPairs{});
    const auto offs = ul_.list().offsets_view();
    const auto nb = ul_.list().indices_view();
    auto F = exec::View<const Mat<D>>(ps_.template get<Mat<D>>(field::deformation_gradient));
    auto V0 = exec::View<const Real>(ps_.template get<Real>(geosph::field::ref_volume));
    auto n0 = exec::View<const Real>(ps_.template get<Real>(field::porosity0));
    auto wet = exec::View<const Index>(ps_.template get<Index>(field::wet));
    auto kin = exec::View<const Index>(ps_.template get<Index>(field::kinematic));
    auto vwf = exec::View<const Index>(ps_.template get<Index>(field::water_fixed));
    auto n = ps_.template get<Real>(field::porosity);
    auto V = ps_.template get<Real>(field::volume);
    auto kind = ps_.template get<Index>(field::ppe_kind);
    auto val = ps_.template get<Real>(field::ppe_value);
    auto face = ps_.template get<Index>(field::ppe_face);
    auto active = active_.view();
    const auto zones = zones_;
    auto sealed = exec::View<const Index>(ps_.template get<Index>(field::sealed));
    const bool sealed_any = sealed_any_;
    const bool detect = p_.detect_surface;
    const Real shift = p_.surface_shift, dsp = p_.spacing, r2max = w_.radius() * w_.radius();
    const CubicSpline<D> w = w_;
    const Real tt = Real(t);
    // Dirichlet rows (surface and zones) are flagged for counting in a buffer kept across steps
    // (an allocation a step is a cudaMalloc/cudaFree pair on the GPU, which synchronises it)
    if (dirichlet_.size() != ps_.size()) dirichlet_ = exec::Array<Index>(Space::memory, ps_.size(), "dirichlet flag");
    auto fl = dirichlet_.view();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      const Real J = math::det<D>(F[i]);
      n[i] = porosity_from_J(n0[i], J);
      V[i] = V0[i] * (J > 0 ? J : Real(1));
      active[i] = wet[i] && kin[i] == 0 ? 1 : 0;
      val[i] = 0;
      Index k = active[i] ? 0 : 2;  // 0 interior, 1 Dirichlet (zone or free surface), 2 no row
      for (int z = 0; k == 0 && z < zones.count; ++z)
        if (zones.zone[z].contains(x[i])) {
          k = 1;
          val[i] = zones.zone[z].table.at(tt);
        }
      face[i] = 0;
      if (k == 0 && (detect || sealed_any)) {
        Vec<D> c = Vec<D>::Zero();
        Real sw = V0[i] * w.value(0);
        for (Index m = offs[i]; m < offs[i + 1]; ++m) {
          const Index j = nb[m];
          const Vec<D> r = x[j] - x[i];
          if (r.squaredNorm() >= r2max) continue;
          const Real wj = V0[j] * w.value(r.norm());
          c += wj * r;
          sw += wj;
        }
        if (surface_by_shift<D>(c / sw, vwf[i], shift * dsp)) {
          if (sealed[i]) face[i] = 1;  // an impermeable face: an unknown that moves with the skeleton
          else if (detect) k = 1;
        }
      }
      kind[i] = k;
      fl[i] = k == 1 ? 1 : 0;
    });
    surface_ = count_owned(fl);
    // On ranks: a ghost's surface test ran over its cut neighbourhood, and the PPE's columns read
    // the ghosts' kinds (Dirichlet columns are eliminated; the values are pointwise: zones).
    refresh_ghosts({field::ppe_kind});
  }


  void predict(Real dt) override {
    const auto offs = ul_.list().offsets_view();
    const auto nb = ul_.list().indices_view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto v = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::velocity));
    auto vw = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::water_velocity));
    auto v_old = ps_.template get<Vec<D>>(field::velocity_old);
    auto vw_old = ps_.template get<Vec<D>>(field::water_velocity_old);
    auto vws = ps_.template get<Vec<D>>(field::water_velocity_star);
    auto active = exec::View<const Index>(active_.view());
    const CubicSpline<D> w = w_;
    Vec<D> g;
    for (int k = 0; k < D; ++k) g[k] = p_.gravity[k];
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      v_old[i] = v[i];
      vw_old[i] = vw[i];
      if (!active[i]) {
        vws[i] = Vec<D>::Zero();
        return;
      }
      const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
      const Mat<D> L = wet_correction<D>(i, r, w);
      const Mat<D> G = wet_vector_gradient<D>(i, r, vw, L, w);
      vws[i] = water_predictor<D>(vw[i], v[i], G, g, dt);
    });
  }

  PpeReport project(Real dt) override {
    const Index np = ps_.size();
    const auto offs = ul_.list().offsets_view();
    const auto nb = ul_.list().indices_view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto n = exec::View<const Real>(ps_.template get<Real>(field::porosity));
    auto mat = exec::View<const Index>(ps_.template get<Index>(field::material));
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto vw = ps_.template get<Vec<D>>(field::water_velocity);
    auto vws = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::water_velocity_star));
    auto v_old = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::velocity_old));
    auto vw_old = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::water_velocity_old));
    auto K = ps_.template get<Real>(field::ppe_diffusivity);
    auto q = ps_.template get<Vec<D>>(field::ppe_flux);
    auto f = ps_.template get<Real>(field::ppe_source);
    auto gp = ps_.template get<Vec<D>>(field::pressure_gradient);
    auto fixed = exec::View<const Index>(ps_.template get<Index>(field::fixed));
    auto vwf = exec::View<const Index>(ps_.template get<Index>(field::water_fixed));
    auto active = exec::View<const Index>(active_.view());
    const detail::WaterTable tab = tab_;
    const Real rho_w = p_.rho_w, gref = p_.g_ref, eta2 = eta2_, norm = norm_, r2max = w_.radius() * w_.radius();
    const bool expl = p_.explicit_drag;
    const DirichletGradient dgrad = p_.dirichlet_gradient;
    Vec<D> g;
    for (int k = 0; k < D; ++k) g[k] = p_.gravity[k];
    const CubicSpline<D> w = w_;
    // 1. mixture flux q* and PPE diffusivity K
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (!active[i]) {
        K[i] = 0;
        q[i] = Vec<D>::Zero();
        return;
      }
      const Real rs = tab.rho_s[mat[i]];
      const DragCoefficients c = drag_coefficients(n[i], rs, rho_w, tab.k[mat[i]], gref, dt);
      if (expl) {
        const Vec<D> wr = vw_old[i] - v_old[i];
        q[i] = (1 - n[i]) * (v[i] + c.a * wr) + n[i] * (vws[i] - c.b * wr);
        K[i] = dt * ((1 - n[i]) / rs + n[i] / rho_w);
      } else {
        q[i] = mixture_flux<D>(c, v[i], vws[i]);
        K[i] = c.K;
      }
    });
    // On ranks: the source's pair divergence reads q* of the neighbours; a ghost's own q* is not
    // its owner's (a ghost does not kick, so its v is the v^n of the last refresh, and its v_w*
    // is a gradient over a cut neighbourhood). K is pointwise (n from the refreshed F).
    refresh_ghosts({field::ppe_flux});
    // 2. source f = div q* in the Laplacian's pair form (the exact projection forms its own
    //    right-hand side; f stays the field's diagnostic)
    const bool exact = p_.projection == Projection::exact;
    //    An impermeable face row (uwp.hpp, "impermeable faces") keeps the pair form's wall term for
    //    the relative discharge only and exchanges with the outside through E.
    auto qc = exec::View<const Vec<D>>(q);
    auto face = exec::View<const Index>(ps_.template get<Index>(field::ppe_face));
    auto E = ps_.template get<Real>(field::ppe_exchange);
    const bool faces = sealed_any_ && !expl;
    if (faces && (face_f0_.size() != np || face_f0_.space() != Space::memory))
      face_f0_ = exec::Array<Real>(Space::memory, np, "PPE face source");
    auto f0 = face_f0_.view();
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      Real s = 0;
      E[i] = 0;
      if (active[i]) {
        for (Index k = offs[i]; k < offs[i + 1]; ++k) {
          const Index j = nb[k];
          if (!active[j] || (x[i] - x[j]).squaredNorm() >= r2max) continue;
          s += pair_divergence_term<D>(x[i], x[j], qc[i], qc[j], V[j], w, eta2);
        }
        if (face[i] && !expl) {
          const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
          const Vec<D> beta = face_truncation<D>(i, r, w, eta2, norm, vwf[i]);
          const Real rs = tab.rho_s[mat[i]];
          const DragCoefficients c = drag_coefficients(n[i], rs, rho_w, tab.k[mat[i]], gref, dt);
          const SkeletonPart<D> sk = skeleton_part<D>(c, n[i], rs, rho_w, v[i], vws[i], dt);
          s += face_source_correction<D>(sk.v_s, beta) / norm;
          E[i] = face_exchange<D>(sk.M_s, beta);
        }
      }
      f[i] = norm * s;
      if (faces) f0[i] = f[i];
    });
    // 3. the solve: linalg's Laplacian over the wet pairs, PoissonSolver (petsc / hypre / eigen-cg);
    //    or the exact projection (G^T V K G, matrix-free FCG preconditioned by the same Laplacian)
    exec::fence(Space{});
    PpeReport rep;
    if (exact) {
      rep = solve_exact_projection(np);
    } else if (!faces) {
      rep = solve_ppe(np);
    } else {
      // Impermeable faces: the face's skeleton also moves under the pair gradient of p, by
      // 2 M_s (G_pair p) . beta in the face row's continuity. That term is not symmetric, so it
      // stays on the right-hand side, taken from the latest p: from the last step's p first,
      // then from this step's solution (fixed-point passes; docs/fluid.md, "Impermeable faces").
      int iterations = 0;
      for (int pass = 0; pass < p_.face_passes; ++pass) {
        add_face_gradient_term(np, dt);
        rep = solve_ppe(np);
        iterations += rep.iterations;
      }
      rep.iterations = iterations;
    }
    // 4. corrector
    auto p = exec::View<const Real>(ps_.template get<Real>(field::pressure));
    auto kin = exec::View<const Index>(ps_.template get<Index>(field::kinematic));
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (!active[i]) {
        gp[i] = Vec<D>::Zero();
        if (kin[i] == 0) vw[i] = Vec<D>::Zero();
        return;
      }
      const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
      // Interior rows: the corrected gradient. Dirichlet rows (kind 1: surface, zones): see
      // DirichletGradient (water.hpp) and docs/fluid.md, "Pressure force at Dirichlet particles".
      // The exact projection needs the operator's G at every row, Dirichlet ones included.
      Vec<D> g_p = Vec<D>::Zero();
      if (face[i] && kind[i] == 0 && !exact && !expl) {
        // An impermeable face: the adjoint of its PPE row (pair gradient + the push to the outside).
        g_p = wet_pair_gradient<D>(i, r, p, w, eta2, norm) +
              face_pressure_push<D>(p[i], face_truncation<D>(i, r, w, eta2, norm, vwf[i]));
      } else if (kind[i] == 1 && dgrad != DirichletGradient::corrected && !exact) {
        const bool hydro = dgrad == DirichletGradient::pair_hydrostatic;
        Mat<D> M = Mat<D>::Zero();  // the pair moment, needed by pair_hydrostatic only
        for (Index k = offs[i]; k < offs[i + 1]; ++k) {
          const Index j = nb[k];
          if (!active[j] || (x[j] - x[i]).squaredNorm() >= r2max) continue;
          g_p += pair_gradient_term<D>(x[i], x[j], p[i], p[j], V[j], w, eta2);
          if (hydro) M += pair_moment_term<D>(x[i], x[j], V[j], w, eta2);
        }
        g_p *= norm;
        if (hydro) g_p += missing_hydrostatic_gradient<D>(norm * M, rho_w * g);
      } else {
        g_p = wet_scalar_gradient<D>(i, r, p, wet_correction<D>(i, r, w), w);
      }
      gp[i] = g_p;
      const Real rs = tab.rho_s[mat[i]];
      const DragCoefficients c = drag_coefficients(n[i], rs, rho_w, tab.k[mat[i]], gref, dt);
      const Corrected<D> u = expl ? correct_explicit_drag<D>(c, rs, rho_w, v_old[i], vw_old[i], v[i], vws[i], g_p, dt)
                                  : correct<D>(c, n[i], rs, rho_w, v[i], vws[i], g_p, dt);
      Vec<D> vn = u.v, vwn = u.vw;
      hold_components<D>(vn, fixed[i]);
      hold_components<D>(vwn, vwf[i]);
      v[i] = vn;
      vw[i] = vwn;
    });
    // On ranks: the next predictor's gradient reads v_w of the neighbours (v is the solid's: its
    // stress pass refreshes x and v first).
    refresh_ghosts({field::water_velocity});
    return rep;
  }

  /// Wet particles flagged `sealed` (a member function: nvcc's extended lambdas may not live in a
  /// constructor).
  Index count_sealed() {
    auto sealed = exec::View<const Index>(ps_.template get<Index>(field::sealed));
    auto wet = exec::View<const Index>(ps_.template get<Index>(field::wet));
    exec::Array<Index> flags(Space::memory, ps_.size(), "sealed flags");
    auto fl = flags.view();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { fl[i] = sealed[i] && wet[i] ? 1 : 0; });
    return Index(exec::count_nonzero(Space{}, exec::View<const Index>(fl)));
  }

  /// f = f0 + 2 M_s (G_pair p) . beta on the impermeable-face rows (uwp.hpp), p the pressure field now.
  void add_face_gradient_term(Index np, Real dt) {
    const auto offs = ul_.list().offsets_view();
    const auto nb = ul_.list().indices_view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto n = exec::View<const Real>(ps_.template get<Real>(field::porosity));
    auto mat = exec::View<const Index>(ps_.template get<Index>(field::material));
    auto face = exec::View<const Index>(ps_.template get<Index>(field::ppe_face));
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    auto vwf = exec::View<const Index>(ps_.template get<Index>(field::water_fixed));
    auto p = exec::View<const Real>(ps_.template get<Real>(field::pressure));
    auto f = ps_.template get<Real>(field::ppe_source);
    auto f0 = exec::View<const Real>(face_f0_.view());
    auto active = exec::View<const Index>(active_.view());
    const detail::WaterTable tab = tab_;
    const Real rho_w = p_.rho_w, gref = p_.g_ref, eta2 = eta2_, norm = norm_;
    const CubicSpline<D> w = w_;
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      f[i] = f0[i];
      if (!active[i] || !face[i] || kind[i] != 0) return;
      const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
      const Real rs = tab.rho_s[mat[i]];
      const DragCoefficients c = drag_coefficients(n[i], rs, rho_w, tab.k[mat[i]], gref, dt);
      const Real M_s = skeleton_part<D>(c, n[i], rs, rho_w, Vec<D>::Zero(), Vec<D>::Zero(), dt).M_s;
      f[i] = f0[i] + face_gradient_term<D>(M_s, wet_pair_gradient<D>(i, r, p, w, eta2, norm),
                                           face_truncation<D>(i, r, w, eta2, norm, vwf[i]));
    });
    exec::fence(Space{});
  }

  /// The rows of the PPE hold only pairs where both particles are wet and free (active) and
  /// closer than the kernel radius: the U list filtered per step (count, scan, fill on the space). Dry particles (supports, tools,
  /// wet = 0) keep an empty row and become isolated Dirichlet rows with p = 0, so they neither
  /// couple to the water nor act as a free surface. linalg's kinds: fluid kind 0 -> interior,
  /// 1 -> dirichlet (value), 2 -> dirichlet (0, isolated).
  void filter_wet_pairs(Index np) {
    const auto& list = ul_.list();
    const auto offs = list.offsets_view();
    const auto nb = list.indices_view();
    auto active = exec::View<const Index>(active_.view());
    const auto mem = Space::memory;
    if (wet_.offsets.size() != np + 1 || wet_.offsets.space() != mem) wet_.offsets = exec::Array<Index>(mem, np + 1, "PPE wet offsets");
    if (count_.size() != np || count_.space() != mem) count_ = exec::Array<Index>(mem, np, "PPE wet count");
    auto cnt = count_.view();
    // Pairs beyond the kernel radius (the Verlet skin) are left out: a row of only such pairs
    // would be an interior row with a zero diagonal; with them out it is empty (Dirichlet 0 below).
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    const Real r2max = w_.radius() * w_.radius();
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      Index c = 0;
      if (active[i])
        for (Index k = offs[i]; k < offs[i + 1]; ++k) c += active[nb[k]] && (x[i] - x[nb[k]]).squaredNorm() < r2max ? 1 : 0;
      cnt[i] = c;
    });
    auto wo = wet_.offsets.view();
    const std::int64_t total = np > 0 ? exec::exclusive_scan(Space{}, exec::View<const Index>(cnt), exec::View<Index>{wo.ptr, np}) : 0;
    const Index tot = Index(total);
    exec::for_each(Space{}, 1, [=] GEOSPH_HD(Index) { wo[np] = tot; });
    if (wet_.indices.size() < tot || wet_.indices.space() != mem)
      wet_.indices = exec::Array<Index>(mem, tot + tot / 4 + 16, "PPE wet indices");
    auto wi = wet_.indices.view();
    auto wo_c = exec::View<const Index>(wo);
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (!active[i]) return;
      Index e = wo_c[i];
      for (Index k = offs[i]; k < offs[i + 1]; ++k)
        if (active[nb[k]] && (x[i] - x[nb[k]]).squaredNorm() < r2max) wi[e++] = nb[k];
    });
    wet_.n = np;
    wet_.entries = total;
  }

  PpeReport solve_ppe(Index np) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    PpeReport rep;
    rep.backend = backend_;
    if (!prepare_rows(np, rep)) return rep;
    assemble_and_solve(np, rep, t0);
    if (p_.cavitation) cavitation_passes(np, rep);
    return rep;
  }

  /// The wet-pair list and the rows' kinds for linalg; p of the Dirichlet rows when there is no
  /// unknown (returns false: nothing to solve).
  bool prepare_rows(Index np, PpeReport& rep) {
    const auto mem = Space::memory;
    filter_wet_pairs(np);
    if (lkind_.size() != np || lkind_.space() != mem) {
      lkind_ = exec::Array<Index>(mem, np, "PPE linalg kind");
      b_ = exec::Array<Real>(mem, np, "PPE rhs");
      flag_ = exec::Array<Index>(mem, np, "PPE flags");
    }
    auto kind_w = ps_.template get<Index>(field::ppe_kind);
    auto val = ps_.template get<Real>(field::ppe_value);
    auto cnt = exec::View<const Index>(count_.view());
    // A wet unknown without wet neighbours (a detached particle) has an empty row: p = 0 there.
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (kind_w[i] == 0 && cnt[i] == 0) {
        kind_w[i] = 1;
        val[i] = 0;
      }
    });
    rep.floating = pin_floating_components(np);
    // On ranks: the rows made Dirichlet (detached, floating) on their owners; the assembly
    // eliminates Dirichlet columns with their values.
    refresh_ghosts({field::ppe_kind, field::ppe_value});
    auto kind = exec::View<const Index>(kind_w);
    auto lk = lkind_.view();
    auto fl = flag_.view();
    auto p = ps_.template get<Real>(field::pressure);
    const bool warm = p_.ppe.warm_start;
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      lk[i] = kind[i] == 0 ? Index(linalg::BoundaryKind::interior) : Index(linalg::BoundaryKind::dirichlet);
      if (kind[i] == 2) val[i] = 0;
      fl[i] = kind[i] == 0 ? 1 : 0;
      if (!warm && kind[i] == 0) p[i] = 0;
    });
    rep.unknowns = count_owned(fl);
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) { fl[i] = kind[i] == 1 ? 1 : 0; });
    rep.dirichlet = count_owned(fl);
    if (rep.unknowns == 0) {
      exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) { p[i] = kind[i] == 1 ? val[i] : Real(0); });
      rep.converged = true;
      return false;
    }
    return true;
  }

  /// Unknown rows in a component of the wet-pair graph that holds no Dirichlet row make the PPE
  /// singular: the Laplacian fixes their pressure only up to a constant, and PCG drifts along it
  /// (the drained Selborne failure: a lump of a few particles of the breaking mass, each passing
  /// the free-surface test, reached p = 2.6e9 and PETSc stopped on an indefinite matrix). Such a
  /// lump is surrounded by air or dry bodies, so it is held at p = 0 like a detached particle.
  /// Components of the wet-pair graph by nbr::label_components (core/neighbours/components.hpp:
  /// Dirichlet rows carry label -1, "grounded"); returns the rows held. At the fixed point every
  /// row of a grounded component is -1 and every row of a floating one holds the component's least
  /// index.
  Index pin_floating_components(Index np) {
    const auto mem = Space::memory;
    if (lab_.size() != np || lab_.space() != mem) {
      lab_ = exec::Array<Index>(mem, np, "PPE component label");
      parent_ = exec::Array<Index>(mem, np + 1, "PPE components' union-find parents");
    }
    auto kind_w = ps_.template get<Index>(field::ppe_kind);
    auto val = ps_.template get<Real>(field::ppe_value);
    auto kind = exec::View<const Index>(kind_w);
    const auto offs = wet_.offsets.view();
    const auto nb = wet_.indices.view();
    auto lab = lab_.view();
    auto parent = parent_.view();
    auto fl = flag_.view();
    // A row that exchanges with the outside (an impermeable face, E > 0) grounds its component.
    auto E = exec::View<const Real>(ps_.template get<Real>(field::ppe_exchange));
    if (halo_) {
      propagate_labels_over_ranks(np);
    } else {
      exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) { lab[i] = kind[i] == 0 && !(E[i] > 0) ? i : Index(-1); });
      nbr::label_components(Space{}, np, offs, nb, lab, parent);
    }
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      fl[i] = lab[i] >= 0 ? 1 : 0;
      if (fl[i]) {
        kind_w[i] = 1;
        val[i] = 0;
      }
    });
    return count_owned(fl);
  }

  /// pin_floating_components on ranks (host memory; set_halo refuses a GPU space): labels are the
  /// rows' global numbers (-1 grounded), so that a component's label is the same wherever its rows
  /// are. Each round propagates the least label through the rank's wet list to its local fixed
  /// point (in-place sweeps), gives the ghosts their owners' labels and asks over the ranks
  /// whether an owned label changed; at the global fixed point every row of a grounded component
  /// is -1 and every row of a floating one holds the component's least global number, the labels
  /// one rank finds with the global numbers (one rank: the same numbers).
  void propagate_labels_over_ranks(Index np) {
    const Index* kind = ps_.template get<Index>(field::ppe_kind).data();
    const Real* E = ps_.template get<Real>(field::ppe_exchange).data();
    const Index* offs = wet_.offsets.data();
    const Index* nb = wet_.indices.data();
    const Index* gnum = global_.data();
    Index* lab = lab_.data();
    const Index owned = halo_->owned();
    for (Index i = 0; i < np; ++i) lab[i] = i < owned && kind[i] == 0 && !(E[i] > 0) ? gnum[i] : Index(-1);
    halo_->refresh(lab, sizeof(Index));
    for (;;) {
      double changed = 0;
      for (bool sweep = true; sweep;) {  // forward and backward in-place sweeps to the local fixed point
        sweep = false;
        for (int dir = 0; dir < 2; ++dir)
          for (Index n = 0; n < np; ++n) {
            const Index i = dir == 0 ? n : np - 1 - n;
            Index m = lab[i];
            if (m < 0) continue;
            for (Index k = offs[i]; k < offs[i + 1]; ++k) m = lab[nb[k]] < m ? lab[nb[k]] : m;
            if (m != lab[i]) {
              lab[i] = m;
              sweep = true;
              if (i < owned) changed += 1;
            }
          }
      }
      halo_->refresh(lab, sizeof(Index));
      if (halo_->sum(changed) == 0) break;
    }
  }

  // ---- ranks (set_halo; docs/parallel.md, "The water on ranks") ----
  void set_halo(HaloExchange* halo) override {
    if (halo) {
      if (Space::memory != exec::MemorySpace::host)
        throw std::logic_error("water: ranks on a GPU space are not built yet (docs/parallel.md)");
      // Decided over the ranks: a rank refusing alone would leave the others waiting.
      if (halo->max(halo->local() != ps_.size() ? 1.0 : 0.0) > 0)
        throw CollectiveRefusal("water: a halo whose owned + ghosts differ from the particle set's size (here " +
                                    std::to_string(halo->owned()) + " + " + std::to_string(halo->local() - halo->owned()) +
                                    " for " + std::to_string(ps_.size()) + ")");
      if (halo->max(halo->reach() < w_.radius() ? 1.0 : 0.0) > 0)
        throw CollectiveRefusal("water: a halo reaching " + std::to_string(halo->reach()) + " m beyond the box, less than the kernel's " +
                                    std::to_string(w_.radius()) + " m");
      // Impermeable faces: the face rows' terms are each row's own (its truncation, source and
      // exchange) or read the neighbours' p (the fixed-point passes; p is refreshed after every
      // solve), so they run on ranks as on one; but every rank takes the same number of solves a
      // step (face_passes where any rank has a face), so whether faces exist is agreed.
      sealed_any_ = halo->max(sealed_any_ ? 1.0 : 0.0) > 0;
      const int ranks = int(halo->sum(1.0));
      if (ranks > 1 && !solver_->distributed())
        throw CollectiveRefusal("water: the PPE solver '" + backend_ + "' does not run on ranks (" + std::to_string(ranks) +
                                    " here): water.ppe.solver = \"petsc\" or \"hypre\" (docs/parallel.md)");
      // The PPE's rows: every local particle is a row (dry ones isolated Dirichlet rows), rank r's
      // owned particles numbered after those of ranks 0 .. r-1; a ghost gets its owner's number.
      const std::int64_t first = halo->sum_before(std::int64_t(halo->owned()));
      const double total = halo->sum(double(halo->owned()));
      if (total >= 2147483647.0) throw std::invalid_argument("water: more PPE rows than 32-bit global indices hold");
      part_ = linalg::RowPartition{linalg::GlobalIndex(first), halo->owned(), linalg::GlobalIndex(total), int(halo->sum_before(1)), ranks};
      global_ = exec::Array<Index>(exec::MemorySpace::host, ps_.size(), "PPE global row of each local particle");
      for (Index i = 0; i < ps_.size(); ++i) global_.data()[i] = i < halo->owned() ? Index(first + i) : Index(-1);
      halo->refresh(global_.data(), sizeof(Index));
      global_cols_.assign(global_.data(), global_.data() + ps_.size());
      x_halo_ = exec::Array<Vec<D>>(exec::MemorySpace::host, ps_.size(), "water x at set_halo");
      exec::copy_bytes(exec::MemorySpace::host, x_halo_.data(), Space::memory, ps_.raw(geosph::field::position).reals.data(),
                       sizeof(Vec<D>) * std::size_t(ps_.size()));
    }
    halo_ = halo;
    // The state the passes read from neighbours before they write it: v_w (the predictor), p.
    refresh_ghosts({field::water_velocity, field::pressure});
  }

  /// The U list of an owned particle must find every particle within the kernel's radius among
  /// the local ones: the ghosts were chosen by the positions at the decomposition within reach()
  /// of the box, so that holds while radius + 2 (the largest motion since set_halo) <= reach().
  /// Past that the run stops, on every rank alike.
  void check_halo_covers_neighbours() {
    const Vec<D>* x = ps_.template get<Vec<D>>(geosph::field::position).data();
    const Vec<D>* x0 = x_halo_.data();
    double moved = 0;
    for (Index i = 0; i < halo_->owned(); ++i) moved = std::max(moved, double((x[i] - x0[i]).norm()));
    moved = halo_->max(moved);
    if (double(w_.radius()) + 2 * moved > double(halo_->reach()))
      throw CollectiveError("water: on ranks a particle has moved " + std::to_string(moved) + " m since the halo was planned; the " +
                               "pore water needs the kernel radius (" + std::to_string(w_.radius()) + " m) plus twice that within the "
                               "halo's reach (" + std::to_string(halo_->reach()) + " m): rebalance or plan the halo wider (docs/parallel.md)");
  }

  /// Copies the owners' values of the named fields into the ghosts (on ranks; nothing on one).
  void refresh_ghosts(std::initializer_list<const char*> names) { refresh_fields<D>(halo_, ps_, names); }

  /// Nonzero flags over the owned particles and the ranks (all particles on one rank).
  Index count_owned(exec::View<Index> fl) {
    if (!halo_) return Index(exec::count_nonzero(Space{}, exec::View<const Index>(fl)));
    const double c = halo_->owned() > 0 ? double(exec::count_nonzero(Space{}, exec::View<const Index>{fl.data(), halo_->owned()})) : 0.0;
    return Index(halo_->sum(c));
  }

  void cavitation_passes(Index np, PpeReport& rep) {
    using clock = std::chrono::steady_clock;
    auto kind_w = ps_.template get<Index>(field::ppe_kind);
    auto val = ps_.template get<Real>(field::ppe_value);
    auto kind = exec::View<const Index>(kind_w);
    auto lk = lkind_.view();
    auto fl = flag_.view();
    auto p = ps_.template get<Real>(field::pressure);
    // Cavitation limit (WaterParams::cavitation_pressure): water cannot carry a gauge pressure
    // below about -100 kPa. Unknown rows whose solution fell below the limit become Dirichlet rows
    // at the limit and the system is solved again (an active set that only grows within the step;
    // a few passes: each releases suction around the rows it fixes). docs/fluid.md, "Cavitation".
    const Real pc = p_.cavitation_pressure;
    for (int pass = 0; pass < p_.cavitation_passes; ++pass) {
      exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) { fl[i] = kind[i] == 0 && p[i] < pc ? 1 : 0; });
      // (on ranks the count over the ranks' owned rows, so that every rank takes the same passes;
      // a ghost decides as its owner does: its p is the owner's, refreshed after every solve)
      const Index nc = count_owned(fl);
      if (nc == 0) break;
      exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
        if (!fl[i]) return;
        kind_w[i] = 1;
        val[i] = pc;
        lk[i] = Index(linalg::BoundaryKind::dirichlet);
      });
      rep.cavitated += nc;
      rep.unknowns -= nc;
      rep.dirichlet += nc;
      const int its = rep.iterations;
      const bool setup = rep.setup_done;
      const double as = rep.assembly_seconds, ss = rep.setup_seconds, so = rep.solve_seconds;
      // New Dirichlet rows: a hierarchy kept from before them (setup_interval) made PCG report an
      // indefinite preconditioner in the Selborne failure; rebuild it for this matrix.
      solver_->invalidate_setup();
      assemble_and_solve(np, rep, clock::now());
      rep.setup_done = rep.setup_done || setup;
      rep.iterations += its;
      rep.assembly_seconds += as;
      rep.setup_seconds += ss;
      rep.solve_seconds += so;
      if (rep.unknowns == 0) break;
    }
  }

  /// linalg's Laplacian over the wet pairs with the current kinds into sys_ (the approximate
  /// projection's matrix; the exact projection's stabilisation and preconditioner).
  void assemble_laplacian() {
    auto val = exec::View<const Real>(ps_.template get<Real>(field::ppe_value));
    auto lk = exec::View<const Index>(lkind_.view());
    linalg::LaplacianInputs<D> in;
    in.x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    in.volume = exec::View<const Real>(ps_.template get<Real>(field::volume));
    in.kappa = exec::View<const Real>(ps_.template get<Real>(field::ppe_diffusivity));
    in.kind = lk;
    in.dirichlet_value = exec::View<const Real>(val);
    in.exchange = exec::View<const Real>(ps_.template get<Real>(field::ppe_exchange));
    in.neighbours = &wet_;
    in.kernel = w_;
    in.eta_factor = p_.eta_factor;
    in.form = linalg::LaplacianForm::morris_lattice_normalised;
    in.spacing = p_.spacing;
    linalg::assemble_laplacian<D>(Space{}, in, sys_);
  }

  /// Assemble the Laplacian over the wet pairs with the current kinds, solve into the pressure
  /// field (warm start), write the Dirichlet rows exactly; fills rep's solve fields.
  void assemble_and_solve(Index np, PpeReport& rep, std::chrono::steady_clock::time_point t0) {
    using clock = std::chrono::steady_clock;
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    auto val = exec::View<const Real>(ps_.template get<Real>(field::ppe_value));
    auto p = ps_.template get<Real>(field::pressure);
    assemble_laplacian();
    linalg::build_rhs(Space{}, sys_, exec::View<const Real>(ps_.template get<Real>(field::ppe_source)), b_.view());
    // The warm start takes the Dirichlet values exactly: a row held at a new value (a zone step, a
    // row just held at the cavitation pressure, MPa below its old p) would otherwise start PCG with
    // a residual 1e5 x |b| and trip PETSc's divergence test at iteration 0 (seen in Selborne).
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (kind[i] != 0) p[i] = kind[i] == 1 ? val[i] : Real(0);
    });
    exec::fence(Space{});
    const auto t1 = clock::now();
    linalg::SolveReport r;
    if (!halo_) {
      solver_->set_matrix(sys_.A);
      r = solver_->solve(b_, ps_.raw(field::pressure).reals);
    } else {
      // On ranks: the owned rows with global columns (the ghosts' rows, over cut neighbourhoods,
      // dropped), the owned part of b and of p (the warm start); p's ghosts from their owners.
      const Index owned = halo_->owned();
      const linalg::CsrMatrix A = linalg::owned_rows(sys_.A, owned, global_cols_, part_);
      if (bo_.size() != owned) {
        bo_ = exec::Array<Real>(exec::MemorySpace::host, owned, "PPE rhs (owned rows)");
        po_ = exec::Array<Real>(exec::MemorySpace::host, owned, "PPE p (owned rows)");
      }
      Real* pp = ps_.template get<Real>(field::pressure).data();
      std::copy(b_.data(), b_.data() + owned, bo_.data());
      std::copy(pp, pp + owned, po_.data());
      solver_->set_matrix(A);
      r = solver_->solve(bo_, po_);
      std::copy(po_.data(), po_.data() + owned, pp);
      refresh_ghosts({field::pressure});
    }
    const auto t2 = clock::now();
    rep.iterations = r.iterations;
    rep.relative_residual = r.relative_residual();
    rep.converged = r.converged;
    rep.setup_done = r.setup_done;
    rep.assembly_seconds = std::chrono::duration<double>(t1 - t0).count();
    rep.setup_seconds = r.setup_seconds;
    rep.solve_seconds = std::chrono::duration<double>(t2 - t1).count() - r.setup_seconds;
    // Dirichlet rows hold g to the solver tolerance: set them exactly (dry rows 0).
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (kind[i] != 0) p[i] = kind[i] == 1 ? val[i] : Real(0);
    });
  }

  // ---- exact projection (WaterParams::projection = exact; docs/fluid.md, "Exact projection") ----
  // On the unknown rows u, with A = G^T V K G (symmetric, positive semi-definite) and G the
  // corrected gradient over the wet pairs (the corrector's, at every wet row):
  //   (A + beta A_L) p_u = G^T V (q* - K G p_D) + beta A_L p_u^old,
  // i.e. D q^{n+1} = beta (L/V)(p - p_old) with D = -V^-1 G^T V, the divergence adjoint to G (its
  // sum form). A_L is linalg's compact Laplacian (SPD, Dirichlet columns eliminated): it holds the
  // modes G does not see (a checkerboard). The adjoint pair makes the projection orthogonal, hence
  // stable; a consistent (trace-form) D with the same G made an oblique projection whose steps
  // grew without bound (measured, docs/fluid.md). Flexible CG (Notay 2000, truncation 1),
  // preconditioned by a loose AMG-PCG solve of A_L z = r (a variable preconditioner).

  /// exw_ = V (s q* - K G d) at every active particle (G with the corrections in exL_).
  void exact_flux(exec::View<const Real> d, Real s) {
    const auto offs = wet_.offsets.view();
    const auto nb = wet_.indices.view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto K = exec::View<const Real>(ps_.template get<Real>(field::ppe_diffusivity));
    auto q = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::ppe_flux));
    auto L = exec::View<const Mat<D>>(exL_.view());
    auto wv = exw_.view();
    auto active = exec::View<const Index>(active_.view());
    const CubicSpline<D> w = w_;
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      if (!active[i]) {
        wv[i] = Vec<D>::Zero();
        return;
      }
      const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
      wv[i] = V[i] * (s * q[i] - K[i] * wet_scalar_gradient<D>(i, r, d, L[i], w));
    });
    // On ranks: G^T w reads w of the neighbours; a ghost's own is over a cut neighbourhood.
    if (halo_) halo_->refresh(exw_.data(), sizeof(Vec<D>), Space::memory);
  }

  /// y = sign G^T exw_ + beta A_L d on the unknown rows, 0 elsewhere (beta = 0: no A_L term).
  void exact_adjoint(Real sign, exec::View<const Real> d, Real beta, exec::View<Real> y) {
    const auto offs = wet_.offsets.view();
    const auto nb = wet_.indices.view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    auto L = exec::View<const Mat<D>>(exL_.view());
    auto wv = exec::View<const Vec<D>>(exw_.view());
    auto ao = exec::View<const Index>(sys_.A.offsets.view());
    auto ac = exec::View<const linalg::GlobalIndex>(sys_.A.cols.view());
    auto av = exec::View<const Real>(sys_.A.values.view());
    const CubicSpline<D> w = w_;
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      if (kind[i] != 0) {
        y[i] = 0;
        return;
      }
      Real s = 0;
      for (Index k = offs[i]; k < offs[i + 1]; ++k) {
        const Index j = nb[k];
        s += corrected_gradient_adjoint_term<D>(V[i], V[j], L[i], L[j], w.gradient(x[i] - x[j]), wv[i], wv[j]);
      }
      s *= sign;
      if (beta != 0)
        for (Index k = ao[i]; k < ao[i + 1]; ++k) s += beta * av[k] * d[ac[k]];
      y[i] = s;
    });
  }

  /// y = (A + beta A_L) d. On ranks the flexible CG's vectors hold their owners' values on the
  /// owned rows only: d's ghosts are refreshed (in a copy) before the operator reads them.
  void exact_apply(exec::View<const Real> d, exec::View<Real> y) {
    exec::View<const Real> dl = d;
    if (halo_) {
      std::copy(d.data(), d.data() + ps_.size(), exdd_.data());
      halo_->refresh(exdd_.data(), sizeof(Real), Space::memory);
      dl = exec::View<const Real>(exdd_.view());
    }
    exact_flux(dl, 0);
    exact_adjoint(-1, dl, p_.projection_stabilisation, y);
  }

  /// z = (approximately) A_L^-1 r: the inner AMG-PCG from z = 0 to projection_inner_rtol.
  void exact_precondition(PpeReport& rep) {
    auto z = fcg_.z.view();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { z[i] = 0; });
    linalg::SolveReport ir;
    if (!halo_) {
      ir = inner_->solve(fcg_.r, fcg_.z);
    } else {
      // On ranks: the distributed solve of the owned rows (the matrix set in solve_exact_projection)
      const Index owned = halo_->owned();
      std::copy(fcg_.r.data(), fcg_.r.data() + owned, ibo_.data());
      std::fill(ipo_.data(), ipo_.data() + owned, Real(0));
      ir = inner_->solve(ibo_, ipo_);
      std::copy(ipo_.data(), ipo_.data() + owned, fcg_.z.data());
    }
    rep.iterations += ir.iterations;
    rep.setup_done = rep.setup_done || ir.setup_done;
    rep.setup_seconds += ir.setup_seconds;
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      if (kind[i] != 0) z[i] = 0;
    });
  }

  PpeReport solve_exact_projection(Index np) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    PpeReport rep;
    rep.backend = backend_ + " (exact projection, FCG)";
    if (!prepare_rows(np, rep)) return rep;
    const auto mem = Space::memory;
    if (exL_.size() != np || exL_.space() != mem) {
      exL_ = exec::Array<Mat<D>>(mem, np, "exact projection L");
      exw_ = exec::Array<Vec<D>>(mem, np, "exact projection flux");
      exd_ = exec::Array<Real>(mem, np, "exact projection Dirichlet values");
    }
    if (halo_ && exdd_.size() != np) exdd_ = exec::Array<Real>(mem, np, "exact projection direction with its ghosts");
    if (halo_ && ibo_.size() != halo_->owned()) {
      ibo_ = exec::Array<Real>(exec::MemorySpace::host, halo_->owned(), "exact projection inner rhs (owned rows)");
      ipo_ = exec::Array<Real>(exec::MemorySpace::host, halo_->owned(), "exact projection inner solution (owned rows)");
    }
    fcg_.resize(mem, np);
    assemble_laplacian();
    auto kind = exec::View<const Index>(ps_.template get<Index>(field::ppe_kind));
    auto val = exec::View<const Real>(ps_.template get<Real>(field::ppe_value));
    auto p = ps_.template get<Real>(field::pressure);
    auto pc = exec::View<const Real>(p);
    const auto offs = wet_.offsets.view();
    const auto nb = wet_.indices.view();
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto V = exec::View<const Real>(ps_.template get<Real>(field::volume));
    auto active = exec::View<const Index>(active_.view());
    auto Lw = exL_.view();
    const CubicSpline<D> w = w_;
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, V, active};
      Lw[i] = active[i] ? wet_correction<D>(i, r, w) : Mat<D>::Identity();
    });
    // On ranks: G^T reads L of the neighbours (their owners', over complete neighbourhoods).
    if (halo_) halo_->refresh(exL_.data(), sizeof(Mat<D>), Space::memory);
    auto d = exd_.view();
    auto bv = b_.view();
    const Real beta = p_.projection_stabilisation;
    // b = G^T V (q* - K G p_D) + beta A_L p_u^old: d holds p_D (Dirichlet values, 0 on unknowns),
    // the unknowns of p the old p (the warm start and p_old).
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      d[i] = kind[i] == 1 ? val[i] : Real(0);
      if (kind[i] != 0) p[i] = 0;
    });
    exact_flux(exec::View<const Real>(d), 1);
    exact_adjoint(1, pc, beta, bv);
    exec::fence(Space{});
    const auto t1 = clock::now();
    if (!halo_) inner_->set_matrix(sys_.A);
    else inner_->set_matrix(linalg::owned_rows(sys_.A, halo_->owned(), global_cols_, part_));
    // (A + beta A_L) p_u = b by flexible CG (linalg/flexible_cg.hpp), preconditioned by the inner
    // AMG-PCG on A_L; the rows that are not unknowns (kind != 0) are fixed. On ranks its dot
    // products run over the owned rows and then over the ranks.
    const int max_it = p_.ppe.max_iterations;
    linalg::FcgDots dots;
    if (halo_) {
      dots.rows = halo_->owned();
      dots.context = halo_;
      dots.sum = [](double v, void* h) { return static_cast<HaloExchange*>(h)->sum(v); };
    }
    const linalg::FcgReport fr = linalg::flexible_cg(
        Space{}, np, kind, exec::View<const Real>(bv), p,
        [&](exec::View<const Real> dir, exec::View<Real> y) { exact_apply(dir, y); },
        [&](exec::View<const Real>, exec::View<Real>) { exact_precondition(rep); }, p_.ppe.rtol, p_.ppe.atol, max_it, fcg_, dots);
    const int it = fr.iterations;
    const double bnorm = fr.b_norm, rnorm = fr.residual;
    exec::for_each(Space{}, np, [=] GEOSPH_HD(Index i) {
      if (kind[i] != 0) p[i] = kind[i] == 1 ? val[i] : Real(0);
    });
    refresh_ghosts({field::pressure});  // (on ranks: the corrector reads the neighbours' p)
    const auto t2 = clock::now();
    rep.outer_iterations = it;
    rep.relative_residual = bnorm > 0 ? rnorm / bnorm : rnorm;
    rep.converged = fr.converged;
    rep.assembly_seconds = std::chrono::duration<double>(t1 - t0).count();
    rep.solve_seconds = std::chrono::duration<double>(t2 - t1).count() - rep.setup_seconds;
    // As the approximate path's PoissonSolver does (linalg::SolveError): no step on a PPE that
    // was not solved.
    // (on ranks the residual is the ranks' norm: every rank stops alike, a CollectiveError)
    auto fail = [&](const std::string& m) {
      if (halo_) throw CollectiveError(m);
      throw std::runtime_error(m);
    };
    if (!std::isfinite(rnorm)) fail("water: exact projection: the residual is not finite");
    if (!rep.converged)
      fail("water: exact projection: FCG stopped after " + std::to_string(it) + " iterations at |r|/|b| = " +
           std::to_string(rep.relative_residual) + " (water.ppe.rtol " + std::to_string(p_.ppe.rtol) + ", max_iterations " +
           std::to_string(max_it) + ")");
    return rep;
  }

  void zero_relative_velocity() override {
    auto v = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::velocity));
    auto vw = ps_.template get<Vec<D>>(field::water_velocity);
    auto wet = exec::View<const Index>(ps_.template get<Index>(field::wet));
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { vw[i] = wet[i] ? v[i] : Vec<D>::Zero(); });
    refresh_ghosts({field::water_velocity});  // a ghost's v is its last refresh's, not its owner's now
  }

  std::vector<exec::MemoryPart> memory_use() const override {
    std::vector<exec::MemoryPart> out;
    for (const char* name : {field::wet, field::porosity0, field::porosity, field::water_velocity, field::pressure, field::water_fixed,
                             field::ppe_kind, field::ppe_value, field::water_velocity_star, field::volume, field::velocity_old,
                             field::water_velocity_old, field::ppe_diffusivity, field::ppe_flux, field::ppe_source,
                             field::pressure_gradient, field::ppe_face, field::sealed, field::ppe_exchange}) {
      if (!ps_.has(name)) continue;
      const auto& f = ps_.raw(name);
      out.push_back({"pore water", name, exec::bytes_of(f.reals) + exec::bytes_of(f.indices)});
    }
    out.push_back({"pore water", "U list (Verlet, with its cell list)", ul_.bytes()});
    out.push_back({"pore water", "active and Dirichlet flags, face sources",
                   exec::bytes_of(active_) + exec::bytes_of(dirichlet_) + exec::bytes_of(face_f0_)});
    out.push_back({"PPE", "wet list", wet_.bytes()});
    out.push_back({"PPE", "matrix and assembly arrays", sys_.bytes()});
    out.push_back({"PPE", "rows: counts, kinds, flags, labels, rhs",
                   exec::bytes_of(count_) + exec::bytes_of(lkind_) + exec::bytes_of(flag_) + exec::bytes_of(lab_) + exec::bytes_of(parent_) +
                       exec::bytes_of(b_)});
    const std::size_t exact = exec::bytes_of(exL_) + exec::bytes_of(exw_) + exec::bytes_of(exd_) + fcg_.bytes() +
                              exec::bytes_of(exdd_) + exec::bytes_of(ibo_) + exec::bytes_of(ipo_);
    if (exact > 0) out.push_back({"PPE", "exact projection: L, fluxes, FCG vectors", exact});
    return out;
  }

 private:
  ParticleSet<D>& ps_;
  WaterParams<D> p_;
  CubicSpline<D> w_;
  nbr::VerletList<D> ul_;
  exec::Array<Index> active_;
  exec::Array<Index> dirichlet_;  // begin_step: 1 on a Dirichlet row, counted into surface_
  detail::WaterTable tab_;
  detail::ZoneTable<D> zones_;
  bool sealed_any_ = false;  // some wet particle is sealed (set at construction)
  exec::Array<Real> face_f0_;  // the face rows' source without the pair-gradient term (one step)
  Real eta2_ = 0, norm_ = 1;
  Index surface_ = 0;
  // PPE (linalg)
  std::string backend_;
  std::unique_ptr<linalg::PoissonSolver> solver_;
  std::unique_ptr<linalg::PoissonSolver> inner_;  // exact projection: the preconditioner's solve
  exec::Array<Real> exdd_, ibo_, ipo_;             // exact projection on ranks: d with ghosts, inner owned rows
  exec::Array<Mat<D>> exL_;
  exec::Array<Vec<D>> exw_;
  exec::Array<Real> exd_;      // exact projection: the Dirichlet values p_D of the source
  linalg::FcgWork fcg_;        // exact projection: the flexible CG's vectors
  nbr::NeighbourList wet_;
  exec::Array<Index> count_, lkind_, flag_, lab_, parent_;
  exec::Array<Real> b_;
  linalg::PoissonSystem sys_;
  // ranks (set_halo)
  HaloExchange* halo_ = nullptr;
  linalg::RowPartition part_;
  exec::Array<Index> global_;                        // the PPE's global row of each local particle
  std::vector<linalg::GlobalIndex> global_cols_;     // the same, as owned_rows takes it
  exec::Array<Real> bo_, po_;                        // b and p on the owned rows
  exec::Array<Vec<D>> x_halo_;                       // positions at set_halo
};

template <int D, class Space>
class PressureForceImpl final : public PressureForce<D> {
 public:
  PressureForceImpl(ParticleSet<D>& ps, Real spacing, Real radius_factor)
      : ps_(ps), w_(CubicSpline<D>::from_spacing(spacing, radius_factor)), ul_(w_.radius(), Real(0.25) * spacing),
        active_(Space::memory, ps.size(), "pressure-force active") {
    for (const char* f : {field::deformation_gradient, field::kinematic, field::wet, field::pressure})
      if (!ps.has(f)) throw std::invalid_argument(std::string("pressure force: the particle set has no field '") + f + "'");
    if (!ps.has(field::volume)) ps.template add<Real>(field::volume);
    if (!ps.has(field::pressure_gradient)) ps.template add<Vec<D>>(field::pressure_gradient);
    if (!ps.has(field::external_force)) ps.template add<Vec<D>>(field::external_force);
  }

  void apply(bool given) override {
    auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    auto F = exec::View<const Mat<D>>(ps_.template get<Mat<D>>(field::deformation_gradient));
    auto V0 = exec::View<const Real>(ps_.template get<Real>(geosph::field::ref_volume));
    auto wet = exec::View<const Index>(ps_.template get<Index>(field::wet));
    auto kin = exec::View<const Index>(ps_.template get<Index>(field::kinematic));
    auto p = exec::View<const Real>(ps_.template get<Real>(field::pressure));
    auto V = ps_.template get<Real>(field::volume);
    auto gp = ps_.template get<Vec<D>>(field::pressure_gradient);
    auto fe = ps_.template get<Vec<D>>(field::external_force);
    auto active = active_.view();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      const Real J = math::det<D>(F[i]);
      V[i] = V0[i] * (J > 0 ? J : Real(1));
      active[i] = wet[i] && kin[i] == 0 ? 1 : 0;
    });
    if (!given) ul_.update(Space{}, x, nbr::AllPairs{});
    const auto offs = given ? exec::View<const Index>{} : ul_.list().offsets_view();
    const auto nb = given ? exec::View<const Index>{} : ul_.list().indices_view();
    const CubicSpline<D> w = w_;
    auto act = exec::View<const Index>(active);
    auto Vc = exec::View<const Real>(V);
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      if (!act[i]) {
        fe[i] = Vec<D>::Zero();
        return;
      }
      if (!given) {
        const WetRow<D> r{nb.data(), offs[i], offs[i + 1], x, Vc, act};
        gp[i] = wet_scalar_gradient<D>(i, r, p, wet_correction<D>(i, r, w), w);
      }
      fe[i] = -Vc[i] * gp[i];
    });
  }

 private:
  ParticleSet<D>& ps_;
  CubicSpline<D> w_;
  nbr::VerletList<D> ul_;
  exec::Array<Index> active_;
};

template <int D, class Space>
std::unique_ptr<PoreWater<D>> make_pore_water(ParticleSet<D>& ps, const WaterParams<D>& params) {
  return std::make_unique<UwpWater<D, Space>>(ps, params);
}
template <int D, class Space>
std::unique_ptr<PressureForce<D>> make_pressure_force(ParticleSet<D>& ps, Real spacing, Real radius_factor) {
  return std::make_unique<PressureForceImpl<D, Space>>(ps, spacing, radius_factor);
}

}  // namespace geosph::fluid

#define GEOSPH_INSTANTIATE_WATER(SPACE, D)                                                                   \
  template std::unique_ptr<geosph::fluid::PoreWater<D>> geosph::fluid::make_pore_water<D, SPACE>(             \
      geosph::ParticleSet<D>&, const geosph::fluid::WaterParams<D>&);                                       \
  template std::unique_ptr<geosph::fluid::PressureForce<D>> geosph::fluid::make_pressure_force<D, SPACE>(    \
      geosph::ParticleSet<D>&, geosph::Real, geosph::Real);
