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
    prm.declare_entry("Junctions", "flux weighted", dealii::Patterns::Selection("flux weighted|wire"),
                      "Foams: what a trace does at a Plateau border. 'flux weighted' (paper "
                      "eq. 29): it continues into every other film whose flow enters the border, "
                      "weighted by its share of that flux (forward BFECC traces into the films "
                      "the flow leaves into); at most 16 paths per trace and 8 borders per path, "
                      "beyond which it follows the largest share only, so the weights always sum "
                      "to one. 'wire': traces stop at borders as at a wire.");
    prm.leave_subsection();
  }

  void AdvectionSettings::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Advection");
    method  = prm.get("Method");
    limiter = prm.get_bool("Limiter");
    branch_at_junctions = prm.get("Junctions") == "flux weighted";
  }
} // namespace lamella
