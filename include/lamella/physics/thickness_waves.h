#pragma once

#include <deal.II/lac/sparse_matrix.h>

#include <lamella/fem/linear_solver.h>
#include <lamella/physics/stage.h>

#include <set>

namespace lamella
{
  /// Semi-discrete thickness waves (eq. 24 without advection and Q):
  /// M h'' = -c^2 K h, with wires either no-flux (natural) or of fixed
  /// thickness. The integrators march (h, h') by one step.
  class WaveIntegrator
  {
  public:
    virtual ~WaveIntegrator() = default;
    static void declare_parameters(dealii::ParameterHandler &) {}
    /// @p fixed: vertices whose thickness is held (rate 0). Also called
    /// again after the surface moved, then with @p estimate_limit false (an
    /// explicit method keeps its start-up estimate).
    virtual void initialize(const SurfaceFEM &fem, double c2, double dt, bool lumped,
                            const std::vector<unsigned int> &fixed,
                            const LinearSolverSettings &solver, bool estimate_limit = true) = 0;
    virtual void step(Vector &h, Vector &rate) = 0;
    /// Largest stable step, or +inf for an unconditionally stable method.
    virtual double stability_limit() const = 0;
    /// Iterations and relative residual of the last step's solve (none: 0).
    virtual std::pair<unsigned int, double> last_solve() const { return {0, 0.}; }
  };

  /// E = 1/2 (h'^T M h' + c^2 h^T K h), conserved by the exact dynamics.
  double wave_energy(const SurfaceFEM &fem, double c2, const Vector &h, const Vector &rate);

  /// 2 / (c sqrt(lambda_max(M^-1 K))), lambda_max by power iteration, with M
  /// lumped or consistent: the step size above which symplectic Euler is
  /// unstable.
  double explicit_stability_limit(const SurfaceFEM &fem, double c2, bool lumped,
                                  unsigned int iterations = 200);

  /// The "thickness waves" stage: parameters, fixed-thickness wires, the
  /// integrator, and the stability check for explicit ones.
  class ThicknessWaves : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm) override;
    void        initialize(FilmState &state, double dt) override;
    void        advance(FilmState &state, double dt) override;
    std::string diagnose(const FilmState &state, double dt) const override;

  private:
    std::string                             integrator_name;
    bool                                    lumped = true;
    bool                                    check_stability = true;
    std::set<dealii::types::boundary_id>    fixed_wires;
    LinearSolverSettings                    solver;
    std::unique_ptr<WaveIntegrator>         integrator;
    std::vector<unsigned int>               fixed;
    unsigned int                            geometry_seen = 0;
  };
} // namespace lamella
