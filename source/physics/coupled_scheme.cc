#include <lamella/physics/film_flow.h>

namespace lamella
{
  /// MODEL.md section 3, "consistent": the closure P = rho c^2 h makes eq. 28
  /// implicit in h. With u~ the advected, forced velocity and h_T the mean
  /// thickness of triangle T at the old time:
  ///   (M + c^2 dt^2 K) h+ = M h - dt D(h_T u~)
  ///   u+ = (u~ - dt c^2 G h+ / h_T) / (1 + gamma dt)
  /// The matrix depends on the mesh and dt only (factored once). Mass
  /// 1^T M h is conserved to round-off (1^T K = 0, 1^T D = 0), and the
  /// equilibrium c^2 grad h = h g_t is the exponential draining profile.
  class CoupledScheme : public FlowScheme
  {
  public:
    void initialize(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      c2                    = state.material.wave_speed_squared();
      mass.reinit(fem.sparsity_pattern());
      if (context.lumped_mass)
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          mass.set(i, i, fem.lumped_mass()[i]);
      else
        mass.copy_from(fem.mass_matrix());
      system.reinit(fem.sparsity_pattern());
      system.copy_from(mass);
      system.add(c2 * dt * dt, fem.stiffness_matrix());
      solver.initialize(system, context.solver);
      component = vertex_components(state.mesh, n_components);
      rhs.reinit(fem.n_dofs());
      divergence.reinit(fem.n_dofs());
    }

    void advance(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      triangle_thickness(fem, state.thickness, context.thickness_floor, h_T);
      flux.resize(fem.n_cells());
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        flux[t] = h_T[t] * state.velocity[t];
      fem.divergence(flux, divergence);
      mass.vmult(rhs, state.thickness);
      rhs.add(-dt, divergence);
      // The old thickness is the CG start: a few iterations suffice.
      solver.solve(rhs, state.thickness);
      conserve_mass(fem, state.thickness);

      fem.gradient(state.thickness, gradient);
      const double drag = 1 / (1 + context.damping * dt);
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        state.velocity[t] = drag * (state.velocity[t] - (dt * c2 / h_T[t]) * gradient[t]);
    }

  private:
    /// An iterative solve leaves a residual r; its sum per component is the
    /// mass it would create. Since A 1_c = M 1_c (K 1_c = 0), adding
    /// (1_c^T r / 1_c^T M 1_c) 1_c removes it exactly, so mass conservation
    /// does not depend on the solver tolerance.
    void conserve_mass(const SurfaceFEM &fem, Vector &h) const
    {
      std::vector<double> excess(n_components, 0.), area(n_components, 0.);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        {
          const double m = fem.lumped_mass()[i]; // (M 1)_i for lumped and consistent M
          excess[component[i]] += rhs[i] - m * h[i];
          area[component[i]] += m;
        }
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        h[i] += excess[component[i]] / area[component[i]];
    }

    std::vector<unsigned int>    component;
    unsigned int                 n_components = 0;
    double                       c2 = 0;
    dealii::SparseMatrix<double> mass, system;
    SPDSolver                    solver;
    Vector                       rhs, divergence;
    std::vector<double>          h_T;
    std::vector<Tangent>         flux, gradient;
  };

  LAMELLA_REGISTER(FlowScheme, CoupledScheme, "coupled",
                   "closure P = rho c^2 h, semi-implicit, mass-conservative by "
                   "construction; drains to the exponential profile.")
} // namespace lamella
