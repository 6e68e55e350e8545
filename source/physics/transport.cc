#include <deal.II/base/function_parser.h>

#include <lamella/advection/advection_settings.h>
#include <lamella/advection/semi_lagrangian.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/stage.h>

#include <sstream>

namespace lamella
{
  /// The "transport" stage: the film is carried by a prescribed velocity
  /// field (a muParser expression of x, y, z, t), with no dynamics of its
  /// own: h (and h') are advected semi-Lagrangian or with BFECC. For
  /// kinematic scenes and the solid-body-rotation benchmark.
  class Transport : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Transport");
      prm.declare_entry("Velocity", "0; 0; 0", dealii::Patterns::Anything(),
                        "Prescribed velocity [m/s]: three expressions of x, y, z, t "
                        "separated by ';', projected onto the surface.");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      std::map<std::string, double> constants;
      {
        Subsection s(prm, "Initial conditions");
        constants = parse_constants(prm, "Function constants");
      }
      AdvectionSettings settings;
      settings.parse_parameters(prm);
      if (settings.method == "none")
        {
          Subsection s(prm, "Advection");
          prm.fail("Method", "the transport stage needs an advection method");
        }
      scheme  = settings.method == "bfecc" ? AdvectionScheme::bfecc : AdvectionScheme::semi_lagrangian;
      limiter = settings.limiter;
      branch_at_junctions = settings.branch_at_junctions;
      Subsection s(prm, "Transport");
      velocity = parse_expression(prm, "Velocity", constants, 3);
    }

    void initialize(FilmState &state, double) override
    {
      advection     = std::make_unique<SemiLagrangianAdvection>(*state.fem, 4096, branch_at_junctions);
      geometry_seen = state.geometry_version;
    }

    void advance(FilmState &state, double dt) override
    {
      if (state.geometry_version != geometry_seen)
        {
          geometry_seen = state.geometry_version;
          advection->update_geometry();
        }
      // Velocity at mid-step: second order in time for time-dependent fields.
      velocity->set_time(state.time + 0.5 * dt);
      interpolate_tangent_field(*state.fem, *velocity, state.velocity);
      advection->prepare(state.velocity, dt, scheme, limiter);
      advection->advect(state.thickness, advected);
      state.thickness.swap(advected);
      advection->advect(state.thickness_rate, advected);
      state.thickness_rate.swap(advected);
    }

  private:
    std::unique_ptr<dealii::FunctionParser<3>> velocity;
    AdvectionScheme                            scheme  = AdvectionScheme::semi_lagrangian;
    bool                                       limiter = true, branch_at_junctions = true;
    std::unique_ptr<SemiLagrangianAdvection>   advection;
    Vector                                     advected;
    unsigned int                               geometry_seen = 0;
  };

  /// The "evaporation" stage: h -= e dt at a constant rate (section 3.6).
  /// A step that thins the film to zero at a vertex stops the run
  /// (FilmEvaporated): the model has no holes, and a film of no mass can
  /// neither flow nor move.
  class Evaporation : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Evaporation");
      prm.declare_entry("Rate", "0", dealii::Patterns::Double(0),
                        "Thinning rate [nm/s]. The step that thins the film to zero at any "
                        "vertex ends the run (exit code 4, status 'film evaporated'): the "
                        "model has no holes or rupture.");
      prm.leave_subsection();
    }

    void parse_parameters(Parameters &prm) override
    {
      Subsection s(prm, "Evaporation");
      rate = 1e-9 * prm.get_double("Rate");
    }

    void initialize(FilmState &, double) override {}

    void advance(FilmState &state, double dt) override
    {
      if (!(rate > 0))
        return;
      unsigned int gone = 0, first = 0;
      for (unsigned int i = 0; i < state.thickness.size(); ++i)
        {
          double &h = state.thickness[i];
          h         = std::max(0., h - rate * dt);
          if (h <= 0 && gone++ == 0)
            first = i;
        }
      if (gone == 0)
        return;
      const auto        &x = state.mesh.vertices[first];
      std::ostringstream msg;
      msg << "the film evaporated: thickness 0 at " << gone << " of " << state.thickness.size()
          << " vertices (the first: vertex " << first << ", (" << x[0] << ", " << x[1] << ", " << x[2]
          << ")); the model has no holes or rupture, so the run ends here";
      throw FilmEvaporated(msg.str());
    }

  private:
    double rate = 0;
  };

  LAMELLA_REGISTER(Stage, Transport, "transport",
                   "carries h by a prescribed velocity field, subsections Transport and Advection.")
  LAMELLA_REGISTER(Stage, Evaporation, "evaporation",
                   "constant-rate thinning, subsection Evaporation.")
} // namespace lamella
