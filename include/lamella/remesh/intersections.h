#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <array>
#include <string>
#include <vector>

namespace lamella
{
  /// Pairs of triangles (t < s) that intersect other than in the vertices or
  /// the edge they share: the check after every remesh (a film passing
  /// through another, or a fold). Exact predicates, so a near miss is no
  /// intersection and a touch is one. Triangles sharing an edge (two, or the
  /// three and more of a Plateau border) meet legitimately along it unless
  /// they lie in one plane on the same side of it (a fold); triangles
  /// sharing one vertex must meet nowhere else. A degenerate triangle (zero
  /// area: collinear vertices) has no interior to test; it is reported with
  /// every triangle whose bounding box meets its own (its neighbours among
  /// them), an isolated one not at all. Returns at most @p max_pairs pairs,
  /// the first in (t, s) order, whatever order the search found them in.
  /// O(n log n + k) for n triangles and k pairs of overlapping boxes.
  std::vector<std::array<unsigned int, 2>> intersecting_triangles(const SurfaceMesh &mesh,
                                                                  unsigned int max_pairs = 16);

  /// The pair test alone, for a local check after an edit: triangles with
  /// vertex numbers @p ia, @p ib at points @p a, @p b meet beyond the
  /// vertices they share (as above; a degenerate one always counts).
  bool triangles_meet(const std::array<unsigned int, 3> &ia, const std::array<dealii::Point<3>, 3> &a,
                      const std::array<unsigned int, 3> &ib, const std::array<dealii::Point<3>, 3> &b);

  /// One line naming the first pair (triangle numbers from 1, as in the
  /// mesh file) and roughly the point where they meet, and how many more
  /// pairs there are; "" if @p pairs is empty.
  std::string describe_intersections(const SurfaceMesh &mesh,
                                     const std::vector<std::array<unsigned int, 2>> &pairs);
} // namespace lamella
