#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <vector>

namespace lamella
{
  /// How far a foam is from Plateau's angles: at every border edge of three
  /// films the three angles between them (120 degrees at rest), at every
  /// junction point of four borders the six angles between the borders
  /// (arccos(-1/3) = 109.47 degrees). Measured on the mesh: a film's
  /// direction at the edge is the chord to its triangle's third vertex, a
  /// border's the chord to its next vertex, so a film bent with radius R
  /// adds an error of about h / (2 R) (h the edge length; 2.3 degrees on
  /// average on the relaxed double bubble of doc/remeshing.md).
  struct PlateauAngles
  {
    std::vector<double> film_angles;   ///< degrees, three per border edge
    std::vector<double> border_angles; ///< degrees, six per junction point

    /// Mean and largest |angle - ideal| of a list above, in degrees.
    static double mean_deviation(const std::vector<double> &angles, double ideal);
    static double worst_deviation(const std::vector<double> &angles, double ideal);
  };

  PlateauAngles plateau_angles(const SurfaceMesh &mesh);

  /// The ideal angles, degrees.
  constexpr double film_angle_ideal   = 120;
  constexpr double border_angle_ideal = 109.47122063449069;
} // namespace lamella
