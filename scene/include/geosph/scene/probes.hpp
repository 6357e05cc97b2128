#pragma once
// The probes.csv columns every case with a solid writes, dry or wet (docs/case-file.md "Probes"):
// strain energy, momentum, each tool's force and travel, each surface load's resultant, each
// region probe's means, and the extra fields of each point probe. All device reductions or
// single-element copies: a probe row never copies the particle set to the host.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

namespace geosph::scene {

/// One element of a particle field, copied from wherever the set lives (a probe reads a few
/// particles, never the whole set).
template <class T, int D>
T element_of(const ParticleSet<D>& ps, const char* name, Index i) {
  T out{};
  const auto v = ps.template get<T>(name);
  exec::copy_bytes(exec::MemorySpace::host, &out, ps.space(), v.data() + i, sizeof(T));
  return out;
}

inline const char* const probe_axis[] = {"x", "y", "z"};

/// Scene-wide columns: strain_energy, momentum_*, <tool>_f*, <tool>_u*, <load>_f*, and per region
/// probe <name>_mean_u*, _mean_s**, _mean_eps_p, _mean_v* (and _mean_p where the scene has pore
/// water: `region_fields` names the scalar fields averaged besides the solid's).
template <int D>
struct SceneProbes {
  std::vector<std::pair<std::string, Index>> tools;  // name, body id
  std::vector<std::string> load_names;                // surface load k
  std::vector<std::string> region_names;              // region probe k (bit k of probe_regions)
  std::vector<std::pair<std::string, std::string>> region_fields;  // column suffix, Real field

  void columns(std::vector<std::string>& cols) const {
    cols.push_back("strain_energy");
    for (int k = 0; k < D; ++k) cols.push_back(std::string("momentum_") + probe_axis[k]);
    for (const auto& t : tools)
      for (int k = 0; k < D; ++k) cols.push_back(t.first + "_f" + probe_axis[k]);
    for (const auto& t : tools)
      for (int k = 0; k < D; ++k) cols.push_back(t.first + "_u" + probe_axis[k]);
    for (const auto& n : load_names)
      for (int k = 0; k < D; ++k) cols.push_back(n + "_f" + probe_axis[k]);
    for (const auto& n : region_names) {
      for (int k = 0; k < D; ++k) cols.push_back(n + "_mean_u" + probe_axis[k]);
      for (int k = 0; k < D; ++k) cols.push_back(n + "_mean_s" + probe_axis[k] + probe_axis[k]);
      cols.push_back(n + "_mean_eps_p");
      for (int k = 0; k < D; ++k) cols.push_back(n + "_mean_v" + probe_axis[k]);
      for (const auto& f : region_fields) cols.push_back(n + "_mean_" + f.first);
    }
  }

  void values(solid::SolidStepper<D>& s, std::vector<double>& v) const {
    v.push_back(s.strain_energy());
    const Vec<D> p = s.momentum();
    for (int k = 0; k < D; ++k) v.push_back(double(p[k]));
    for (const auto& t : tools) {
      const auto f = s.body_force(t.second);
      for (int k = 0; k < D; ++k) v.push_back(double(f[k]));
    }
    for (const auto& t : tools) {
      const auto u = s.body_displacement(t.second);
      for (int k = 0; k < D; ++k) v.push_back(double(u[k]));
    }
    for (std::size_t l = 0; l < load_names.size(); ++l) {
      const auto f = s.surface_load_force(Index(l));
      for (int k = 0; k < D; ++k) v.push_back(double(f[k]));
    }
    for (std::size_t r = 0; r < region_names.size(); ++r) {
      const auto m = s.region_mean(Index(r));
      for (int k = 0; k < 3 * D + 1; ++k) v.push_back(m[std::size_t(k)]);
      for (const auto& f : region_fields) v.push_back(s.region_field_mean(Index(r), f.second));
    }
  }
};

/// The extra `fields` of point probes, read at each probe's particle: NAME_FIELD, NAME_FIELD_x,
/// NAME_FIELD_xy (row-major). A probe whose particle is gone (index < 0: excavated) reads NaN.
template <int D>
struct PointProbeFields {
  std::vector<std::string> names;
  std::vector<std::vector<FieldInfo>> fields;  // per probe

  void columns(std::vector<std::string>& cols) const {
    for (std::size_t p = 0; p < names.size(); ++p)
      for (const auto& f : fields[p]) {
        const auto& n = names[p];
        if (f.components == 1) cols.push_back(n + "_" + f.name);
        else if (f.components == D) for (int a = 0; a < D; ++a) cols.push_back(n + "_" + f.name + "_" + probe_axis[a]);
        else for (int a = 0; a < D; ++a) for (int b = 0; b < D; ++b) cols.push_back(n + "_" + f.name + "_" + probe_axis[a] + probe_axis[b]);
      }
  }

  void values(const ParticleSet<D>& ps, const std::vector<Index>& index, std::vector<double>& v) const {
    for (std::size_t p = 0; p < names.size(); ++p)
      for (const auto& f : fields[p]) {
        const Index i = index[p];
        const int n = f.type == FieldType::index ? 1 : f.components;
        if (i < 0) {
          for (int k = 0; k < n; ++k) v.push_back(std::nan(""));
        } else if (f.type == FieldType::index) {
          v.push_back(double(element_of<Index, D>(ps, f.name.c_str(), i)));
        } else if (f.components == 1) {
          v.push_back(double(element_of<Real, D>(ps, f.name.c_str(), i)));
        } else if (f.components == D) {
          const Vec<D> e = element_of<Vec<D>, D>(ps, f.name.c_str(), i);
          for (int a = 0; a < D; ++a) v.push_back(double(e[a]));
        } else {
          const Mat<D> e = element_of<Mat<D>, D>(ps, f.name.c_str(), i);
          for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b) v.push_back(double(e(a, b)));
        }
      }
  }
};

/// Point probes ([[probes]], docs/case-file.md "Probes"), read at each probe's particle (a few
/// single-element copies, wherever the set lives). Dry: NAME_ux, _uy(, _uz) (u = x - X) and NAME_sxx,
/// _syy(, _szz) (Cauchy sigma = tau / J). With pore water: NAME_p, then NAME_sxx_eff, _syy_eff(,
/// _szz_eff) (the effective Cauchy stress: the skeleton's tau / J), then NAME_ux, _uy(, _uz): every
/// axis, as dry (before the twenty-third session a 3D water case wrote the first and the last
/// axis under the names _sxx/_syy and _ux/_uy, so its _uy was u_z: wrong for a 3D slope with y
/// vertical). The stress reads NaN at a particle with J <= 0. Then each probe's extra `fields`.
/// A probe whose particle is gone (index < 0: excavated) reads NaN.
template <int D>
struct PointProbes {
  std::vector<std::string> names;
  std::vector<Index> index;  // particle of each probe (-1: excavated)
  bool water = false;
  PointProbeFields<D> fields;

  void columns(std::vector<std::string>& cols) const {
    for (const auto& n : names) fixed_columns(n, cols);
    fields.columns(cols);
  }

  /// The columns that read NaN by design now (their particle was excavated).
  std::vector<std::string> vanished_columns() const {
    std::vector<std::string> cols;
    for (std::size_t p = 0; p < index.size(); ++p) {
      if (index[p] >= 0) continue;
      fixed_columns(names[p], cols);
      if (p < fields.names.size()) PointProbeFields<D>{{fields.names[p]}, {fields.fields[p]}}.columns(cols);
    }
    return cols;
  }

  void values(const ParticleSet<D>& ps, std::vector<double>& v) const {
    for (Index i : index) {
      if (i < 0) {
        for (int k = 0; k < (water ? 1 : 0) + 2 * D; ++k) v.push_back(std::nan(""));
        continue;
      }
      const Vec<D> x = element_of<Vec<D>, D>(ps, field::position, i), X = element_of<Vec<D>, D>(ps, field::ref_position, i);
      const Mat<D> tau = element_of<Mat<D>, D>(ps, solid::field::kirchhoff_stress, i);
      const double J = double(math::det<D>(element_of<Mat<D>, D>(ps, solid::field::deformation_gradient, i)));
      // Cauchy sigma = tau / J; an inverted or collapsed particle (J <= 0) has none: NaN, which
      // the run's watchdog reports (a 0 would pass silently).
      auto sigma = [&](int k) { return J > 0 ? double(tau(k, k)) / J : std::nan(""); };
      if (water) {
        v.push_back(double(element_of<Real, D>(ps, fluid::field::pressure, i)));
        for (int k = 0; k < D; ++k) v.push_back(sigma(k));
        for (int k = 0; k < D; ++k) v.push_back(double(x[k] - X[k]));
      } else {
        for (int k = 0; k < D; ++k) v.push_back(double(x[k] - X[k]));
        for (int k = 0; k < D; ++k) v.push_back(sigma(k));
      }
    }
    fields.values(ps, index, v);
  }

 private:
  void fixed_columns(const std::string& n, std::vector<std::string>& cols) const {
    if (water) {
      cols.push_back(n + "_p");
      for (int k = 0; k < D; ++k) cols.push_back(n + "_s" + probe_axis[k] + probe_axis[k] + "_eff");
      for (int k = 0; k < D; ++k) cols.push_back(n + "_u" + probe_axis[k]);
      return;
    }
    for (int k = 0; k < D; ++k) cols.push_back(n + "_u" + probe_axis[k]);
    for (int k = 0; k < D; ++k) cols.push_back(n + "_s" + probe_axis[k] + probe_axis[k]);
  }
};

}  // namespace geosph::scene
