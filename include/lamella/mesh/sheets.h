#pragma once

#include <deal.II/base/types.h>

#include <lamella/mesh/surface_mesh.h>

#include <vector>

namespace lamella
{
  /// Boundary id of the sheets' edges on Plateau borders (wire ids are 0..255).
  constexpr dealii::types::boundary_id plateau_border_id = 1000;

  /// A foam as deal.II can take it (MODEL.md section 5): the same triangles
  /// in the same order, but every vertex where films meet is copied once per
  /// fan (the triangles around it joined through manifold edges), so each
  /// film becomes a manifold sheet bounded by its wires and Plateau borders.
  /// Sheet vertex v < n_model_vertices is model vertex v (its first fan);
  /// the copies follow, each with its master. Border edges are boundary
  /// edges of every sheet on them, with id plateau_border_id. Where a film
  /// touches itself along a single border edge (bubbles kissing along one
  /// edge) one of its triangles is cut free along a neighbouring manifold
  /// edge (a seam, a boundary of the sheet without id): the operators do
  /// not see it (the copies are glued), traces stop there as at a wire.
  struct SheetSplit
  {
    SurfaceMesh               mesh;
    std::vector<unsigned int> master; ///< sheet vertex -> model vertex
    unsigned int              n_model_vertices = 0;

    unsigned int n_copies() const { return mesh.n_vertices() - n_model_vertices; }
  };

  SheetSplit split_into_sheets(const SurfaceMesh &mesh, const EdgeIncidence &edges);
} // namespace lamella
