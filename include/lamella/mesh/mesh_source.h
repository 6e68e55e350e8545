#pragma once

#include <deal.II/base/parameter_handler.h>

#include <lamella/base/parameters.h>
#include <lamella/base/registry.h>
#include <lamella/mesh/surface_mesh.h>

namespace lamella
{
  /// Where a scene's surface comes from: a generator or a file. Plugins
  /// declare their parameters in their own subsection of "Mesh".
  class MeshSource
  {
  public:
    virtual ~MeshSource() = default;
    virtual void        parse_parameters(Parameters &prm) = 0;
    virtual SurfaceMesh create() const                    = 0;
  };

  /// Declares subsection "Mesh": the source selection, global refinement,
  /// and every registered source's own subsection.
  void declare_mesh_parameters(dealii::ParameterHandler &prm);

  /// Reads subsection "Mesh", builds, refines and validates the surface.
  SurfaceMesh create_mesh(Parameters &prm);
} // namespace lamella
