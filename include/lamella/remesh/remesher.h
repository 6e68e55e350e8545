#pragma once

#include <lamella/mesh/wire_curves.h>
#include <lamella/physics/film_state.h>

#include <array>
#include <string>
#include <vector>

namespace lamella
{
  /// How the labelled mesh is kept even (edge lengths relative to the target
  /// L: split above split_above L, collapse below collapse_below L, as in
  /// isotropic remeshing).
  struct RemeshSettings
  {
    double       target_length  = 0; ///< L [m]
    double       split_above    = 4. / 3;
    double       collapse_below = 4. / 5;
    /// A collapse may not leave a triangle below this quality where it was better.
    double       collapse_quality = 0.2;
    /// Cosine of the largest dihedral angle across a film edge that is flipped.
    double       flip_normal_dot = 0.94;
    double       smoothing       = 0.5; ///< tangential relaxation fraction per pass
    unsigned int passes          = 2;
    /// Adaptivity: finer where the film bends (an edge turns the normal by
    /// at most curvature_angle) and where its thickness changes (h changes
    /// along an edge by at most thickness_variation of its mean there; 0:
    /// not by thickness), between min_length and max_length [m].
    bool         adaptive        = false;
    double       curvature_angle = 0.2;
    double       thickness_variation = 0;
    double       min_length = 0, max_length = 0;
    /// T1 both ways: films thinner than t1_length [m] are zipped shut
    /// across (two borders become an edge of four films), and edges where
    /// four films meet pop apart by pop_separation [m] on each side into a
    /// new film (2 pop_separation > t1_length: it is not zipped back);
    /// points where five regions meet pop into two Plateau points
    /// (pop_junction_points).
    bool         t1             = false;
    double       t1_length      = 0;
    double       pop_separation = 0;
    /// Check the remeshed surface for intersections (exact predicates).
    bool         check_intersections = false;
    /// With check_intersections: check every edit for clearance at once,
    /// without the fast attempt first.
    bool         careful = false;
    /// Where a split wire edge's new vertex goes: on gmsh's curve of the
    /// wire (a .geo's wires), else on the input polyline (wires_on_polyline:
    /// an OBJ's) or on the circle through the edge and the next wire vertex
    /// (generated or displaced meshes: exact for rings and straight wires).
    WireCurves  *wire_curves       = nullptr;
    bool         wires_on_polyline = false;
  };

  /// Where a Plateau border vanished (T1): the point it left and the two
  /// regions that it brought together there. The vertex pop does not pull
  /// those two apart again while the point lasts (T1 hysteresis: the
  /// border would come straight back), only the other way.
  struct VanishedBorder
  {
    dealii::Point<3>   at;
    std::array<int, 2> regions; ///< ascending
    unsigned int       age = 0; ///< remeshes since it vanished
  };

  /// Remeshes a vanished border is remembered: long enough that the
  /// motion settles what the T1 left, short enough that a point the
  /// memory holds off Plateau's shape is pulled apart in the end.
  constexpr unsigned int vanished_border_memory = 50;

  /// What one remesh did, and what it cost.
  struct RemeshReport
  {
    unsigned int splits = 0, collapses = 0, flips = 0, zips = 0, pops = 0;
    unsigned int pockets = 0; ///< pockets of the outside air closed (T1)
    double       worst_quality_before = 1, worst_quality_after = 1;
    /// max over components |put-back factor - 1|: how much liquid the
    /// edits themselves moved (the sampled fields' change of integral).
    double       liquid_correction = 0;
    double       seconds_edit = 0, seconds_rebuild = 0, seconds_transfer = 0, seconds_check = 0;
    /// With check_intersections: the pairs that intersect after the remesh
    /// (empty: none), and whether the remesh had to be made again with
    /// every edit checked for clearance (careful; retried: the fast
    /// remesh had made the surface intersect).
    std::vector<std::array<unsigned int, 2>> intersections;
    bool                                     careful = false, retried = false;
    bool         changed() const { return splits + collapses + flips + zips + pops + pockets > 0; }
    unsigned int t1_events() const { return zips + pops + pockets; }
  };

  /// Mean edge length of a mesh.
  double mean_edge_length(const SurfaceMesh &mesh);
  /// The worst triangle shape quality (1 equilateral).
  double worst_quality(const SurfaceMesh &mesh);

  /// Remeshes the film of @p state in place (splits, collapses, flips, then
  /// a tangential smoothing that re-samples the film), rebuilds state.fem,
  /// and puts back each connected component's liquid sum h_i A_i exactly
  /// (one factor per component: uniform stays uniform). The P0 velocity
  /// follows its triangle (a split's halves, a flip's area-weighted mean),
  /// turned into the new plane; the normal velocity is carried per vertex.
  /// With settings.t1 also the T1 transitions. Counts the change in
  /// state.topology_version. With settings.check_intersections, a remesh
  /// that would make a clear surface intersect is made again with every
  /// edit checked for clearance (undone where it would intersect).
  /// @p vanished: the points that vanished borders left (in: from earlier
  /// remeshes, out: followed to where they are now, new ones added, those
  /// gone dropped).
  RemeshReport remesh(FilmState &state, const RemeshSettings &settings,
                      std::vector<VanishedBorder> *vanished = nullptr);

} // namespace lamella
