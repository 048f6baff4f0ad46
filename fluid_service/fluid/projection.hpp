#pragma once
// The pressure step of the `mac` model: the discrete continuity equation with the
// velocity u = uhat - (eps / a) grad P of the predictor (fluid/momentum.hpp),
//
//   sum_faces A eps_f u_f . n + V (eps^{n+1} - eps^n) / dt = 0         per cell,
//
// becomes the symmetric positive definite system, per cell c,
//
//   sum_faces T_f (P_c - P_nb) = -V (eps^{n+1} - eps^n) / dt - sum_faces A eps_f uhat_f . n,
//   T_f = A eps_f^2 / (a_f h_f),
//
// with no coupling through walls and the inlet (velocity given: Neumann) and P = 0 on the
// outlet face, half a cell from the centre of the top cells (Dirichlet). It is solved by
// Eigen's preconditioned conjugate gradients from the previous pressure, and the faces are
// corrected with the new pressure. Since the implicit part of the momentum operator,
// a = rho eps / dt + beta, is diagonal on the faces, this system is the exact Schur
// complement of the coupled velocity-pressure system: the new velocity and pressure
// satisfy the implicit drag-pressure balance and continuity together, to the solver's
// tolerance, with no splitting error.
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include "fluid/mac_grid.hpp"
#include "fluid/model.hpp"
#include "fluid/multigrid.hpp"

namespace cgc::fluid {

/// Outcome of one pressure solve.
struct PressureSolve {
  int iterations = 0;      ///< conjugate-gradient iterations
  double residual = 0.0;   ///< final |b - A P| / |b| (Eigen's measure)
  bool converged = false;  ///< residual <= tolerance within the allowed iterations
};

/// The pressure equation of the `mac` model, its matrix and its conjugate-gradient solver.
class Projection {
 public:
  /// Prepares the matrix pattern and the solver for `mg`. `tolerance` is the relative
  /// residual, `max_iterations` the iteration limit of the conjugate gradients.
  Projection(const MacGrid& mg, Preconditioner preconditioner, double tolerance,
             int max_iterations);

  /// Assembles and solves the pressure equation and corrects the velocity.
  ///   uhat, a   the predictor (fluid/momentum.hpp); the inlet faces of uhat must hold the
  ///             inflow velocity v0 / eps_f [m/s]
  ///   eps_f     porosity at the faces (new time level)
  ///   eps_new, eps_old  cell porosity at t + dt and t
  ///   dt        the step [s]
  ///   p         modified pressure at cell centres [Pa]: the initial guess in, the result out
  ///   u         face velocities out [m/s]
  PressureSolve project(const FaceArrays& uhat, const FaceArrays& a, const FaceArrays& eps_f,
                        const std::vector<double>& eps_new, const std::vector<double>& eps_old,
                        double dt, Eigen::VectorXd& p, FaceArrays& u);

  /// The matrix of the last solve (cells in the grid's order).
  const Eigen::SparseMatrix<double, Eigen::RowMajor, int>& matrix() const { return matrix_; }

 private:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

  MacGrid mg_;
  Preconditioner preconditioner_;
  double tolerance_;
  int max_iterations_;
  Matrix matrix_;
  Eigen::VectorXd rhs_;
  // Lower|Upper with a row-major matrix lets Eigen multiply by rows in parallel; each row is
  // summed by one thread, so the product does not depend on the thread count.
  Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper,
                           Eigen::DiagonalPreconditioner<double>>
      jacobi_;
  Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper, Multigrid> multigrid_;
};

}  // namespace cgc::fluid
