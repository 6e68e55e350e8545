#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>

#include <lamella/base/errors.h>
#include <lamella/fem/linear_solver.h>

namespace lamella
{
  void LinearSolverSettings::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Linear solver");
    prm.declare_entry("Method", "direct", dealii::Patterns::Selection("direct|amg|cg"),
                      "'direct': UMFPACK sparse LU, factored once while the mesh is "
                      "static and reused every step. 'amg': conjugate gradients with "
                      "a Trilinos ML algebraic multigrid preconditioner (less memory "
                      "on large meshes). 'cg': conjugate gradients with a Jacobi "
                      "preconditioner, started from the previous solution: the "
                      "fastest when the system is mass-dominated (c dt much smaller "
                      "than the mesh size); slow for Poisson-like systems.");
    prm.declare_entry("Tolerance", "1e-12", dealii::Patterns::Double(0, 1),
                      "CG stopping criterion: residual norm relative to the right "
                      "hand side's.");
    prm.declare_entry("Max iterations", "1000", dealii::Patterns::Integer(1),
                      "CG gives up (and the run stops) after this many iterations.");
    prm.leave_subsection();
  }

  void LinearSolverSettings::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Linear solver");
    method         = prm.get("Method");
    tolerance      = prm.get_positive("Tolerance");
    max_iterations = prm.get_integer("Max iterations");
  }

  void SPDSolver::initialize(const dealii::SparseMatrix<double> &A,
                             const LinearSolverSettings &s)
  {
    matrix   = &A;
    settings = s;
    direct.reset();
    amg.reset();
    jacobi.reset();
    if (settings.method == "direct")
      {
        direct = std::make_unique<dealii::SparseDirectUMFPACK>();
        direct->initialize(A);
      }
    else if (settings.method == "cg")
      {
        jacobi = std::make_unique<dealii::PreconditionJacobi<dealii::SparseMatrix<double>>>();
        jacobi->initialize(A);
      }
    else
      {
        amg = std::make_unique<dealii::TrilinosWrappers::PreconditionAMG>();
        dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = false;
        data.smoother_sweeps       = 2;
        amg->initialize(A, data);
      }
  }

  unsigned int SPDSolver::solve(const dealii::Vector<double> &b,
                                dealii::Vector<double> &x) const
  {
    if (direct)
      {
        direct->vmult(x, b);
        return 1;
      }
    dealii::SolverControl control(settings.max_iterations,
                                  settings.tolerance * b.l2_norm(), false, false);
    dealii::SolverCG<dealii::Vector<double>> cg(control);
    try
      {
        if (jacobi)
          cg.solve(*matrix, x, b, *jacobi);
        else
          cg.solve(*matrix, x, b, *amg);
      }
    catch (const dealii::SolverControl::NoConvergence &exc)
      {
        throw NumericalBreakdown("linear solver: CG (" + settings.method + ") did not converge in " +
                                 std::to_string(exc.last_step) + " iterations (residual " +
                                 std::to_string(exc.last_residual) + ")");
      }
    return control.last_step();
  }
} // namespace lamella
