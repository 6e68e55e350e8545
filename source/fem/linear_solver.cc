#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>

#include <lamella/base/errors.h>
#include <lamella/fem/linear_solver.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lamella
{
  void LinearSolverSettings::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Linear solver");
    prm.declare_entry("Method", "auto", dealii::Patterns::Selection("auto|direct|amg|cg"),
                      "'auto': 'direct' while the matrix stays (a static mesh), 'cg' once "
                      "it changes (a moving surface, or the 'remesh' stage listed: then "
                      "from the start; a factorisation or "
                      "multigrid hierarchy would be rebuilt every step: 6-13 ms on the "
                      "authors' 10bubbles against 0.1 ms for Jacobi); choose 'amg' for a "
                      "moving surface whose system is stiff (c dt much larger than the "
                      "mesh size: CG needs many iterations, diagnostics.csv shows them). "
                      "'direct': UMFPACK sparse LU, factored once while the mesh is "
                      "static and reused every step (refactored every step on a moving "
                      "surface). 'amg': conjugate gradients with "
                      "a Trilinos ML algebraic multigrid preconditioner (less memory "
                      "on large meshes). 'cg': conjugate gradients with a Jacobi "
                      "preconditioner, started from the previous solution: the "
                      "fastest when the system is mass-dominated (c dt much smaller "
                      "than the mesh size); slow for Poisson-like systems. Read by film "
                      "flow and thickness waves; the normal motion has its own "
                      "(Normal motion/Solver) and takes only Tolerance and Max "
                      "iterations from here.");
    prm.declare_entry("Tolerance", "1e-10", dealii::Patterns::Double(0, 1),
                      "CG stopping criterion: residual norm relative to the initial "
                      "residual (that of the previous step's solution), i.e. to the "
                      "change the step makes. The iterations and final residual are "
                      "in diagnostics.csv. The coupled scheme stops the run when the "
                      "residual would change the film mass by more than 1e-9 per step "
                      "(its mass correction is for round-off only).");
    prm.declare_entry("Max iterations", "1000", dealii::Patterns::Integer(1),
                      "CG gives up (and the run stops) after this many iterations.");
    prm.leave_subsection();
  }

  void LinearSolverSettings::parse_parameters(Parameters &prm)
  {
    {
      Subsection s(prm, "Linear solver");
      method         = prm.get("Method");
      tolerance      = prm.get_positive("Tolerance");
      max_iterations = prm.get_integer("Max iterations");
    }
    // With remeshing, every remesh builds the stages anew on a new matrix:
    // 'auto' does not factor it (CG, as on a moving mesh; a factorisation
    // per remesh was 200 ms on giantBubble).
    Subsection s(prm, "Simulation");
    const auto stages = prm.get_list("Stages");
    if (method == "auto" && std::count(stages.begin(), stages.end(), "remesh"))
      method = "cg";
  }

  void SPDSolver::initialize(const dealii::SparseMatrix<double> &A,
                             const LinearSolverSettings &s)
  {
    matrix   = &A;
    settings = s;
    direct.reset();
    amg.reset();
    jacobi.reset();
    resolved = settings.method;
    if (resolved == "auto")
      resolved = ++builds == 1 ? "direct" : "cg";
    if (resolved == "direct")
      {
        direct = std::make_unique<dealii::SparseDirectUMFPACK>();
        direct->initialize(A);
      }
    else if (resolved == "cg")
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
        iterations        = 1;
        relative_residual = 0;
        return 1;
      }
    residual.reinit(b.size(), true);
    matrix->vmult(residual, x);
    residual.sadd(-1., 1., b);
    const double initial = residual.l2_norm();
    iterations           = 0;
    relative_residual    = 0;
    if (!(initial > 0))
      {
        if (!std::isfinite(initial))
          throw NumericalBreakdown("linear solver: the right-hand side is not finite");
        return 0;
      }
    increment.reinit(b.size());
    dealii::SolverControl control(settings.max_iterations, settings.tolerance * initial, false,
                                  false);
    dealii::SolverCG<dealii::Vector<double>> cg(control);
    try
      {
        if (jacobi)
          cg.solve(*matrix, increment, residual, *jacobi);
        else
          cg.solve(*matrix, increment, residual, *amg);
      }
    catch (const dealii::SolverControl::NoConvergence &exc)
      {
        std::ostringstream msg;
        msg << "linear solver: CG (" << resolved << ") did not converge in "
            << exc.last_step << " iterations (residual " << exc.last_residual / initial
            << " of the initial one, tolerance " << settings.tolerance
            << "); raise Linear solver/Max iterations or use Method = direct";
        throw NumericalBreakdown(msg.str());
      }
    x += increment;
    iterations        = control.last_step();
    relative_residual = control.last_value() / initial;
    return iterations;
  }
} // namespace lamella
