#include <deal.II/base/utilities.h>

#include <lamella/base/errors.h>
#include <lamella/physics/film_flow.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <limits>

namespace lamella
{
  double FlowScheme::stability_limit() const
  {
    return std::numeric_limits<double>::infinity();
  }

  void FilmFlow::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Film flow");
    prm.declare_entry("Scheme", "coupled", Patterns::Selection(Registry<FlowScheme>::names()),
                      "How thickness and flow are coupled (MODEL.md section 3)." +
                        Registry<FlowScheme>::documentation());
    prm.declare_entry("Force", "0; 0; 0", Patterns::Anything(),
                      "Extra body acceleration [m/s^2] as three muParser expressions of "
                      "x, y, z, t separated by ';' (e.g. wind); its tangential part is "
                      "used. Constants from Initial conditions/Function constants.");
    prm.declare_entry("Damping rate", "0", Patterns::Double(0),
                      "gamma [1/s]: linear drag -gamma u, implicit in the velocity "
                      "update (viscous/air drag heuristic; 0 = none).");
    prm.declare_entry("Mass matrix", "lumped", Patterns::Selection("lumped|consistent"),
                      "Mass matrix of the thickness update: lumped (vertex areas) or "
                      "consistent P1.");
    prm.declare_entry("Pressure form", "well-balanced", Patterns::Selection("well-balanced|centred"),
                      "Pressure force of the coupled scheme (the split scheme has its "
                      "own). 'centred': -c^2 G h+ / h_T, the P0 gradient of the new "
                      "thickness over the old triangle mean; at the exponential "
                      "equilibrium it misses gravity by a first-order residue that "
                      "drag balances, a steady spurious velocity (mm/s on 32x32 "
                      "cells). 'well-balanced': plus the explicit dt c^2 (G h / h_T "
                      "- G log h) at the old thickness, so at rest the force is "
                      "-c^2 G log h, which cancels g_t exactly on the P1 exponential: "
                      "u = 0 to round-off at rest on any mesh, orientation, curved "
                      "film or foam (with the weak wire condition). Both conserve "
                      "mass to round-off; triangles with a vertex at h <= 0 use the "
                      "centred force. Measured in doc/flow.md.");
    prm.declare_entry("Wire condition", "weak", Patterns::Selection("weak|strong"),
                      "No flow through a wire. 'weak': the weak divergence has no "
                      "boundary flux, so no mass crosses a wire (to round-off) and "
                      "traces stop there; the P0 velocity of wire triangles is left "
                      "free (the natural condition, second order). 'strong': also "
                      "remove the velocity component normal to the wire in every wire "
                      "triangle, as the paper does (section 4.1); this over-constrains "
                      "one layer of P0 velocities and costs accuracy (measured in "
                      "doc/flow.md).");
    prm.declare_entry("Check stability limit", "true", Patterns::Bool(),
                      "Refuse to start when dt exceeds the estimated stability limit of "
                      "an explicit scheme (split scheme's wave step).");
    prm.leave_subsection();

    Registry<FlowScheme>::declare_all(prm);
  }

  void FilmFlow::parse_parameters(Parameters &prm)
  {
    context.solver.parse_parameters(prm);
    std::map<std::string, double> constants;
    {
      Subsection s(prm, "Initial conditions");
      constants = parse_constants(prm, "Function constants");
    }
    {
      Subsection s(prm, "Film flow");
      scheme_name = prm.get("Scheme");
      context.damping         = prm.get_double("Damping rate");
      context.lumped_mass     = prm.get("Mass matrix") == "lumped";
      context.check_stability = prm.get_bool("Check stability limit");
      strong_wires            = prm.get("Wire condition") == "strong";
      context.well_balanced   = prm.get("Pressure form") == "well-balanced";
      if (!is_zero_expression(prm.get("Force")))
        force = parse_expression(prm, "Force", constants, 3);
    }
    advection.parse_parameters(prm);
    scheme = Registry<FlowScheme>::create(scheme_name);
    scheme->parse_parameters(prm);
  }

  void FilmFlow::initialize(FilmState &state, double dt)
  {
    geometry_seen = state.geometry_version;
    context.fem   = state.fem.get();
    context.wires = std::make_unique<WireCondition>(*state.fem);
    if (advection.method != "none")
      context.advection = std::make_unique<SemiLagrangianAdvection>(*state.fem, 4096, advection.branch_at_junctions);
    if (strong_wires)
      context.wires->apply(state.velocity);
    scheme->initialize(state, dt, context);
    if (context.check_stability)
      require_stable_step(dt, scheme->stability_limit(),
                          "the '" + scheme_name + "' scheme's explicit wave step",
                          "use a smaller step or the 'coupled' scheme");
  }

  void FilmFlow::advance(FilmState &state, double dt)
  {
    PartClock  clock(seconds);
    const auto lap = [&](const std::string &part) { clock.lap(part); };
    if (state.geometry_version != geometry_seen)
      {
        // The surface moved: what depends on its shape, anew.
        geometry_seen = state.geometry_version;
        context.wires = std::make_unique<WireCondition>(*state.fem);
        if (context.advection)
          context.advection->update_geometry();
        scheme->refresh(state, dt, context);
        lap("geometry refresh");
      }
    if (context.advection)
      {
        context.advection->prepare(state.velocity, dt,
                                   advection.method == "bfecc" ? AdvectionScheme::bfecc
                                                               : AdvectionScheme::semi_lagrangian,
                                   advection.limiter);
        std::vector<Tangent> advected;
        context.advection->advect(state.velocity, advected);
        state.velocity.swap(advected);
        lap("advection of u");
      }
    if (scheme->uses_old_velocity())
      context.velocity_before_forces = state.velocity;
    // At the step's midpoint: second order for a time-dependent force.
    add_body_forces(*state.fem, state.material.gravity, force.get(), state.time + 0.5 * dt, dt,
                    state.velocity);
    if (strong_wires)
      context.wires->apply(state.velocity);
    lap("forces");
    scheme->advance(state, dt, context);
    if (strong_wires)
      context.wires->apply(state.velocity);
    lap("scheme " + scheme_name);
  }

  std::string FilmFlow::diagnose(const FilmState &state, double dt) const
  {
    if (!scheme)
      return "";
    std::string note = stability_note(dt, scheme->stability_limit(), "the '" + scheme_name + "' scheme");
    // The thickness flux is explicit: it fails when the flow crosses more
    // than a cell per step (Courant number) or outruns the thickness waves
    // (Mach number |u|/c > sqrt(2), doc/flow.md).
    const SurfaceFEM &fem = *state.fem;
    double courant = 0, speed = 0;
    for (unsigned int t = 0; t < fem.n_cells(); ++t)
      {
        const double u = state.velocity[t].norm();
        speed          = std::max(speed, u);
        courant        = std::max(courant, u * dt / std::sqrt(fem.cell_areas()[t]));
      }
    const double mach = speed / std::sqrt(state.material.wave_speed_squared());
    std::ostringstream msg;
    msg << "flow before the step: Courant number " << courant << ", Mach number " << mach;
    // (An implicit upwind flux is limited by neither number.)
    if (scheme->explicit_flux() && mach > std::sqrt(2.))
      msg << " (supersonic: the explicit thickness flux is unstable above Mach ~1.4)";
    else if (scheme->explicit_flux() && courant > 0.5)
      msg << " (the step moves the film by a cell or more: use a smaller time step)";
    return (note.empty() ? "" : note + "; ") + msg.str();
  }

  LAMELLA_REGISTER(Stage, FilmFlow, "film flow",
                   "tangential film flow and thickness transport (eqs. 20, 26, 28), "
                   "subsections Film flow and Advection.")
} // namespace lamella
