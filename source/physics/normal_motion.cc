#include <deal.II/base/parallel.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>

#include <lamella/base/errors.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/normal_motion.h>

#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

namespace lamella
{
  void NormalMotion::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Normal motion");
    prm.declare_entry("Integrator", "semi-implicit", Patterns::Selection("semi-implicit|symplectic euler"),
                      "'semi-implicit': surface tension implicit in the positions (one SPD solve per "
                      "step, with Normal motion/Solver), stable at any step. 'symplectic euler': "
                      "explicit, as the paper (Algorithm 1); stable below dt = 2/sqrt(lambda_max(2 "
                      "sigma D^-1 K)), D = diag(rho h A), estimated at start-up.");
    prm.declare_entry("Damping rate", "0", Patterns::Double(0),
                      "gamma_n [1/s]: linear drag on the normal velocity, implicit.");
    prm.declare_entry("Solver", "cg", Patterns::Selection("cg|amg|direct"),
                      "Linear solver of the semi-implicit step (its matrix changes every step): "
                      "'cg' (Jacobi), 'amg' (Trilinos ML) or 'direct' (UMFPACK, refactored each step). "
                      "Tolerance and iteration cap from Linear solver (whose Method is the other stages' "
                      "and not read here). Read only with Integrator = semi-implicit.");
    prm.declare_entry("Preconditioner reuse", "20", Patterns::Integer(1),
                      "Read only with Integrator = semi-implicit and Solver = amg: the multigrid "
                      "hierarchy is rebuilt every this many steps "
                      "(the matrix changes slowly as the surface moves; CG still solves with the "
                      "current matrix to the tolerance). A resumed run matches the uninterrupted one "
                      "to the solver tolerance, bit for bit only with 'cg' or 'direct'.");
    prm.declare_entry("Weight", "true", Patterns::Bool(),
                      "The film's weight rho h g (Physics/Gravity) in the normal motion. A free bubble "
                      "then falls (the model has no air drag or buoyancy): false keeps gravity for the "
                      "other stages only, as for a bubble held in place.");
    prm.declare_entry("Check stability limit", "true", Patterns::Bool(),
                      "For the explicit integrator: refuse to start above the estimated limit.");
    prm.declare_entry("Bubble volumes", "", Patterns::Anything(),
                      "Target air volumes [m^3] as 'region: volume' pairs (e.g. '1: 2e-5, 2: 1.5e-5'); "
                      "bubbles not listed keep their initial volume. Reached linearly over Volume "
                      "change time (inflate, deflate). A region that is no bubble of the mesh is refused.");
    prm.declare_entry("Volume change time", "1", Patterns::Double(0),
                      "Time [s] over which the listed Bubble volumes are reached; it must be longer than "
                      "one time step (a change within one step is an impulse: the whole change in the "
                      "first step). Read only with Bubble volumes.");
    prm.declare_entry("Tangential relaxation", "0", Patterns::Double(0, 1),
                      "Fraction of the way each vertex moves per step towards the centroid of its "
                      "triangles, tangentially (along its border on a Plateau border; junctions and "
                      "wires stay): keeps triangles shaped under moderate deformation. The slide moves "
                      "the mesh, not the film: the thickness is re-sampled at the slid vertices (a "
                      "uniform film stays uniform; each component keeps its liquid exactly), not "
                      "stretched. 0: none.");
    prm.declare_entry("Clearance", "true", Patterns::Bool(),
                      "Step limiting that keeps films apart: a vertex whose move (step and air-volume "
                      "correction) would be more than a third of its clearance (the gap to a nearby "
                      "triangle of another film, or of its own film where that folds, that the step's "
                      "relative moves could close) moves only that far, its normal velocity scaled down "
                      "alike (an inelastic contact); the air volumes are restored by the other vertices. "
                      "No two films pass through each other in a step. Costs a swept-box search per step "
                      "on meshes of several films (doc/motion.md); nothing on one film, whose folds are "
                      "left to Minimum quality.");
    prm.declare_entry("Hold slivers", "false", Patterns::Bool(),
                      "A vertex whose step would squeeze one of its triangles below twice the Minimum "
                      "quality (and worse than it was) is held for the step (no move, its normal velocity "
                      "0, the air volumes restored by the others): where the 'remesh' stage cannot mend a "
                      "sliver (a junction of an unstable shape), it waits for the films about it instead of "
                      "stopping the run; a triangle below Minimum quality then stops the run only where the "
                      "step made it worse. This changes the motion there, so it is off unless a scene asks: "
                      "without it such a run stops with the quality diagnosis. Counted per step in "
                      "diagnostics.csv (slivers_held).");
    prm.declare_entry("Minimum quality", "0.05", Patterns::Double(0, 1),
                      "The run stops when a triangle's shape quality (4 sqrt(3) area / sum of squared "
                      "edges, 1 equilateral) falls below this (the 'remesh' stage keeps it above). An input "
                      "mesh already below it is refused at start-up unless Tangential relaxation may "
                      "even it out.");
    prm.leave_subsection();
  }

  void NormalMotion::parse_parameters(Parameters &prm)
  {
    solver_settings.parse_parameters(prm);
    Subsection s(prm, "Normal motion");
    integrator         = prm.get("Integrator");
    damping            = prm.get_double("Damping rate");
    solver_settings.method = prm.get("Solver");
    check_stability    = prm.get_bool("Check stability limit");
    weight             = prm.get_bool("Weight");
    preconditioner_reuse = prm.get_integer("Preconditioner reuse");
    volume_change_time = prm.get_double("Volume change time");
    relaxation         = prm.get_double("Tangential relaxation");
    minimum_quality    = prm.get_double("Minimum quality");
    keep_clearance     = prm.get_bool("Clearance");
    keep_shape         = prm.get_bool("Hold slivers");
    // What initialize() checks against the mesh and dt, blamed on its line.
    for (const char *entry : {"Bubble volumes", "Volume change time", "Minimum quality"})
      origin[entry] = prm.describe(entry);
    for (const auto &item : dealii::Utilities::split_string_list(prm.get("Bubble volumes"), ','))
      {
        const auto colon = item.find(':');
        try
          {
            if (colon == std::string::npos)
              throw std::invalid_argument("no ':'");
            const int    region = std::stoi(item.substr(0, colon));
            const double volume = std::stod(item.substr(colon + 1));
            if (region <= 0 || !(volume > 0) || !std::isfinite(volume))
              throw std::invalid_argument("range");
            requested_volume[region] = volume;
          }
        catch (const std::exception &)
          {
            prm.fail("Bubble volumes", "expected 'region: volume' pairs with region > 0 and volume > 0 [m^3], got '" +
                                         item + "'");
          }
      }
  }

  double NormalMotion::explicit_stability_limit(const FilmState &state, unsigned int iterations)
  {
    const SurfaceFEM &fem   = *state.fem;
    const double      sigma = state.material.surface_tension;
    Vector            x(fem.n_dofs()), Kx(fem.n_dofs());
    std::mt19937      random(11);
    std::uniform_real_distribution<double> uniform(-1, 1);
    for (auto &v : x)
      v = uniform(random);
    const auto weight = [&](unsigned int i) {
      return 2 * sigma / (state.material.density * state.thickness[i] * fem.lumped_mass()[i]);
    };
    double lambda = 0;
    for (unsigned int k = 0; k < iterations; ++k)
      {
        fem.stiffness_matrix().vmult(Kx, x);
        double xKx = x * Kx, xDx = 0;
        for (unsigned int i = 0; i < x.size(); ++i)
          {
            xDx += x[i] * x[i] / weight(i);
            x[i] = weight(i) * Kx[i];
          }
        lambda = xKx / xDx;
        x /= x.l2_norm();
      }
    return 2 / std::sqrt(lambda);
  }

  void NormalMotion::initialize(FilmState &state, double dt)
  {
    spaces = std::make_unique<NormalSpaces>(state);
    // The topology does not change while the surface moves.
    component = vertex_components(state.mesh, n_components);
    if (relaxation > 0)
      stars = std::make_unique<VertexStars>(state.mesh);
    air    = std::make_unique<AirVolumes>(state);
    initial_volume = air->volumes(state.mesh);
    for (const auto &[region, volume] : requested_volume)
      if (region >= int(initial_volume.size()) || !(initial_volume[region] > 0))
        {
          std::string bubbles;
          for (const int b : air->bubbles())
            bubbles += (bubbles.empty() ? "" : ", ") + std::to_string(b);
          throw InputError(origin["Bubble volumes"] + ": region " + std::to_string(region) +
                           " is no bubble of this mesh (" +
                           (bubbles.empty() ? std::string("it has none") : "its bubbles: " + bubbles) + ")");
        }
    if (!requested_volume.empty() && !(volume_change_time > dt))
      {
        std::ostringstream msg;
        msg << origin["Volume change time"] << ": the Bubble volumes would be reached within one step "
            << "(Simulation/Time step = " << dt << " s), an impulse rather than a change over time: give "
            << "a time of several steps";
        throw InputError(msg.str());
      }
    // A mesh that starts below the quality the run stops at, with nothing
    // to improve it: the run would stop at step 1, and it is the input's
    // fault, not the motion's. Tangential relaxation may even it out in
    // the first steps (a jiggled square's is); the triangles it starts
    // from are kept, so that if it does not, the stop blames the input.
    unsigned int below = 0, worst = 0;
    input_below.clear();
    for (unsigned int t = 0; t < state.mesh.n_triangles() && state.step == 0; ++t)
      if (const double q = triangle_quality(state.mesh, t); q < minimum_quality)
        {
          ++below;
          input_below[t] = q;
          if (q < triangle_quality(state.mesh, worst))
            worst = t;
        }
    // Only the input is refused: a mesh a remesh made mid-run is the run's.
    if (below > 0 && !(relaxation > 0) && state.step == 0)
      {
        const auto            &v = state.mesh.triangles[worst];
        const dealii::Point<3> c((state.mesh.vertices[v[0]] + state.mesh.vertices[v[1]] + state.mesh.vertices[v[2]]) / 3.);
        std::ostringstream     msg;
        msg << origin["Minimum quality"] << ": the input mesh is below it before anything moved: " << below << " of "
            << state.mesh.n_triangles() << " triangles, the worst triangle " << worst + 1 << " at (" << c[0] << ", "
            << c[1] << ", " << c[2] << ") with shape quality " << triangle_quality(state.mesh, worst)
            << ": list the 'remesh' stage (Remeshing/Improve input mesh), give a more regular mesh, Tangential relaxation to even it "
               "out, or a lower Minimum quality";
        throw InputError(msg.str());
      }
    state.air_volume_target = target_volumes(state.time);
    if (state.normal_velocity.size() != state.mesh.n_vertices())
      state.normal_velocity.assign(state.mesh.n_vertices(), Tangent());

    if (integrator == "symplectic euler")
      {
        limit = explicit_stability_limit(state);
        if (check_stability)
          require_stable_step(dt, limit, "the explicit normal motion (membrane waves)",
                              "use a smaller step or the 'semi-implicit' integrator");
        return;
      }
    // The semi-implicit system's pattern: the scalar stiffness's, with each
    // vertex's unknowns (its normal-space coordinates) coupled to all of its
    // neighbours'.
    const auto &K = state.fem->stiffness_matrix();
    vertex_of.resize(spaces->n_unknowns());
    dealii::DynamicSparsityPattern dsp(spaces->n_unknowns());
    for (unsigned int i = 0; i < state.mesh.n_vertices(); ++i)
      for (unsigned int a = 0; a < spaces->dimension[i]; ++a)
        {
          vertex_of[spaces->offset[i] + a] = i;
          for (auto it = K.begin(i); it != K.end(i); ++it)
            for (unsigned int b = 0; b < spaces->dimension[it->column()]; ++b)
              dsp.add(spaces->offset[i] + a, spaces->offset[it->column()] + b);
        }
    pattern.copy_from(dsp);
    system.reinit(pattern);
  }

  std::vector<double> NormalMotion::target_volumes(double time) const
  {
    std::vector<double> target = initial_volume;
    const double        s      = volume_change_time > 0 ? std::min(1., time / volume_change_time) : 1.;
    for (const auto &[region, volume] : requested_volume)
      target[region] = initial_volume[region] + s * (volume - initial_volume[region]);
    return target;
  }

  void NormalMotion::forces(const FilmState &state, std::vector<double> &inverse_mass, std::vector<Tangent> &force)
  {
    const SurfaceFEM  &fem = *state.fem;
    const unsigned int n   = state.mesh.n_vertices();
    const double       rho = state.material.density, sigma = state.material.surface_tension;
    inverse_mass.resize(n);
    force.assign(n, Tangent());
    // Surface tension of both interfaces: -2 sigma K x, per coordinate.
    Vector coordinate(n), Kx(n);
    for (unsigned int d = 0; d < 3; ++d)
      {
        for (unsigned int i = 0; i < n; ++i)
          coordinate[i] = state.mesh.vertices[i][d];
        fem.stiffness_matrix().vmult(Kx, coordinate);
        for (unsigned int i = 0; i < n; ++i)
          force[i][d] = -2 * sigma * Kx[i];
      }
    for (unsigned int i = 0; i < n; ++i)
      {
        const double m  = rho * state.thickness[i] * fem.lumped_mass()[i];
        inverse_mass[i] = 1 / m;
        if (weight)
          force[i] += m * state.material.gravity;
      }
    // The bubbles' pressures that balance these forces against volume
    // change (a bubble at rest: its Laplace pressure); the volume
    // correction after the step adds what the step's motion needs.
    if (!air->bubbles().empty())
      {
        const auto pressure = air->balancing_pressures(state.mesh, force, *spaces, inverse_mass);
        std::vector<std::vector<std::pair<unsigned int, Tangent>>> g;
        air->gradients(state.mesh, g);
        for (unsigned int i = 0; i < n; ++i)
          for (const auto &[b, gb] : g[i])
            force[i] += pressure[air->bubbles()[b]] * gb;
      }
  }

  void NormalMotion::step_explicit(FilmState &state, double dt, const std::vector<double> &inverse_mass,
                                   const std::vector<Tangent> &force)
  {
    const double drag = 1 / (1 + damping * dt);
    for (unsigned int i = 0; i < state.mesh.n_vertices(); ++i)
      state.normal_velocity[i] =
        drag * spaces->project(i, state.normal_velocity[i] + dt * inverse_mass[i] * force[i]);
  }

  void NormalMotion::step_semi_implicit(FilmState &state, double dt, const std::vector<double> &inverse_mass,
                                        const std::vector<Tangent> &force)
  {
    // (M (1 + gamma dt) + 2 sigma dt^2 B^T K B) w+ = M w + dt B^T f, the
    // surface tension at x + dt v+ (f holds it at x); v+ = B w+.
    const auto        &K     = state.fem->stiffness_matrix();
    const NormalSpaces &S    = *spaces;
    const double       sigma = state.material.surface_tension;
    const double       scale = 2 * sigma * dt * dt;
    dealii::parallel::apply_to_subranges(
      0u, spaces->n_unknowns(),
      [&](unsigned int begin, unsigned int end) {
        for (unsigned int r = begin; r < end; ++r)
          {
            const unsigned int i = vertex_of[r], a = r - S.offset[i];
            for (auto it = K.begin(i); it != K.end(i); ++it)
              {
                const unsigned int j = it->column();
                for (unsigned int b = 0; b < S.dimension[j]; ++b)
                  {
                    double value = scale * it->value() * (S.basis[i][a] * S.basis[j][b]);
                    if (j == i && a == b)
                      value += (1 + damping * dt) / inverse_mass[i];
                    system.set(r, S.offset[j] + b, value);
                  }
              }
          }
      },
      256);
    Vector rhs(S.n_unknowns()), w(S.n_unknowns());
    for (unsigned int i = 0; i < state.mesh.n_vertices(); ++i)
      for (unsigned int a = 0; a < S.dimension[i]; ++a)
        {
          const Tangent &e = S.basis[i][a];
          w[S.offset[i] + a]   = state.normal_velocity[i] * e;
          rhs[S.offset[i] + a] = w[S.offset[i] + a] / inverse_mass[i] + dt * (force[i] * e);
        }
    const auto filled = std::chrono::steady_clock::now();
    // The AMG hierarchy of an earlier step's matrix (same pattern, values
    // changed a little) still preconditions this one well: rebuilt only
    // every Preconditioner reuse steps (counted in the run's steps, so a
    // resumed run rebuilds at the same steps after its first). Jacobi reads
    // the current diagonal.
    if (solver_settings.method != "amg" || !preconditioner_built || state.step % preconditioner_reuse == 0)
      solver.initialize(system, solver_settings);
    preconditioner_built = true;
    solver.solve(rhs, w);
    seconds["velocity step: solve"] += std::chrono::duration<double>(std::chrono::steady_clock::now() - filled).count();
    state.report.add_solve(solver.last_iterations(), solver.last_relative_residual());
    for (unsigned int i = 0; i < state.mesh.n_vertices(); ++i)
      {
        Tangent v;
        for (unsigned int a = 0; a < S.dimension[i]; ++a)
          v += w[S.offset[i] + a] * S.basis[i][a];
        state.normal_velocity[i] = v;
      }
  }

  std::vector<Tangent> NormalMotion::volume_correction(const FilmState &state, double dt,
                                                       const std::vector<Tangent> &relax,
                                                       const std::vector<double>  &weight) const
  {
    const unsigned int   n = state.mesh.n_vertices();
    std::vector<Tangent> correction(n);
    if (air->bubbles().empty())
      return correction;
    std::vector<dealii::Point<3>> corrected(state.mesh.vertices);
    for (unsigned int i = 0; i < n; ++i)
      corrected[i] += dt * state.normal_velocity[i] + (relax.empty() ? Tangent() : relax[i]);
    const std::vector<dealii::Point<3>> unconstrained = corrected;
    air->correct(state.mesh, corrected, *spaces, weight, state.air_volume_target);
    for (unsigned int i = 0; i < n; ++i)
      correction[i] = corrected[i] - unconstrained[i];
    return correction;
  }

  void NormalMotion::hold_to_clearance(FilmState &state, double dt, std::vector<Tangent> &relax,
                                       std::vector<double> &weight, std::vector<Tangent> &correction)
  {
    const unsigned int n       = state.mesh.n_vertices();
    const auto         move_of = [&](unsigned int i) {
      return dt * state.normal_velocity[i] + (relax.empty() ? Tangent() : relax[i]);
    };
    // The pairs found for twice the first moves: the corrections grow
    // where vertices are held.
    std::vector<Tangent> move(n);
    for (unsigned int i = 0; i < n; ++i)
      move[i] = move_of(i) + correction[i];
    FilmClearance gaps(state.mesh, move, 2);
    for (unsigned int round = 0; round < 5; ++round)
      {
        const auto clearance = gaps.clearance(move);
        bool       held      = false;
        for (unsigned int i = 0; i < n; ++i)
          if (weight[i] > 0 && 3 * move[i].norm() > clearance[i])
            {
              // The vertex goes a third of its clearance (its own move cut
              // short: an inelastic contact), and the air volumes are
              // restored by the others.
              if (const double length = move_of(i).norm(); 3 * length > clearance[i])
                {
                  const double scale = clearance[i] / (3 * length);
                  state.normal_velocity[i] *= scale;
                  if (!relax.empty())
                    relax[i] *= scale;
                }
              weight[i] = 0;
              held      = true;
              ++state.report.clearance_limited;
            }
        if (!held)
          return;
        correction = correction_with_held(state, dt, relax, weight, "clearance: the vertices near vertex ",
                                          " are all held against other films, so the air volume there cannot "
                                          "be restored (try a smaller time step, or Clearance = false)");
        for (unsigned int i = 0; i < n; ++i)
          move[i] = move_of(i) + correction[i];
      }
  }

  std::vector<Tangent> NormalMotion::correction_with_held(const FilmState &state, double dt,
                                                         const std::vector<Tangent> &relax,
                                                         const std::vector<double> &weight, const std::string &who,
                                                         const std::string &try_instead) const
  {
    std::vector<Tangent> correction = volume_correction(state, dt, relax, weight);
    // A bubble all of whose vertices are held has no one left to restore
    // its volume (a singular correction).
    for (unsigned int i = 0; i < correction.size(); ++i)
      if (!std::isfinite(correction[i].norm_square()))
        throw NumericalBreakdown(who + std::to_string(i) + try_instead);
    return correction;
  }

  void NormalMotion::hold_slivers(FilmState &state, double dt, std::vector<Tangent> &relax,
                                  std::vector<double> &weight, std::vector<Tangent> &correction)
  {
    const SurfaceMesh &mesh  = state.mesh;
    const double       guard = 2 * minimum_quality;
    const auto         at    = [&](unsigned int i) {
      return mesh.vertices[i] + dt * state.normal_velocity[i] + (relax.empty() ? Tangent() : relax[i]) + correction[i];
    };
    for (unsigned int round = 0; round < 5; ++round)
      {
        bool held = false;
        for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
          {
            const auto  &v = mesh.triangles[t];
            const double q = shape_quality(at(v[0]), at(v[1]), at(v[2]));
            if (!(q < guard && q < triangle_quality(mesh, t)))
              continue;
            for (const unsigned int i : v)
              if (weight[i] > 0 || state.normal_velocity[i].norm_square() > 0)
                {
                  state.normal_velocity[i] = Tangent();
                  if (!relax.empty())
                    relax[i] = Tangent();
                  weight[i] = 0;
                  held      = true;
                  ++state.report.slivers_held;
                }
          }
        if (!held)
          return;
        correction = correction_with_held(state, dt, relax, weight, "hold slivers: the vertices near vertex ",
                                          " are all held, so the air volume there cannot be restored (try "
                                          "Hold slivers = false, or the 'remesh' stage)");
      }
  }

  void NormalMotion::advance(FilmState &state, double dt)
  {
    PartClock  clock(seconds);
    const auto lap = [&](const std::string &part) { clock.lap(part); };
    if (spaces->dimension.size() != state.mesh.n_vertices())
      throw NumericalBreakdown("normal motion: the mesh changed its vertices without the time loop rebuilding this stage");
    spaces->update(state);
    std::vector<double>  inverse_mass;
    std::vector<Tangent> force;
    forces(state, inverse_mass, force);
    lap("forces");
    if (integrator == "symplectic euler")
      step_explicit(state, dt, inverse_mass, force);
    else
      step_semi_implicit(state, dt, inverse_mass, force);
    lap("velocity step");

    // Positions: the film's step, then tangential relaxation (a slide of
    // the mesh along the film, which moves no liquid), then the air
    // volumes restored at the slid positions (a motion of the film again),
    // with the vertices that would come too near another film held.
    std::vector<Tangent> relax;
    if (relaxation > 0)
      relax = tangential_relaxation(state, *spaces, relaxation);
    state.air_volume_target = target_volumes(state.time + dt);
    std::vector<double>  weight     = inverse_mass;
    std::vector<Tangent> correction = volume_correction(state, dt, relax, weight);
    lap("air volume");
    // Slivers first: the clearance then checks the moves as they are.
    if (keep_shape)
      hold_slivers(state, dt, relax, weight, correction);
    lap("slivers");
    if (keep_clearance)
      hold_to_clearance(state, dt, relax, weight, correction);
    lap("clearance");
    // The clearance's corrections move the others more: checked again.
    if (keep_shape && keep_clearance)
      hold_slivers(state, dt, relax, weight, correction);
    lap("slivers");
    // With slivers held, a sliver the step did not make worse (held, or
    // opening up) is the remesh's to mend, not a reason to stop.
    std::vector<double> quality_before;
    if (keep_shape)
      for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
        quality_before.push_back(triangle_quality(state.mesh, t));
    std::vector<dealii::Point<3>> x(state.mesh.vertices);
    for (unsigned int i = 0; i < x.size(); ++i)
      {
        x[i] += dt * state.normal_velocity[i] + correction[i];
        state.normal_velocity[i] += correction[i] / dt;
      }
    move_surface(state, x, relax.empty() ? nullptr : &relax, &component, n_components, stars.get());
    lap("move surface");

    double       worst = 1;
    unsigned int where = 0;
    for (unsigned int t = 0; t < state.mesh.n_triangles(); ++t)
      if (const double q = triangle_quality(state.mesh, t); q < worst && (!keep_shape || q < quality_before[t]))
        {
          worst = q;
          where = t;
        }
    if (worst < minimum_quality)
      {
        const auto        &v = state.mesh.triangles[where];
        const dealii::Point<3> c((state.mesh.vertices[v[0]] + state.mesh.vertices[v[1]] + state.mesh.vertices[v[2]]) / 3.);
        std::ostringstream msg;
        msg << "mesh quality: triangle " << where + 1 << " at (" << c[0] << ", " << c[1] << ", " << c[2]
            << ") has shape quality " << worst << ", below Normal motion/Minimum quality = " << minimum_quality;
        if (const auto input = input_below.find(where); input != input_below.end())
          msg << ": it was " << input->second << " in the input mesh (" << input_below.size()
              << " triangles were below) and Tangential relaxation has not lifted it; give a more regular "
                 "mesh, the 'remesh' stage or a lower Minimum quality";
        else
          msg << " (the surface deformed more than its mesh can follow: list the 'remesh' stage, or try "
                 "Normal motion/Tangential relaxation or a finer mesh)";
        throw NumericalBreakdown(msg.str());
      }
    lap("quality");
  }

  std::string NormalMotion::diagnose(const FilmState &, double dt) const
  {
    return integrator == "symplectic euler" ? stability_note(dt, limit, "the explicit normal motion") : "";
  }

  LAMELLA_REGISTER(Stage, NormalMotion, "normal motion",
                   "the film moves normally under surface tension, air pressure and gravity (eq. 18), "
                   "bubbles keep their air volume, the thickness follows the stretching; subsection "
                   "Normal motion.")
} // namespace lamella
