#pragma once

#include <lamella/base/parameters.h>
#include <lamella/mesh/surface_mesh.h>

namespace lamella
{
  /// Evaluates every expression the scene's modules parsed
  /// (Parameters::expressions()) where the model samples such a field, at
  /// time @p t: a scalar one (thickness-like, P1) at the vertices, a
  /// three-component one (a tangent field, P0) at the triangle centroids.
  /// Throws InputError "FILE:LINE: Section/Entry = '...': not finite (inf)
  /// at vertex 12, (x, y, z), t = 0 s" for the first +-inf or NaN.
  void require_finite_expressions(const Parameters &prm, const SurfaceMesh &mesh, double t);
} // namespace lamella
