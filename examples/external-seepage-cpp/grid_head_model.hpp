// GridHeadModel: what another group would bring — a steady groundwater head solver on a grid of its
// own, coupled to geosph's soil through the public interface coupling::PorePressureModel
// (docs/api/seepage.md). It knows nothing of particles but their positions.
//
// div(k grad h) = 0 (one k: lap h = 0) for the head h = y + p / (rho_w g) on a regular grid with
// nodes every `spacing` over x in [0, W], y from y_base up to the water's surface y_s(x), a
// piecewise-linear function given by its vertices:
//   - on the surface, p = 0, i.e. h = y (a Dirichlet condition off the grid lines: Shortley–Weller,
//     the 5-point stencil with the arm to the boundary shortened to its true length);
//   - at the sides x = 0 and x = W, no flow (mirror nodes);
//   - at the base y = y_base, either no flow (mirror nodes) or a given head (the first row held).
// Solved by SOR to a change below 1e-14 of the head range. The pore pressure at a point is
// p = rho_w g (h - y), bilinear between nodes, with its gradient; nodes above the surface hold the
// column's p extended linearly through p = 0 at the surface, so the cells the surface crosses
// interpolate a p that is 0 on the surface and a gradient that continues the one below it.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "geosph/coupling/seepage.hpp"

class GridHeadModel final : public geosph::coupling::PorePressureModel<2> {
 public:
  struct Surface {
    std::vector<double> x, y;  // vertices, x increasing; y_s(x) linear between them
    double operator()(double X) const {
      if (X <= x.front()) return y.front();
      for (std::size_t k = 1; k < x.size(); ++k)
        if (X <= x[k]) return y[k - 1] + (y[k] - y[k - 1]) * (X - x[k - 1]) / (x[k] - x[k - 1]);
      return y.back();
    }
    double top() const { return *std::max_element(y.begin(), y.end()); }
  };

  /// base_head: the head held on the row y = y_base; none: no flow through the base.
  GridHeadModel(double W, double y_base, Surface surface, std::optional<double> base_head, double spacing, double rho_w,
                double g)
      : surface_(std::move(surface)), base_head_(base_head), y0_(y_base), rho_w_(rho_w), g_(g) {
    nx_ = int(std::lround(W / spacing)) + 1;
    dx_ = W / (nx_ - 1);
    ny_ = int(std::ceil((surface_.top() - y0_) / dx_ - 1e-9)) + 3;  // two rows above the highest surface point
    h_.assign(std::size_t(nx_ * ny_), 0.0);
    inside_.assign(h_.size(), 0);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const double ys = surface_(x(i));
        inside_[id(i, j)] = y(j) < ys - 1e-9 * dx_;
        at(i, j) = ys;  // first guess: the surface head, hydrostatic below a flat surface
      }
    if (base_head_)
      for (int i = 0; i < nx_; ++i) at(i, 0) = *base_head_;
    solve();
    extend_above_surface();
  }

  Provides provides() const override { return Provides::pressure_and_gradient; }
  void evaluate(double, const std::vector<geosph::Vec2>& xs, std::vector<geosph::Real>& p,
                std::vector<geosph::Vec2>& grad_p) override {
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const double X = double(xs[k](0)), Y = double(xs[k](1));
      const double fx = std::clamp(X / dx_, 0.0, double(nx_ - 1) - 1e-12), fy = (Y - y0_) / dx_;
      const int i = int(fx), j = std::clamp(int(std::floor(fy)), 0, ny_ - 2);
      const double s = fx - i, t = fy - j;  // t < 0 below the base row: linear extension
      const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
      const double h = (1 - s) * (1 - t) * h00 + s * (1 - t) * h10 + (1 - s) * t * h01 + s * t * h11;
      const double dhdx = ((1 - t) * (h10 - h00) + t * (h11 - h01)) / dx_;
      const double dhdy = ((1 - s) * (h01 - h00) + s * (h11 - h10)) / dx_;
      p[k] = geosph::Real(rho_w_ * g_ * (h - Y));
      grad_p[k] = geosph::Vec2(geosph::Real(rho_w_ * g_ * dhdx), geosph::Real(rho_w_ * g_ * (dhdy - 1)));
    }
  }

  /// The head at a point inside (bilinear), for checks.
  double head_at(double X, double Y) {
    std::vector<geosph::Vec2> xs{geosph::Vec2(geosph::Real(X), geosph::Real(Y))};
    std::vector<geosph::Real> p(1);
    std::vector<geosph::Vec2> gp(1);
    evaluate(0, xs, p, gp);
    return Y + double(p[0]) / (rho_w_ * g_);
  }
  double node_head(int i, int j) const { return at(i, j); }
  double x(int i) const { return i * dx_; }
  double y(int j) const { return y0_ + j * dx_; }
  bool inside(int i, int j) const { return inside_[id(i, j)] != 0; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int sweeps() const { return sweeps_; }
  /// Largest residual of the discrete equations at the unknown nodes, in head [m] (the change
  /// a Jacobi sweep would make): the solver's own convergence, checked by the example.
  double residual() const {
    double r = 0;
    for (int j = first_unknown_row(); j < ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        if (inside(i, j)) r = std::max(r, std::abs(stencil(i, j) - at(i, j)));
    return r;
  }

 private:
  std::size_t id(int i, int j) const { return std::size_t(j * nx_ + i); }
  double& at(int i, int j) { return h_[id(i, j)]; }
  double at(int i, int j) const { return h_[id(i, j)]; }
  int first_unknown_row() const { return base_head_ ? 1 : 0; }

  /// Where the horizontal line y = Y meets the surface between x(a) (inside) and x(b) (outside).
  double crossing_x(double Y, double xa, double xb) const {
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (xa + xb);
      (Y < surface_(m) ? xa : xb) = m;
    }
    return 0.5 * (xa + xb);
  }

  /// The Shortley–Weller update of an unknown node: the value that zeroes its 5-point residual,
  /// arms to outside neighbours cut at the surface (h = y there), mirrors at the sides and at a
  /// no-flow base.
  double stencil(int i, int j) const {
    const double X = x(i), Y = y(j);
    double num = 0, den = 0;
    // one axis: neighbours m (minus) and q (plus) at arm lengths lm, lq, values hm, hq
    auto axis = [&](double hm, double lm, double hq, double lq) {
      // second difference on an uneven pair of arms: 2/(lm+lq) [(hq-h)/lq + (hm-h)/lm] = 0 part
      const double wm = 2 / (lm * (lm + lq)), wq = 2 / (lq * (lm + lq));
      num += wm * hm + wq * hq;
      den += wm + wq;
    };
    // x
    {
      const int il = i > 0 ? i - 1 : 1, ir = i < nx_ - 1 ? i + 1 : nx_ - 2;  // mirrors at the sides
      double hl = at(il, j), ll = dx_, hr = at(ir, j), lr = dx_;
      if (!inside(il, j)) {
        const double xc = crossing_x(Y, X, x(il));
        ll = std::max(std::abs(X - xc), 1e-3 * dx_), hl = Y;
      }
      if (!inside(ir, j)) {
        const double xc = crossing_x(Y, X, x(ir));
        lr = std::max(std::abs(xc - X), 1e-3 * dx_), hr = Y;
      }
      axis(hl, ll, hr, lr);
    }
    // y
    {
      double hd, ld = dx_, hu = at(i, j + 1), lu = dx_;
      if (j == 0)
        hd = at(i, 1);  // no-flow base: mirror (a held base has no unknowns on row 0)
      else
        hd = at(i, j - 1);
      if (!inside(i, j + 1)) {
        lu = std::max(surface_(X) - Y, 1e-3 * dx_);
        hu = surface_(X);
      }
      axis(hd, ld, hu, lu);
    }
    return num / den;
  }

  void solve() {
    const double w = 1.9;
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < nx_; ++i) lo = std::min(lo, surface_(x(i))), hi = std::max(hi, surface_(x(i)));
    if (base_head_) lo = std::min(lo, *base_head_), hi = std::max(hi, *base_head_);
    const double range = std::max(hi - lo, 1e-3);
    for (sweeps_ = 0; sweeps_ < 500000; ++sweeps_) {
      double change = 0;
      for (int j = first_unknown_row(); j < ny_; ++j)
        for (int i = 0; i < nx_; ++i) {
          if (!inside(i, j)) continue;
          const double d = w * (stencil(i, j) - at(i, j));
          at(i, j) += d;
          change = std::max(change, std::abs(d));
        }
      if (change < 1e-14 * range) break;
    }
  }

  /// Nodes above the surface: p continued linearly up the column through p = 0 at the surface,
  /// from the highest inside node that lies at least half a cell below it (closer ones would
  /// amplify the gradient's rounding).
  void extend_above_surface() {
    for (int i = 0; i < nx_; ++i) {
      const double ys = surface_(x(i));
      int top = -1;
      for (int j = 0; j < ny_; ++j)
        if (inside(i, j) && ys - y(j) >= 0.5 * dx_) top = j;
      if (top < 0) continue;
      const double p_top = at(i, top) - y(top);  // p / (rho_w g) there
      for (int j = top + 1; j < ny_; ++j)
        if (!inside(i, j)) at(i, j) = y(j) + p_top * (ys - y(j)) / (ys - y(top));
    }
  }

  Surface surface_;
  std::optional<double> base_head_;
  int nx_ = 0, ny_ = 0;
  double y0_, dx_ = 0, rho_w_, g_;
  std::vector<double> h_;
  std::vector<char> inside_;
  int sweeps_ = 0;
};
