#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <array>
#include <vector>

namespace lamella
{
  /// The non-manifold structure of a foam (MODEL.md sections 5 and 7), each
  /// part with its id: Plateau-border edges (three or more triangles),
  /// junction vertices (where borders meet, or a border meets a wire), the
  /// Plateau borders (chains of border edges between junction vertices, or
  /// closed rings), and the films (maximal manifold patches between borders
  /// and wires) with the regions they separate. Derived from the mesh in
  /// O(n log n); remeshing edits the mesh and rebuilds it. Only foams build
  /// one: a manifold scene never does.
  struct JunctionGraph
  {
    struct BorderEdge
    {
      std::array<unsigned int, 2> vertices;
      /// The triangles on the edge (three or more: the films meeting there).
      std::vector<unsigned int>   triangles;
      /// The Plateau border the edge belongs to.
      unsigned int                border;
    };

    std::vector<BorderEdge>         border_edges;
    std::vector<unsigned int>       junction_vertices;
    unsigned int                    n_borders = 0;
    /// Film id of every triangle, and per film the regions it separates
    /// (behind, in front; all its triangles share them once oriented).
    std::vector<unsigned int>       film_of_triangle;
    std::vector<std::array<int, 2>> film_regions;

    explicit JunctionGraph(const SurfaceMesh &mesh);
    unsigned int n_films() const { return film_regions.size(); }
  };

  /// Plateau's laws, counted: border edges by their number of films, and
  /// junction points (off wires) by their number of border edges.
  struct PlateauCounts
  {
    unsigned int borders_three = 0, borders_other = 0;
    unsigned int junctions_four = 0, junctions_other = 0;
  };
  PlateauCounts count_plateau(const SurfaceMesh &mesh);
} // namespace lamella
