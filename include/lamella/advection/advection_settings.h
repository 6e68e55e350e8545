#pragma once

#include <deal.II/base/parameter_handler.h>

#include <lamella/base/parameters.h>

#include <string>

namespace lamella
{
  /// Subsection "Advection", shared by every stage that advects.
  struct AdvectionSettings
  {
    std::string method  = "semi-lagrangian"; ///< none | semi-lagrangian | bfecc
    bool        limiter = true;
    /// Foams: traces branch at Plateau borders by flux (paper eq. 29), or
    /// stop there as at a wire.
    bool        branch_at_junctions = true;

    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm);
  };
} // namespace lamella
