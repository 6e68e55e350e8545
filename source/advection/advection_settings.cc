#include <lamella/advection/advection_settings.h>

namespace lamella
{
  void AdvectionSettings::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Advection");
    prm.declare_entry("Method", "semi-lagrangian",
                      dealii::Patterns::Selection("none|semi-lagrangian|bfecc"),
                      "Transport along the flow (paper 4.2): 'semi-lagrangian' traces "
                      "back across triangles, unfolding each neighbour into the plane; "
                      "'bfecc' adds back-and-forth error compensation; 'none' drops the "
                      "(u.grad) terms (the linear limit).");
    prm.declare_entry("Limiter", "true", dealii::Patterns::Bool(),
                      "Clamp BFECC results to the values they were interpolated from.");
    prm.leave_subsection();
  }

  void AdvectionSettings::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Advection");
    method  = prm.get("Method");
    limiter = prm.get_bool("Limiter");
  }
} // namespace lamella
