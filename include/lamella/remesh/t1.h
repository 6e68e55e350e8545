#pragma once

#include <lamella/remesh/local_mesh.h>
#include <lamella/remesh/remesher.h>

namespace lamella
{
  /// T1, the direction that makes a film (Da et al. 2015's edge pop): an
  /// edge where four films meet (Plateau's laws allow three) is pulled
  /// apart. Of the two ways to pair the four films into two new borders,
  /// the one with the larger tension |d_i + d_j| (d: each film's direction
  /// away from the edge) wins; the pair stays on the old vertices, the other
  /// pair goes to copies moved @p separation [m] apart, and a new film (a
  /// strip of triangles) spans the gap between the two regions that did
  /// not touch. Chains of such edges pop as one; their ends stay (the new
  /// film tapers to them). A pairing whose new film would separate a
  /// region from itself is not taken. Returns the number of chains popped.
  unsigned int pop_four_film_edges(LocalMesh &mesh, double separation);

  /// The number of edges where four films meet.
  unsigned int four_film_edges(const LocalMesh &mesh);

  /// The regions (ascending) that the new film of a pop of the four-film
  /// edge (a, b) would separate, with the pairing its tension prefers.
  std::array<int, 2> pop_film_regions(const LocalMesh &mesh, unsigned int a, unsigned int b);

  /// T1 where a pocket of the outside air vanishes: the outside (region
  /// 0) has no volume to hold it up, so where T1s closed a piece of it in
  /// among bubbles it shrinks to nothing, its films to single triangles
  /// and its liquid onto vertices of no area. A closed shell of triangles
  /// facing the outside, every edge shorter than @p size [m] and every
  /// vertex within @p size of one, becomes one junction point
  /// (LocalMesh::close_pocket). Returns the pockets closed.
  unsigned int close_pockets(LocalMesh &mesh, double size);

  /// T1 at a point (Da et al. 2015's vertex pop): where five regions (as
  /// cones: a region can meet itself there) meet at one vertex, six
  /// Plateau borders as a vanished border leaves, exactly one pair does not
  /// touch. Either that pair is pulled further apart (edge form: two
  /// junction points @p separation [m] either side of the vertex on a new
  /// border of the other three films) or brought into contact (triangle
  /// form: a new triangular film); the one that lowers the film area more
  /// is made, none where both would raise it. Where a border vanished
  /// (@p vanished, within @p radius), the edge form that would pull the
  /// two regions it brought together apart again is not made (hysteresis).
  /// Returns the pops made.
  unsigned int pop_junction_points(LocalMesh &mesh, double separation,
                                   const std::vector<VanishedBorder> &vanished, double radius);
} // namespace lamella
