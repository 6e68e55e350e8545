#include <deal.II/base/patterns.h>

#include <lamella/base/errors.h>
#include <lamella/physics/film_flow.h>
#include <lamella/physics/thickness_waves.h>

#include <cmath>

namespace lamella
{
  /// The paper's Algorithms 2-3 as written. After advection and forces:
  /// solve the Poisson problem of eq. 28 with the thickness rate as dh/dt,
  ///   (dt/rho) K P = -M_L h' / d - D(h_T u~),   d = 1/(1 + gamma dt),
  /// correct u+ = d (u~ - dt/(rho h_T) G P) (so D(h_T u+) = -M_L h'); advect h and h' with the same
  /// traces; explicit wave step h' += dt c^2 M^-1(-K h), h += dt h'; then
  /// scale h per connected component back to the mass it had before the
  /// step (section 3.5). K is singular on each component (Neumann or closed
  /// surface): the right hand side is projected onto its range and one
  /// pressure value per component is pinned.
  class SplitScheme : public FlowScheme
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Split scheme");
      prm.declare_entry("Wave integrator", "symplectic euler",
                        dealii::Patterns::Selection(Registry<WaveIntegrator>::names()),
                        "The thickness-wave step of Algorithm 3 (the paper: symplectic "
                        "euler).");
      prm.declare_entry("Mass correction", "true", dealii::Patterns::Bool(),
                        "Rescale h per connected film component to the mass it had "
                        "before the step (the paper's liquid volume preservation).");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      Subsection s(prm, "Split scheme");
      wave_integrator = prm.get("Wave integrator");
      mass_correction = prm.get_bool("Mass correction");
    }

    void initialize(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      rho                   = state.material.density;
      const bool first = !waves;
      if (first)
        waves = Registry<WaveIntegrator>::create(wave_integrator);
      waves->initialize(fem, state.material.wave_speed_squared(), dt, context.lumped_mass, {},
                        context.solver, first);

      // (dt/rho) K with one pinned dof per component: row and column
      // zeroed, unit diagonal, so it stays symmetric positive definite.
      component = vertex_components(state.mesh, n_components);
      pinned.assign(n_components, dealii::numbers::invalid_unsigned_int);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        if (pinned[component[i]] == dealii::numbers::invalid_unsigned_int)
          pinned[component[i]] = i;
      std::vector<bool> is_pinned(fem.n_dofs(), false);
      for (const unsigned int p : pinned)
        is_pinned[p] = true;
      poisson.reinit(fem.sparsity_pattern());
      poisson.copy_from(fem.stiffness_matrix());
      poisson *= dt / rho;
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        for (auto it = poisson.begin(i); it != poisson.end(i); ++it)
          if (is_pinned[i] || is_pinned[it->column()])
            it->value() = (it->column() == i) ? 1. : 0.;
      solver.initialize(poisson, context.solver);
      component_size.assign(n_components, 0);
      for (const unsigned int c : component)
        ++component_size[c];
      if (state.pressure.size() != fem.n_dofs())
        state.pressure.reinit(fem.n_dofs());
      rhs.reinit(fem.n_dofs());
      divergence.reinit(fem.n_dofs());
    }

    void advance(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      const auto mass_before = component_masses(state, component, n_components);

      // Projection (Algorithm 2, step 2).
      triangle_thickness(fem, state.thickness, h_T);
      flux.resize(fem.n_cells());
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        flux[t] = h_T[t] * state.velocity[t];
      fem.divergence(flux, divergence);
      // The drag factor d = 1/(1 + gamma dt) scales the corrected velocity,
      // so P is solved for the damped one: div(h u+) = -h' exactly.
      const double drag = 1 / (1 + context.damping * dt);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        rhs[i] = -fem.lumped_mass()[i] * state.thickness_rate[i] / drag - divergence[i];
      std::vector<double> mean(n_components, 0.);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        mean[component[i]] += rhs[i];
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        rhs[i] -= mean[component[i]] / component_size[component[i]];
      for (const unsigned int p : pinned)
        rhs[p] = 0;
      solver.solve(rhs, state.pressure);
      state.report.add_solve(solver.last_iterations(), solver.last_relative_residual());
      fem.gradient(state.pressure, gradient);
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        // A triangle without liquid carries no flow.
        state.velocity[t] = h_T[t] > 0 ? drag * (state.velocity[t] - (dt / (rho * h_T[t])) * gradient[t])
                                       : Tangent();

      // Thickness (Algorithm 3): advect h and h' with this step's traces,
      // then the wave step.
      if (context.advection)
        {
          context.advection->advect(state.thickness, advected);
          state.thickness.swap(advected);
          context.advection->advect(state.thickness_rate, advected);
          state.thickness_rate.swap(advected);
        }
      waves->step(state.thickness, state.thickness_rate);
      const auto [iterations, residual] = waves->last_solve();
      state.report.add_solve(iterations, residual);

      if (!mass_correction)
        return;
      const auto mass_after = component_masses(state, component, n_components);
      for (unsigned int c = 0; c < n_components; ++c)
        state.report.mass_fixup =
          std::max(state.report.mass_fixup, std::abs(mass_before[c] / mass_after[c] - 1));
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        state.thickness[i] *= mass_before[component[i]] / mass_after[component[i]];
    }

    double stability_limit() const override { return waves->stability_limit(); }

  private:
    std::string                     wave_integrator;
    bool                            mass_correction = true;
    double                          rho = 1000;
    std::unique_ptr<WaveIntegrator> waves;
    std::vector<unsigned int>       component, pinned, component_size;
    unsigned int                    n_components = 0;
    dealii::SparseMatrix<double>    poisson;
    SPDSolver                       solver;
    Vector                          rhs, divergence, advected;
    std::vector<double>             h_T;
    std::vector<Tangent>            flux, gradient;
  };

  LAMELLA_REGISTER(FlowScheme, SplitScheme, "split",
                   "the paper's Algorithms 2-3: explicit thickness waves, Poisson "
                   "projection of eq. 28 with h' as dh/dt, per-component mass "
                   "correction.")
} // namespace lamella
