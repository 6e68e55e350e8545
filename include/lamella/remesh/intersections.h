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

  /// The motion's step limit: the gaps between films that a step's moves
  /// could close. Pairs of triangles of different films (another pair of
  /// regions), or of one film where it folds (sharing no edge, turned by
  /// more than 60 degrees), are found with CGAL's box intersection of the
  /// triangles' boxes swept along their moves (films carried along
  /// together sweep apart, whatever their speed). The moves asked of
  /// clearance() measure only the pairs they could close: where a vertex
  /// moves relative to another of the pair by more than a third of the
  /// pair's gap. If every vertex moves less than a third of its
  /// clearance(), two films close at most two thirds of any gap between
  /// them and never pass through each other. A mesh of one film has no
  /// pairs (a fold of a single film is left to the quality check).
  class FilmClearance
  {
  public:
    /// @p move: per vertex, the step's move [m]; clearance() may be asked
    /// of moves up to @p margin times these (the pairs are found for them).
    /// The mesh must outlive this and keep its vertices.
    FilmClearance(const SurfaceMesh &mesh, const std::vector<dealii::Tensor<1, 3>> &move, double margin = 2);

    /// Per vertex, the least gap (distance between the features the two
    /// triangles do not share) of the pairs with it that the moves @p move
    /// could close by more than a third; infinity where none. Gaps are
    /// measured once per pair and kept.
    std::vector<double> clearance(const std::vector<dealii::Tensor<1, 3>> &move);

    unsigned int n_pairs() const { return pairs.size(); }

  private:
    const SurfaceMesh                       &mesh;
    std::vector<std::array<unsigned int, 2>> pairs;
    std::vector<dealii::Point<3>>            centre; ///< per triangle, with the bounding sphere's radius
    std::vector<double>                      radius;
    std::vector<double>                      gap; ///< per pair: measured, or NaN
  };

  /// One line naming the first pair (triangle numbers from 1, as in the
  /// mesh file) and roughly the point where they meet, and how many more
  /// pairs there are; "" if @p pairs is empty.
  std::string describe_intersections(const SurfaceMesh &mesh,
                                     const std::vector<std::array<unsigned int, 2>> &pairs);
} // namespace lamella
