#pragma once

#include <lamella/remesh/local_mesh.h>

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
} // namespace lamella
