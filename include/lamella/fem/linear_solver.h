#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/vector.h>

#include <lamella/base/parameters.h>

#include <memory>
#include <string>

namespace lamella
{
  /// How symmetric positive definite systems are solved: a sparse direct
  /// factorisation (UMFPACK, factored once while the matrix is unchanged),
  /// CG preconditioned by Trilinos ML algebraic multigrid, or CG with Jacobi.
  struct LinearSolverSettings
  {
    std::string  method         = "auto";
    double       tolerance      = 1e-10;
    unsigned int max_iterations = 1000;

    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm);
  };

  class SPDSolver
  {
  public:
    /// Factors or builds the preconditioner; @p matrix must outlive this.
    /// Method 'auto' factors while the matrix stays; called again (its
    /// values changed: a moving surface, where a factorisation would be
    /// redone every step), it turns to CG with Jacobi for good.
    void initialize(const dealii::SparseMatrix<double> &matrix,
                    const LinearSolverSettings &settings);
    /// Solves A x = b; x is the initial guess for CG. CG solves for the
    /// increment, A d = b - A x, to a tolerance relative to that initial
    /// residual (not to b: a step changes x by little, and a tolerance
    /// relative to b would let CG stop before x moves at all). Returns the
    /// iterations (1 for the direct solver). Throws NumericalBreakdown if
    /// CG does not converge.
    unsigned int solve(const dealii::Vector<double> &b, dealii::Vector<double> &x) const;

    /// The method in use ('auto' resolved).
    const std::string &method() const { return resolved; }

    /// Of the last solve(): iterations and final residual relative to the
    /// initial one (0 for the direct solver).
    unsigned int last_iterations() const { return iterations; }
    double       last_relative_residual() const { return relative_residual; }

  private:
    const dealii::SparseMatrix<double>                      *matrix = nullptr;
    LinearSolverSettings                                     settings;
    std::string                                              resolved;
    unsigned int                                             builds = 0;
    std::unique_ptr<dealii::SparseDirectUMFPACK>             direct;
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    std::unique_ptr<dealii::PreconditionJacobi<dealii::SparseMatrix<double>>> jacobi;
    mutable dealii::Vector<double> residual, increment;
    mutable unsigned int           iterations        = 0;
    mutable double                 relative_residual = 0;
  };
} // namespace lamella
