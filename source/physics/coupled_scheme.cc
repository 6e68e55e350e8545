#include <deal.II/base/patterns.h>
#include <deal.II/lac/sparse_direct.h>

#include <lamella/base/errors.h>
#include <lamella/physics/film_flow.h>

#include <cmath>
#include <sstream>

namespace lamella
{
  /// MODEL.md section 3, "consistent": the closure P = rho c^2 h makes eq. 28
  /// implicit in h. With u~ the advected, forced velocity, h_T the mean
  /// thickness of triangle T and d = 1/(1 + gamma dt) the implicit drag
  /// factor, backward Euler gives the new velocity
  ///   u+ = d (u~ - dt c^2 G h+ / h_T),
  /// and the thickness is moved by exactly that velocity's flux h_T u+:
  ///   (M + d c^2 dt^2 K) h+ = M h - d dt D(h_T u~).
  /// Moving h by u~ and damping only afterwards would let the draining rate
  /// depend on dt rather than on gamma once gamma dt >> 1; with the damped
  /// flux the strong-drag limit is the Smoluchowski equation at any dt. The
  /// matrix depends on the mesh, dt and gamma only (factored once). Mass
  /// 1^T M h is conserved to round-off (1^T K = 0, 1^T D = 0), and the
  /// equilibrium c^2 grad h = h g_t is the exponential draining profile.
  /// The well-balanced pressure form adds dt c^2 (G h / h_T - G log h) to
  /// u~ (add_pressure_balance): the force at rest is then -c^2 G log h,
  /// which cancels g_t on the P1 exponential, so that profile with u = 0 is
  /// a rest state exactly. The centred form leaves a first-order residue.
  ///
  /// Two options (subsection "Coupled scheme", doc/flow.md):
  /// - trapezoidal: the pressure, drag and flux averaged over the step
  ///   (second order in dt); h_T and the well-balanced correction at the
  ///   extrapolated midpoint h + dt h'/2, so the coefficients are second
  ///   order too:
  ///     u+ = u~ - (gamma dt/2)(u + u+) - (dt c^2/2) G(h + h+)/h_T*,
  ///     h+ = h - (dt/2) D(h_T* (u + u+)),
  ///   which leaves (M + d' c^2 dt^2/4 K) h+ = M h - (dt/2) D(h_T*(u + w)),
  ///   d' = 1/(1 + gamma dt/2), w the explicit part of u+.
  /// - tr-bdf2: the trapezoidal rule over g dt (g = 2 - sqrt 2), then
  ///   backward Euler over w dt, w = (1-g)/(2-g), from the combination
  ///   (y1 - (1-g)^2 y)/(g(2-g)) of the two states (BDF2 written as one
  ///   implicit solve): second order, L-stable, coefficients of the second
  ///   solve extrapolated to the new time from y and y1.
  /// - upwind thickness flux: the advective flux d h u~ implicit and
  ///   upwinded (algebraic upwinding of its P1 matrix N, with the discrete
  ///   diffusion that removes N's positive off-diagonals), and K with its
  ///   positive (obtuse) off-diagonals moved to the diagonal:
  ///     (M_L + d c^2 dt^2 K~ + d dt L(u~)) h+ = M_L h.
  ///   The matrix is an M-matrix with columns summing to the lumped mass,
  ///   so h >= 0 gives h+ >= 0 at any dt and Mach number, and the mass is
  ///   conserved; first order, and a new factorisation every step.
  /// - mass put-back (default on): what round-off leaves of the mass each
  ///   step (the solve's residual, TR-BDF2's combination, the upwind solve)
  ///   is put back per component and reported (StepReport::mass_fixup, as
  ///   measured before it is applied); off, it is only measured, so a test
  ///   can see that the scheme conserves mass by its form.
  class CoupledScheme : public FlowScheme
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Coupled scheme");
      prm.declare_entry("Time integration", "backward euler",
                        dealii::Patterns::Selection("backward euler|trapezoidal|tr-bdf2"),
                        "'backward euler': pressure, drag and flux at the new time "
                        "(first order in dt, strongly damping, the most robust). "
                        "'trapezoidal': averaged over the step, with the thickness "
                        "coefficients at the extrapolated midpoint h + dt h'/2: second "
                        "order in dt and the same cost, but no damping of short "
                        "thickness waves, so its largest stable step shrinks with the "
                        "mesh (~h/c, like the split scheme's). 'tr-bdf2': a trapezoidal "
                        "sub-step over (2 - sqrt 2) dt, then a BDF2 sub-step (a backward "
                        "Euler solve from a combination of the two states): second "
                        "order and L-stable (damps short waves like backward euler); "
                        "two solves per step, two factorisations kept. With advection "
                        "of u the splitting of advection and the coupled step stays "
                        "first order. Measured in doc/flow.md.");
      prm.declare_entry("Thickness flux", "centred", dealii::Patterns::Selection("centred|upwind"),
                        "'centred': the flux h_T u~ explicit, second order in space; the "
                        "thickness can go negative (breakdown) when the step is large "
                        "(g dt^2 ~ a cell) or the flow supersonic (|u| > ~1.4 c). "
                        "'upwind': positivity-preserving: the flux implicit and "
                        "upwinded (an M-matrix), so h stays >= 0 at any step and Mach "
                        "number with the mass conserved, no floor; first order in space "
                        "and time (backward euler only), not exactly at rest on the "
                        "exponential, and a new factorisation every step (Linear "
                        "solver/Method = direct, lumped mass). Measured in doc/flow.md.");
      prm.declare_entry("Mass put-back", "true", dealii::Patterns::Bool(),
                        "Put back, per film component, the mass a step's round-off "
                        "created or lost (the linear solve's residual, TR-BDF2's "
                        "combination of its stages, the upwind solve), so that none "
                        "accumulates; its size is reported every step (diagnostics.csv "
                        "mass_fixup) and a solve that leaves more than 1e-9 of the mass "
                        "stops the run either way. 'false' for testing only: shows that "
                        "the scheme itself conserves mass, without the put-back.");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      {
        Subsection s(prm, "Coupled scheme");
        const std::string integration = prm.get("Time integration");
        method = integration == "trapezoidal" ? Method::trapezoidal
                 : integration == "tr-bdf2"   ? Method::tr_bdf2
                                              : Method::backward_euler;
        upwind = prm.get("Thickness flux") == "upwind";
        put_back = prm.get_bool("Mass put-back");
        if (upwind && method != Method::backward_euler)
          prm.fail("Thickness flux", "the upwind flux is positive only with Time integration = "
                                     "backward euler (the second-order forms do not preserve "
                                     "positivity): choose one");
      }
      if (!upwind)
        return;
      {
        Subsection s(prm, "Film flow");
        if (prm.get("Mass matrix") != "lumped")
          prm.fail("Mass matrix", "Coupled scheme/Thickness flux = upwind needs the lumped mass "
                                  "(a consistent mass matrix breaks positivity)");
      }
      Subsection s(prm, "Linear solver");
      if (prm.get("Method") != "direct" && prm.get("Method") != "auto")
        prm.fail("Method", "Coupled scheme/Thickness flux = upwind solves a new non-symmetric "
                           "system every step: it needs Method = direct (or auto)");
    }

    bool explicit_flux() const override { return !upwind; }
    bool uses_old_velocity() const override { return method != Method::backward_euler; }

    void initialize(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      c2                    = state.material.wave_speed_squared();
      // The sub-steps: fraction of dt, and trapezoidal or backward Euler.
      substeps.clear();
      substeps.resize(method == Method::tr_bdf2 ? 2 : 1);
      substeps[0].trapezoidal = method != Method::backward_euler;
      if (method == Method::tr_bdf2)
        {
          substeps[0].fraction = bdf_gamma;
          substeps[1].fraction = (1 - bdf_gamma) / (2 - bdf_gamma);
        }
      for (Substep &sub : substeps)
        {
          const double tau = sub.fraction * dt;
          sub.drag         = 1 / (1 + (sub.trapezoidal ? 0.5 : 1.) * context.damping * tau);
        }
      component = vertex_components(state.mesh, n_components);
      rhs.reinit(fem.n_dofs());
      divergence.reinit(fem.n_dofs());
      refresh(state, dt, context);
    }

    /// The surface moved (or first call): new matrix values in the same
    /// patterns; the components (topology) stay.
    void refresh(FilmState &state, double dt, FlowContext &context) override
    {
      const SurfaceFEM &fem = *state.fem;
      if (mass.empty())
        mass.reinit(fem.sparsity_pattern());
      if (upwind && system.empty())
        system.reinit(fem.sparsity_pattern());
      if (context.lumped_mass)
        {
          mass = 0;
          for (unsigned int i = 0; i < fem.n_dofs(); ++i)
            mass.set(i, i, fem.lumped_mass()[i]);
        }
      else
        mass.copy_from(fem.mass_matrix());
      for (Substep &sub : substeps)
        {
          if (sub.system.empty())
            sub.system.reinit(fem.sparsity_pattern());
          sub.system.copy_from(mass);
          const double tau      = sub.fraction * dt;
          const double pressure = sub.drag * c2 * tau * tau * (sub.trapezoidal ? 0.25 : 1.);
          if (upwind)
            add_without_positive_off_diagonals(fem.stiffness_matrix(), pressure, sub.system);
          else
            sub.system.add(pressure, fem.stiffness_matrix());
          if (upwind)
            {
              fixed.reinit(fem.sparsity_pattern());
              fixed.copy_from(sub.system); // + d dt L(u~) every step
            }
          else
            sub.solver.initialize(sub.system, context.solver);
        }
    }

    void advance(FilmState &state, double dt, FlowContext &context) override
    {
      previous                = state.thickness;
      const auto &old         = context.velocity_before_forces;
      if (method == Method::backward_euler)
        euler_substep(state, dt, state.thickness, context, substeps[0]);
      else if (method == Method::trapezoidal)
        {
          // The midpoint thickness, extrapolated with the last step's rate.
          midpoint = state.thickness;
          midpoint.add(0.5 * dt, state.thickness_rate);
          trapezoidal_substep(state, old, dt, midpoint, context, substeps[0]);
        }
      else
        {
          // TR-BDF2 (Bank et al. 1985): y1 = TR over g dt; then
          // y+ = y_c + w dt F(y+), y_c = (y1 - (1-g)^2 y) / (g (2-g)),
          // w = (1-g)/(2-g). The forcing dt f is shared out the same way.
          const double g = bdf_gamma, w = substeps[1].fraction;
          forcing.resize(old.size());
          for (unsigned int t = 0; t < old.size(); ++t)
            {
              forcing[t]        = state.velocity[t] - old[t];
              state.velocity[t] = old[t] + g * forcing[t];
            }
          midpoint = state.thickness;
          midpoint.add(0.5 * g * dt, state.thickness_rate);
          trapezoidal_substep(state, old, g * dt, midpoint, context, substeps[0]);
          const double a = 1 / (g * (2 - g)), b = (1 - g) * (1 - g) * a;
          // The coefficients of the BDF2 solve at the new time, extrapolated
          // from the two states.
          // (Linear; extrapolating log h instead was measured less stable.)
          midpoint = state.thickness;
          midpoint.sadd(1 / g, -(1 - g) / g, previous);
          state.thickness.sadd(a, -b, previous);
          for (unsigned int t = 0; t < old.size(); ++t)
            state.velocity[t] = a * state.velocity[t] - b * old[t] + w * forcing[t];
          euler_substep(state, w * dt, midpoint, context, substeps[1]);
          // The combination conserves mass only up to its own round-off,
          // which would accumulate (1.7e-13 in 2400 steps): put back.
          for (unsigned int i = 0; i < state.fem->n_dofs(); ++i)
            rhs[i] = state.fem->lumped_mass()[i] * previous[i];
          state.report.mass_fixup =
            std::max(state.report.mass_fixup, conserve_mass(*state.fem, state.thickness));
        }
      // The scheme has no rate of its own: the rate it reports (VTU
      // thickness_rate, wave energy, the next midpoint) is the step's
      // (h+ - h) / dt.
      state.thickness_rate = state.thickness;
      state.thickness_rate -= previous;
      state.thickness_rate /= dt;
    }

  private:
    enum class Method
    {
      backward_euler,
      trapezoidal,
      tr_bdf2
    };
    /// TR-BDF2's first stage length, 2 - sqrt 2 (the same matrix form in
    /// both stages' error constants).
    static constexpr double bdf_gamma = 0.58578643762690495;

    struct Substep
    {
      double                       fraction    = 1; ///< of dt
      bool                         trapezoidal = false;
      double                       drag        = 1; ///< implicit drag factor
      dealii::SparseMatrix<double> system;
      SPDSolver                    solver;
    };

    /// Backward Euler over tau from (h, u~ = state.velocity), the thickness
    /// coefficients (h_T, the well-balanced correction) from @p coefficient.
    void euler_substep(FilmState &state, double tau, const Vector &coefficient, FlowContext &context,
                       Substep &sub)
    {
      const SurfaceFEM &fem = *state.fem;
      triangle_thickness(fem, coefficient, h_T);
      if (context.well_balanced)
        add_pressure_balance(fem, coefficient, h_T, tau * c2, state.velocity);
      if (upwind)
        solve_upwind(state, tau, sub.drag);
      else
        {
          flux.resize(fem.n_cells());
          for (unsigned int t = 0; t < fem.n_cells(); ++t)
            flux[t] = h_T[t] * state.velocity[t];
          fem.divergence(flux, divergence);
          mass.vmult(rhs, state.thickness);
          rhs.add(-sub.drag * tau, divergence);
          solve(state, sub, context);
        }
      fem.gradient(state.thickness, gradient);
      const double pressure = sub.drag * tau * c2;
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        // A triangle without liquid carries no flow (and no flux).
        state.velocity[t] = h_T[t] > 0 ? sub.drag * state.velocity[t] - (pressure / h_T[t]) * gradient[t]
                                       : Tangent();
    }

    /// The trapezoidal rule over tau from (h, u = @p old), u~ =
    /// state.velocity (u plus the forcing), coefficients from @p coefficient.
    void trapezoidal_substep(FilmState &state, const std::vector<Tangent> &old, double tau,
                             const Vector &coefficient, FlowContext &context, Substep &sub)
    {
      const SurfaceFEM &fem = *state.fem;
      triangle_thickness(fem, coefficient, h_T);
      if (context.well_balanced)
        add_pressure_balance(fem, coefficient, h_T, tau * c2, state.velocity);
      // w: the explicit part of u+ (old pressure, half the drag).
      fem.gradient(state.thickness, gradient);
      const double half_drag = 0.5 * tau * context.damping;
      flux.resize(fem.n_cells());
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        {
          if (!(h_T[t] > 0))
            {
              state.velocity[t] = flux[t] = Tangent();
              continue;
            }
          state.velocity[t] =
            sub.drag * (state.velocity[t] - half_drag * old[t] - (0.5 * tau * c2 / h_T[t]) * gradient[t]);
          flux[t] = (0.5 * h_T[t]) * (old[t] + state.velocity[t]);
        }
      fem.divergence(flux, divergence);
      mass.vmult(rhs, state.thickness);
      rhs.add(-tau, divergence);
      solve(state, sub, context);
      fem.gradient(state.thickness, gradient);
      const double pressure = 0.5 * sub.drag * tau * c2;
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        if (h_T[t] > 0)
          state.velocity[t] -= (pressure / h_T[t]) * gradient[t];
    }

    void solve(FilmState &state, const Substep &sub, const FlowContext &context)
    {
      // The old thickness is the CG start: a few iterations suffice.
      sub.solver.solve(rhs, state.thickness);
      state.report.add_solve(sub.solver.last_iterations(), sub.solver.last_relative_residual());
      const double fixup      = conserve_mass(*state.fem, state.thickness);
      state.report.mass_fixup = std::max(state.report.mass_fixup, fixup);
      if (fixup > max_round_off_fixup)
        {
          std::ostringstream msg;
          msg << "linear solver: the solve left a residual worth " << fixup
              << " of the film mass (more than round-off, " << max_round_off_fixup
              << "); CG stopped at " << sub.solver.last_relative_residual()
              << " of the initial residual: lower Linear solver/Tolerance (now "
              << context.solver.tolerance << ")";
          throw NumericalBreakdown(msg.str());
        }
    }

    /// A mass correction larger than this (relative, per step) is not
    /// round-off but an inaccurate solve, and stops the run.
    static constexpr double max_round_off_fixup = 1e-9;

    /// K~: K with its positive off-diagonal entries (obtuse angles) moved
    /// onto the diagonal, times @p factor, added to @p out. Symmetric with
    /// zero row sums like K, and with no positive off-diagonal.
    static void add_without_positive_off_diagonals(const dealii::SparseMatrix<double> &K, double factor,
                                                   dealii::SparseMatrix<double> &out)
    {
      for (unsigned int i = 0; i < K.m(); ++i)
        for (auto e = K.begin(i); e != K.end(i); ++e)
          {
            const unsigned int j = e->column();
            if (j == i)
              continue;
            const double k = std::min(e->value(), 0.);
            out.add(i, j, factor * k);
            out.add(i, i, -factor * k);
          }
    }

    /// The upwind step: A = fixed + d dt L(u~), L = N + B, with N_ik the
    /// P1 matrix of the flux h_T u~ (N h = D(h_T u~), columns summing to
    /// zero) and B_ik = -max(N_ik, 0, N_ki) (i != k), B_ii = -sum B_ik the
    /// least diffusion that leaves no positive off-diagonal.
    void solve_upwind(FilmState &state, double dt, double drag)
    {
      const SurfaceFEM &fem = *state.fem;
      if (transport.empty())
        transport.reinit(fem.sparsity_pattern());
      else
        transport = 0;
      for (unsigned int t = 0; t < fem.n_cells(); ++t)
        {
          const auto &v = fem.cell_dofs(t);
          for (unsigned int i = 0; i < 3; ++i)
            {
              const double beta =
                -(fem.cell_areas()[t] / 3) * (state.velocity[t] * fem.shape_gradients(t)[i]);
              for (unsigned int k = 0; k < 3; ++k)
                transport.add(v[i], v[k], beta);
            }
        }
      system.copy_from(fixed);
      const double scale = drag * dt;
      for (unsigned int i = 0; i < transport.m(); ++i)
        for (auto e = transport.begin(i); e != transport.end(i); ++e)
          {
            const unsigned int k = e->column();
            if (k == i)
              {
                system.add(i, i, scale * e->value());
                continue;
              }
            const double n_ik = e->value(), n_ki = transport.el(k, i);
            const double b    = -std::max({n_ik, 0., n_ki});
            system.add(i, k, scale * (n_ik + b));
            system.add(i, i, -scale * b);
          }
      factorisation.initialize(system);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        rhs[i] = fem.lumped_mass()[i] * state.thickness[i];
      factorisation.vmult(state.thickness, rhs);
      state.report.add_solve(1, 0);

      // Round-off only (a direct solve): restored by scaling, which keeps
      // the sign of every value.
      std::vector<double> target(n_components, 0.), now(n_components, 0.);
      for (unsigned int i = 0; i < fem.n_dofs(); ++i)
        {
          target[component[i]] += rhs[i];
          now[component[i]] += fem.lumped_mass()[i] * state.thickness[i];
        }
      double largest = 0;
      for (unsigned int c = 0; c < n_components; ++c)
        if (now[c] > 0)
          largest = std::max(largest, std::abs(target[c] / now[c] - 1));
      if (put_back)
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          if (now[component[i]] > 0)
            state.thickness[i] *= target[component[i]] / now[component[i]];
      state.report.mass_fixup = std::max(state.report.mass_fixup, largest);
    }

    /// Puts back, per component, the mass by which h falls short of
    /// 1^T rhs. An iterative solve leaves a residual r; its sum per component is the
    /// mass it would create. Since A 1_c = M 1_c (K 1_c = 0), adding
    /// (1_c^T r / 1_c^T M 1_c) 1_c removes it exactly. With the tolerance
    /// relative to the step's change this is a round-off correction; its
    /// relative size (largest over components) is returned and reported
    /// (measured before it is applied; without Mass put-back, only measured).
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
      if (put_back)
        for (unsigned int i = 0; i < fem.n_dofs(); ++i)
          h[i] += excess[component[i]] / area[component[i]];
      return largest;
    }

    Method                       method = Method::backward_euler;
    bool                         upwind = false;
    bool                         put_back = true; ///< Mass put-back: apply the round-off corrections
    std::vector<Substep>         substeps;
    std::vector<unsigned int>    component;
    unsigned int                 n_components = 0;
    double                       c2 = 0;
    dealii::SparseMatrix<double> mass, fixed, transport, system;
    dealii::SparseDirectUMFPACK  factorisation;
    Vector                       rhs, divergence, previous, midpoint;
    std::vector<double>          h_T;
    std::vector<Tangent>         flux, gradient, forcing;
  };

  LAMELLA_REGISTER(FlowScheme, CoupledScheme, "coupled",
                   "closure P = rho c^2 h, semi-implicit, mass-conservative by "
                   "construction; drains to the exponential profile (subsection "
                   "Coupled scheme: time integration, positivity-preserving flux).")
} // namespace lamella
