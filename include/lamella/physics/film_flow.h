#pragma once

#include <deal.II/base/function_parser.h>

#include <lamella/advection/advection_settings.h>
#include <lamella/advection/semi_lagrangian.h>
#include <lamella/fem/linear_solver.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/stage.h>

#include <memory>

namespace lamella
{
  /// What every flow scheme shares, built once per mesh by the stage.
  struct FlowContext
  {
    const SurfaceFEM                         *fem = nullptr;
    std::unique_ptr<WireCondition>            wires;
    std::unique_ptr<SemiLagrangianAdvection>  advection; ///< null: no advection
    LinearSolverSettings                      solver;
    bool                                      lumped_mass = true;
    bool                                      check_stability = true;
    /// Linear drag rate gamma [1/s], applied implicitly with the pressure
    /// correction, u+ = (u~ - dt grad(P)/(rho h)) / (1 + gamma dt), so the
    /// discrete equilibrium does not depend on dt.
    double                                    damping = 0;
    /// Pressure force of the coupled scheme: well-balanced (the exponential
    /// rest state exact, add_pressure_balance) or centred (-c^2 G h / h_T).
    bool                                      well_balanced = true;
    /// u after advection, before this step's forces: the old velocity of
    /// the trapezoidal rule (state.velocity holds u~ = u + dt f).
    std::vector<Tangent>                      velocity_before_forces;
  };

  /// A thickness/flow scheme (MODEL.md section 3). Given the advected,
  /// forced velocity u~ (state.velocity on entry), it updates h (and h',
  /// P) and the final velocity.
  class FlowScheme
  {
  public:
    virtual ~FlowScheme() = default;
    static void declare_parameters(dealii::ParameterHandler &) {}
    virtual void parse_parameters(Parameters &) {}
    virtual void initialize(FilmState &state, double dt, FlowContext &context) = 0;
    /// After the surface moved: the geometry-dependent matrices and
    /// factorisations anew (sparsity kept). Default: initialize().
    virtual void refresh(FilmState &state, double dt, FlowContext &context) { initialize(state, dt, context); }
    virtual void advance(FilmState &state, double dt, FlowContext &context) = 0;
    virtual double stability_limit() const;
    /// Whether the thickness flux is explicit (then a Courant or Mach
    /// number explains a breakdown).
    virtual bool explicit_flux() const { return true; }
    /// Whether advance() reads FlowContext::velocity_before_forces.
    virtual bool uses_old_velocity() const { return false; }
  };

  /// The "film flow" stage: P0 tangential velocity with body forces and
  /// damping, semi-Lagrangian/BFECC advection, no flow through wires, and
  /// one of the registered schemes ("coupled", "split").
  class FilmFlow : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm) override;
    void        initialize(FilmState &state, double dt) override;
    void        advance(FilmState &state, double dt) override;
    std::string diagnose(const FilmState &state, double dt) const override;
    std::map<std::string, double> part_timings() const override { return seconds; }

  private:
    std::map<std::string, double>              seconds;
    unsigned int                               geometry_seen = 0;
    std::string                                scheme_name;
    std::unique_ptr<FlowScheme>                scheme;
    FlowContext                                context;
    AdvectionSettings                          advection;
    bool                                       strong_wires = false;
    std::unique_ptr<dealii::FunctionParser<3>> force;
  };
} // namespace lamella
