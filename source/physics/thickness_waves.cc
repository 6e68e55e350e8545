#include <deal.II/lac/sparse_matrix.h>

#include <lamella/base/errors.h>
#include <lamella/physics/thickness_waves.h>

#include <cmath>
#include <limits>
#include <random>

namespace lamella
{
  namespace
  {
    /// M^-1 y for a lumped (diagonal) or factored consistent mass.
    class MassInverse
    {
    public:
      void initialize(const SurfaceFEM &fem, bool lumped_mass,
                      const LinearSolverSettings &settings)
      {
        lumped = lumped_mass;
        diag   = &fem.lumped_mass();
        if (!lumped)
          solver.initialize(fem.mass_matrix(), settings);
      }
      void apply(const Vector &y, Vector &x) const
      {
        if (lumped)
          for (unsigned int i = 0; i < y.size(); ++i)
            x[i] = y[i] / (*diag)[i];
        else
          solver.solve(y, x);
      }

    private:
      bool          lumped = true;
      const Vector *diag   = nullptr;
      SPDSolver     solver;
    };

    /// Paper Algorithm 3 step 2: h' += dt c^2 M^-1(-K h), then h += dt h'.
    /// First order, symplectic, stable for dt below 2/(c sqrt(lambda_max)).
    class SymplecticEuler : public WaveIntegrator
    {
    public:
      void initialize(const SurfaceFEM &f, double wave_c2, double step, bool lumped,
                      const std::vector<unsigned int> &fixed_vertices,
                      const LinearSolverSettings &settings, bool estimate_limit) override
      {
        fem   = &f;
        c2    = wave_c2;
        dt    = step;
        fixed = fixed_vertices;
        mass_inverse.initialize(f, lumped, settings);
        if (estimate_limit)
          limit = explicit_stability_limit(f, c2, lumped);
        force.reinit(f.n_dofs());
        accel.reinit(f.n_dofs());
      }

      void step(Vector &h, Vector &rate) override
      {
        fem->stiffness_matrix().vmult(force, h);
        mass_inverse.apply(force, accel);
        rate.add(-dt * c2, accel);
        for (const unsigned int i : fixed)
          rate[i] = 0;
        h.add(dt, rate);
      }

      double stability_limit() const override { return limit; }

    private:
      const SurfaceFEM         *fem = nullptr;
      double                    c2 = 0, dt = 0, limit = 0;
      std::vector<unsigned int> fixed;
      MassInverse               mass_inverse;
      Vector                    force, accel;
    };

    /// Trapezoidal rule on (h, h') (= average-acceleration Newmark):
    /// (M + dt^2 c^2/4 K) h'+ = M h' - dt c^2 K (h + dt/4 h'),
    /// h+ = h + dt/2 (h' + h'+). Second order, energy conserving,
    /// unconditionally stable; the matrix is factored once.
    class CrankNicolson : public WaveIntegrator
    {
    public:
      void initialize(const SurfaceFEM &f, double wave_c2, double step, bool lumped,
                      const std::vector<unsigned int> &fixed_vertices,
                      const LinearSolverSettings &settings, bool) override
      {
        fem    = &f;
        c2     = wave_c2;
        dt     = step;
        fixed  = fixed_vertices;
        system.reinit(f.sparsity_pattern());
        mass.reinit(f.sparsity_pattern());
        if (lumped)
          for (unsigned int i = 0; i < f.n_dofs(); ++i)
            mass.set(i, i, f.lumped_mass()[i]);
        else
          mass.copy_from(f.mass_matrix());
        system.copy_from(mass);
        system.add(0.25 * dt * dt * c2, f.stiffness_matrix());
        // Held vertices: h'+ = 0. Zero their rows and columns (keeping the
        // diagonal) so the system stays symmetric.
        std::vector<bool> held(f.n_dofs(), false);
        for (const unsigned int i : fixed)
          held[i] = true;
        for (unsigned int i = 0; i < f.n_dofs(); ++i)
          for (auto it = system.begin(i); it != system.end(i); ++it)
            if ((held[i] || held[it->column()]) && it->column() != i)
              it->value() = 0;
        solver.initialize(system, settings);
        rhs.reinit(f.n_dofs());
        work.reinit(f.n_dofs());
        next_rate.reinit(f.n_dofs());
      }

      void step(Vector &h, Vector &rate) override
      {
        work = h;
        work.add(0.25 * dt, rate);
        fem->stiffness_matrix().vmult(rhs, work);
        rhs *= -dt * c2;
        mass.vmult_add(rhs, rate);
        for (const unsigned int i : fixed)
          rhs[i] = 0;
        next_rate = rate;
        solver.solve(rhs, next_rate);
        h.add(0.5 * dt, rate, 0.5 * dt, next_rate);
        rate = next_rate;
      }

      double stability_limit() const override
      {
        return std::numeric_limits<double>::infinity();
      }

      std::pair<unsigned int, double> last_solve() const override
      {
        return {solver.last_iterations(), solver.last_relative_residual()};
      }

    private:
      const SurfaceFEM            *fem = nullptr;
      double                       c2 = 0, dt = 0;
      std::vector<unsigned int>    fixed;
      dealii::SparseMatrix<double> mass, system;
      SPDSolver                    solver;
      Vector                       rhs, work, next_rate;
    };
  } // namespace

  double wave_energy(const SurfaceFEM &fem, double c2, const Vector &h, const Vector &rate)
  {
    return 0.5 * (fem.mass_matrix().matrix_norm_square(rate) +
                  c2 * fem.stiffness_matrix().matrix_norm_square(h));
  }

  double explicit_stability_limit(const SurfaceFEM &fem, double c2, bool lumped,
                                  unsigned int iterations)
  {
    // Power iteration on M^-1 K; its Rayleigh quotient approaches
    // lambda_max from below, so the limit is approached from above.
    MassInverse inverse;
    inverse.initialize(fem, lumped, LinearSolverSettings());
    Vector x(fem.n_dofs()), Kx(fem.n_dofs());
    std::mt19937 random(7);
    std::uniform_real_distribution<double> uniform(-1, 1);
    for (auto &v : x)
      v = uniform(random);
    for (unsigned int k = 0; k < iterations; ++k)
      {
        fem.stiffness_matrix().vmult(Kx, x);
        inverse.apply(Kx, x);
        x /= x.l2_norm();
      }
    // Rayleigh quotient of the final iterate in the M inner product.
    fem.stiffness_matrix().vmult(Kx, x);
    const double xKx = x * Kx;
    double       xMx = 0;
    if (lumped)
      for (unsigned int i = 0; i < x.size(); ++i)
        xMx += fem.lumped_mass()[i] * x[i] * x[i];
    else
      xMx = fem.mass_matrix().matrix_norm_square(x);
    return 2. / std::sqrt(c2 * xKx / xMx);
  }

  LAMELLA_REGISTER(WaveIntegrator, SymplecticEuler, "symplectic euler",
                   "the paper's explicit step (Algorithm 3): first order, stable "
                   "below dt = 2/(c sqrt(lambda_max)) ~ dx/c.")
  LAMELLA_REGISTER(WaveIntegrator, CrankNicolson, "crank nicolson",
                   "implicit trapezoidal rule: second order, energy conserving, "
                   "unconditionally stable; one factored solve per step.")

  void ThicknessWaves::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Thickness waves");
    prm.declare_entry("Integrator", "crank nicolson",
                      dealii::Patterns::Selection(Registry<WaveIntegrator>::names()),
                      "Time integrator of d2h/dt2 = c^2 lap h." +
                        Registry<WaveIntegrator>::documentation());
    prm.declare_entry("Mass matrix", "lumped", dealii::Patterns::Selection("lumped|consistent"),
                      "'lumped': barycentric vertex areas (diagonal, cheap). "
                      "'consistent': the full P1 mass matrix (less dispersion; "
                      "the explicit step then solves with it every step).");
    prm.declare_entry("Fixed-thickness wires", "",
                      dealii::Patterns::List(dealii::Patterns::Integer(0, 255)),
                      "Wire ids (gmsh physical curves, generator sides) where the "
                      "thickness is held at its initial value. Other wires are "
                      "no-flux (natural condition).");
    prm.declare_entry("Check stability limit", "true", dealii::Patterns::Bool(),
                      "For the explicit integrator: refuse to start when the time "
                      "step exceeds the estimated stability limit. When false, the "
                      "run starts and is stopped by the blow-up detector instead.");
    prm.leave_subsection();
  }

  void ThicknessWaves::parse_parameters(Parameters &prm)
  {
    solver.parse_parameters(prm);
    Subsection s(prm, "Thickness waves");
    integrator_name = prm.get("Integrator");
    lumped          = prm.get("Mass matrix") == "lumped";
    check_stability = prm.get_bool("Check stability limit");
    for (const auto &id : prm.get_list("Fixed-thickness wires"))
      fixed_wires.insert(std::stoi(id));
  }

  void ThicknessWaves::initialize(FilmState &state, double dt)
  {
    geometry_seen = state.geometry_version;
    fixed         = fixed_wires.empty() ? std::vector<unsigned int>() : state.fem->wire_vertices(fixed_wires);
    integrator = Registry<WaveIntegrator>::create(integrator_name);
    integrator->initialize(*state.fem, state.material.wave_speed_squared(), dt, lumped,
                           fixed, solver);
    for (const unsigned int i : fixed)
      state.thickness_rate[i] = 0;
    if (check_stability)
      require_stable_step(dt, integrator->stability_limit(),
                          "the '" + integrator_name + "' thickness-wave integrator",
                          "use a smaller step or 'crank nicolson'");
  }

  void ThicknessWaves::advance(FilmState &state, double dt)
  {
    if (state.geometry_version != geometry_seen)
      {
        geometry_seen = state.geometry_version;
        integrator->initialize(*state.fem, state.material.wave_speed_squared(), dt, lumped, fixed, solver, false);
      }
    integrator->step(state.thickness, state.thickness_rate);
    const auto [iterations, residual] = integrator->last_solve();
    state.report.add_solve(iterations, residual);
  }

  std::string ThicknessWaves::diagnose(const FilmState &, double dt) const
  {
    return integrator ? stability_note(dt, integrator->stability_limit(),
                                       "the explicit wave step (2/(c sqrt(lambda_max)))")
                      : "";
  }

  LAMELLA_REGISTER(Stage, ThicknessWaves, "thickness waves",
                   "capillary thickness waves d2h/dt2 = c^2 lap h (eq. 24), "
                   "subsection Thickness waves.")
} // namespace lamella
