#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <string>
#include <vector>

namespace lamella
{
  /// Checks a labelled mesh against its geometry (errors are one line that
  /// names the edge, triangle or region):
  /// - around every edge, triangles next to each other (sorted by angle
  ///   about the edge) name the same region for the wedge of air between
  ///   them: at a manifold edge the two triangles agree, at a Plateau border
  ///   consecutive films share the region between them;
  /// - every bubble region (> 0) is closed: its films, oriented out of it,
  ///   use each edge as often in one direction as in the other;
  /// - every bubble encloses a positive volume (labels that disagree with
  ///   the orientation everywhere give a negative one).
  void check_region_labels(const SurfaceMesh &mesh, const EdgeIncidence &edges, const std::string &what);

  /// Air volume of every region: entry r for r > 0 is (1/6) sum over the
  /// triangles with r behind them of det(x0, x1, x2), minus those with r
  /// in front (exact for a closed polyhedral region); entry 0 is unused.
  std::vector<double> region_volumes(const SurfaceMesh &mesh);

  /// Labels an unlabelled (validated, oriented) mesh: each closed component
  /// encloses its own bubble (behind its outward normals), open components
  /// are films in air (0 on both sides).
  void label_components(SurfaceMesh &mesh);

  /// The largest region label plus one.
  unsigned int n_regions(const SurfaceMesh &mesh);
} // namespace lamella
