#include "fluid/momentum.hpp"

#include <algorithm>
#include <cmath>

#include "fluid/parallel.hpp"

namespace cgc::fluid {
namespace {

using Index3 = std::array<int, 3>;

/// Calls f(c) for every face of `family`, in parallel over (k, j) rows. Every face is
/// written by exactly one thread and nothing is summed across faces, so the result does
/// not depend on the thread count.
template <typename F>
void for_each_face(const FaceFamily& family, F&& f) {
  const int ni = family.n[0], nj = family.n[1], nk = family.n[2];
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(family.size()))
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) f(Index3{i, j, k});
}

}  // namespace

void exchange_to_faces(const MacGrid& mg, const Exchange& ex, FaceExchange& out) {
  for (std::size_t a = 0; a < 3; ++a) {
    const FaceFamily& fam = mg.faces[a];
    out.porosity[a].resize(fam.size());
    out.beta[a].resize(fam.size());
    out.source[a].resize(fam.size());
    const int na = mg.n[a];
    for_each_face(fam, [&](const Index3& c) {
      double eps = 0.0, beta = 0.0, src = 0.0;
      int m = 0;
      Index3 cell = c;
      for (int s = -1; s <= 0; ++s) {
        cell[a] = c[a] + s;
        if (cell[a] < 0 || cell[a] >= na) continue;
        const std::size_t ic = mg.cell(cell);
        eps += ex.porosity[ic];
        beta += ex.beta[ic];
        src += ex.beta[ic] * ex.solid_velocity[ic][static_cast<int>(a)];
        ++m;
      }
      const std::size_t f = fam.index(c);
      out.porosity[a][f] = eps / m;
      out.beta[a][f] = beta / m;
      out.source[a][f] = src / m;
    });
  }
}

double predict(const MacGrid& mg, const MomentumOptions& opt, double dt, const FaceArrays& u,
               const FaceExchange& fx, FaceArrays& uhat, FaceArrays& a_out, WorstFace* worst) {
  const double rho = opt.density, mu = opt.viscosity;
  double growth = 0.0;
  for (std::size_t d = 0; d < 3; ++d) {
    const FaceFamily& fam = mg.faces[d];
    const std::vector<double>& ud = u[d];
    const std::vector<double>& eps_d = fx.porosity[d];
    uhat[d].resize(fam.size());
    a_out[d].resize(fam.size());

    // Ghost factor of a neighbour outside the family along e (step s): the ghost value
    // is factor * u(face itself).
    auto ghost = [&](std::size_t e, int s) {
      if (e == d) return 1.0;                 // outlet: zero normal gradient
      if (e == 1) return s < 0 ? -1.0 : 1.0;  // inlet: no tangential flow; outlet: zero gradient
      const Wall w = e == 0 ? opt.wall_x : opt.wall_z;
      return w == Wall::no_slip ? -1.0 : 1.0;
    };

    std::vector<double> growth_rows(
        static_cast<std::size_t>(fam.n[1]) * static_cast<std::size_t>(fam.n[2]), 0.0);
    std::vector<Index3> worst_in_row(growth_rows.size());
    for_each_face(fam, [&](const Index3& c) {
      const std::size_t f = fam.index(c);
      if (!solved_face(mg, static_cast<int>(d), c[d])) {
        uhat[d][f] = 0.0;
        a_out[d][f] = 1.0;
        return;
      }
      const double uf = ud[f];
      const double eps = eps_d[f];
      // conv, visc: the explicit terms; w_diag, w_off: the weights (times dt / (rho eps))
      // by which the explicit update takes from the face itself and adds from its real
      // neighbours, for the growth factor. A ghost neighbour (value g u) folds its weight
      // into the face's own: (1 - g) of it.
      double conv = 0.0, visc = 0.0, w_diag = 0.0, w_off = 0.0;
      const double to_rate = dt / (rho * eps);
      for (std::size_t e = 0; e < 3; ++e) {
        const double he = mg.h[e];
        // Neighbours along e, with ghost values outside the family.
        double un[2], en[2], gf[2];
        bool real[2];
        for (int s = 0; s < 2; ++s) {
          Index3 cn = c;
          cn[e] += s == 0 ? -1 : 1;
          real[s] = cn[e] >= 0 && cn[e] < fam.n[e];
          if (!real[s]) {
            gf[s] = ghost(e, s == 0 ? -1 : 1);
            un[s] = gf[s] * uf;
            en[s] = eps;
          } else {
            const std::size_t fn = fam.index(cn);
            gf[s] = 0.0;
            un[s] = ud[fn];
            en[s] = eps_d[fn];
          }
        }
        auto weigh = [&](int s, double wgt) {
          if (real[s]) {
            w_diag += wgt;
            w_off += wgt;
          } else {
            w_diag += wgt * (1.0 - gf[s]);
          }
        };
        const double dm = mu * 0.5 * (eps + en[0]) / (he * he);  // [kg/(m^3 s)]
        const double dp = mu * 0.5 * (eps + en[1]) / (he * he);
        visc += dp * (un[1] - uf) - dm * (uf - un[0]);
        weigh(0, dm * to_rate);
        weigh(1, dp * to_rate);
        if (!opt.convection) continue;
        // Advecting velocity along e at this face: the face's own value, or the mean of
        // the four e-faces around it (two at the outlet, where the cell above is absent).
        double ae = 0.0;
        if (e == d) {
          ae = uf;
        } else {
          const FaceFamily& fe = mg.faces[e];
          double sum = 0.0;
          int m = 0;
          for (int sd = -1; sd <= 0; ++sd) {
            const int cd = c[d] + sd;
            if (cd < 0 || cd >= mg.n[d]) continue;
            for (int se = 0; se <= 1; ++se) {
              Index3 ce = c;
              ce[d] = cd;
              ce[e] = c[e] + se;
              sum += u[e][fe.index(ce)];
              ++m;
            }
          }
          ae = sum / m;
        }
        // First-order upwind: the derivative from the upstream neighbour.
        const int up = ae > 0.0 ? 0 : 1;
        conv += ae * (up == 0 ? (uf - un[0]) : (un[1] - uf)) / he;
        weigh(up, dt * std::abs(ae) / he);
      }
      const double mass = rho * eps / dt;  // [kg/(m^3 s)]
      const double beta = fx.beta[d][f];
      const double b = beta * dt / (rho * eps);
      const double rhs_explicit = mass * uf - rho * eps * conv + visc + fx.source[d][f];
      double g;
      if (opt.implicit_exchange) {
        a_out[d][f] = mass + beta;
        uhat[d][f] = rhs_explicit / (mass + beta);
        g = (std::abs(1.0 - w_diag) + w_off) / (1.0 + b);
      } else {
        a_out[d][f] = mass;
        uhat[d][f] = (rhs_explicit - beta * uf) / mass;
        g = std::abs(1.0 - w_diag - b) + w_off;
      }
      const std::size_t r =
          static_cast<std::size_t>(c[1]) + static_cast<std::size_t>(fam.n[1]) * static_cast<std::size_t>(c[2]);
      if (g > growth_rows[r]) {
        growth_rows[r] = g;
        worst_in_row[r] = c;
      }
    });
    for (std::size_t r = 0; r < growth_rows.size(); ++r)
      if (growth_rows[r] > growth) {  // the first row of the largest: the same on any thread count
        growth = growth_rows[r];
        if (worst) *worst = {static_cast<int>(d), worst_in_row[r]};
      }
  }
  return growth;
}

}  // namespace cgc::fluid
