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

  /// T1 at a point (Da et al. 2015's vertex pop): where five regions meet
  /// at one vertex (six Plateau borders, as a vanished border leaves;
  /// Plateau's laws allow four regions), the two regions that do not touch
  /// there and whose pull apart lowers the area most are pulled apart: the
  /// vertex becomes two junction points @p separation [m] either side of
  /// it on a new border of the three films between the other regions. A
  /// point whose every pull would raise the area stays (so a border that
  /// just vanished does not come straight back). Returns the pops made.
  /// Where a border vanished (@p vanished, followed within @p radius),
  /// the two regions it brought together are not pulled apart again.
  unsigned int pop_junction_points(LocalMesh &mesh, double separation,
                                   const std::vector<VanishedBorder> &vanished, double radius);
} // namespace lamella
