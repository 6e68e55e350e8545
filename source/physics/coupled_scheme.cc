#include <lamella/physics/film_flow.h>

#include <cmath>
#include <sstream>

namespace lamella
{
  /// MODEL.md section 3, "consistent": the closure P = rho c^2 h makes eq. 28
  /// implicit in h. With u~ the advected, forced velocity, h_T the mean
  /// thickness of triangle T at the old time and d = 1/(1 + gamma dt) the
  /// implicit drag factor, the new velocity is
  ///   u+ = d (u~ - dt c^2 G h+ / h_T),
  /// and the thickness is moved by exactly that velocity's flux h_T u+:
  ///   (M + d c^2 dt^2 K) h+ = M h - d dt D(h_T u~).
  /// Moving h by u~ and damping only afterwards would let the draining rate
  /// depend on dt rather than on gamma once gamma dt >> 1; with the damped
  /// flux the strong-drag limit is the Smoluchowski equation at any dt. The
  /// matrix depends on the mesh, dt and gamma only (factored once). Mass
  /// 1^T M h is conserved to round-off (1^T K = 0, 1^T D = 0), and the
  /// equilibrium c^2 grad h = h g_t is the exponential draining profile.
  /// The well-balanced pressure form adds dt c^2 (G h / h_T - G log h) at
  /// the old thickness to u~ (add_pressure_balance): the force at rest is
  /// then -c^2 G log h, which cancels g_t on the P1 exponential, so that
  /// profile with u = 0 is a rest state exactly (the flux h_T u~ = dt c^2
  /// G h gives h+ = h). The centred form leaves a first-order residue.
  class CoupledScheme : public FlowScheme
  {
  public:
    void initialize(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      c2                    = state.material.wave_speed_squared();
      drag                  = 1 / (1 + context.damping * dt);
      mass.reinit(fem.sparsity_pattern());
      if (context.lumped_mass)
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          mass.set(i, i, fem.lumped_mass()[i]);
      else
        mass.copy_from(fem.mass_matrix());
      system.reinit(fem.sparsity_pattern());
      system.copy_from(mass);
      system.add(drag * c2 * dt * dt, fem.stiffness_matrix());
      solver.initialize(system, context.solver);
      component = vertex_components(state.mesh, n_components);
      rhs.reinit(fem.n_dofs());
      divergence.reinit(fem.n_dofs());
    }

    /// The surface moved: new matrix values in the same patterns; the
    /// components (topology) stay.
    void refresh(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      if (context.lumped_mass)
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          mass.set(i, i, fem.lumped_mass()[i]);
      else
        mass.copy_from(fem.mass_matrix());
      system.copy_from(mass);
      system.add(drag * c2 * dt * dt, fem.stiffness_matrix());
      solver.initialize(system, context.solver);
    }

    void advance(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      triangle_thickness(fem, state.thickness, h_T);
      if (context.well_balanced)
        add_pressure_balance(fem, state.thickness, h_T, dt * c2, state.velocity);
      flux.resize(fem.n_cells());
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        flux[t] = h_T[t] * state.velocity[t];
      fem.divergence(flux, divergence);
      mass.vmult(rhs, state.thickness);
      rhs.add(-drag * dt, divergence);
      previous = state.thickness;
      // The old thickness is the CG start: a few iterations suffice.
      solver.solve(rhs, state.thickness);
      state.report.add_solve(solver.last_iterations(), solver.last_relative_residual());
      const double fixup = conserve_mass(fem, state.thickness);
      state.report.mass_fixup = std::max(state.report.mass_fixup, fixup);
      if (fixup > max_round_off_fixup)
        {
          std::ostringstream msg;
          msg << "linear solver: the solve left a residual worth " << fixup
              << " of the film mass (more than round-off, " << max_round_off_fixup
              << "); CG stopped at " << solver.last_relative_residual()
              << " of the initial residual: lower Linear solver/Tolerance (now "
              << context.solver.tolerance << ")";
          throw NumericalBreakdown(msg.str());
        }
      // The scheme has no rate of its own: the rate it reports (VTU
      // thickness_rate, wave energy) is the step's (h+ - h) / dt.
      state.thickness_rate = state.thickness;
      state.thickness_rate -= previous;
      state.thickness_rate /= dt;

      fem.gradient(state.thickness, gradient);
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        // A triangle without liquid carries no flow (and no flux).
        state.velocity[t] = h_T[t] > 0 ? drag * (state.velocity[t] - (dt * c2 / h_T[t]) * gradient[t])
                                       : Tangent();
    }

  private:
    /// A mass correction larger than this (relative, per step) is not
    /// round-off but an inaccurate solve, and stops the run.
    static constexpr double max_round_off_fixup = 1e-9;

    /// An iterative solve leaves a residual r; its sum per component is the
    /// mass it would create. Since A 1_c = M 1_c (K 1_c = 0), adding
    /// (1_c^T r / 1_c^T M 1_c) 1_c removes it exactly. With the tolerance
    /// relative to the step's change this is a round-off correction; its
    /// relative size (largest over components) is returned and reported.
    double conserve_mass(const SurfaceFEM &fem, Vector &h) const
    {
      std::vector<double> excess(n_components, 0.), area(n_components, 0.),
        mass_of(n_components, 0.);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        {
          const double m = fem.lumped_mass()[i]; // (M 1)_i for lumped and consistent M
          excess[component[i]] += rhs[i] - m * h[i];
          area[component[i]] += m;
          mass_of[component[i]] += m * h[i];
        }
      double largest = 0;
      for (unsigned int c = 0; c < n_components; ++c)
        if (std::abs(mass_of[c]) > 0)
          largest = std::max(largest, std::abs(excess[c] / mass_of[c]));
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        h[i] += excess[component[i]] / area[component[i]];
      return largest;
    }

    std::vector<unsigned int>    component;
    unsigned int                 n_components = 0;
    double                       c2 = 0, drag = 1;
    dealii::SparseMatrix<double> mass, system;
    SPDSolver                    solver;
    Vector                       rhs, divergence, previous;
    std::vector<double>          h_T;
    std::vector<Tangent>         flux, gradient;
  };

  LAMELLA_REGISTER(FlowScheme, CoupledScheme, "coupled",
                   "closure P = rho c^2 h, semi-implicit, mass-conservative by "
                   "construction; drains to the exponential profile.")
} // namespace lamella
