#pragma once

#include <lamella/physics/film_state.h>
#include <lamella/physics/surface_motion.h>

#include <vector>

namespace lamella
{
  /// The air volume of every bubble (paper 3.5): region r > 0 of the
  /// labelled mesh, V_r = (1/6) sum of det(x0, x1, x2) over its films,
  /// signed by the side it lies on, and its gradient with respect to the
  /// vertices. A step keeps the volumes by offsetting the vertices within
  /// their normal spaces, delta_i = w_i P_i sum_b lambda_b grad_i V_b with
  /// w_i = 1 / m_i (a pressure impulse: lambda_b / dt^2 is bubble b's
  /// pressure change), the lambda of all bubbles solved together (one
  /// small dense system, one unknown per bubble) and Newton-iterated to
  /// round-off (V is cubic in x).
  class AirVolumes
  {
  public:
    /// The bubbles of @p state's mesh (regions > 0 with films).
    explicit AirVolumes(const FilmState &state);

    unsigned int              n_regions() const { return bubble_of_region.size(); }
    const std::vector<int>   &bubbles() const { return regions; }
    /// Volumes now, per region (0 for the outside and unused regions).
    std::vector<double>       volumes(const SurfaceMesh &mesh) const;

    /// Offsets @p x (in place) so that every bubble has its target volume
    /// (per region); @p inverse_mass: w_i. Returns the lambda per region.
    std::vector<double> correct(const SurfaceMesh &mesh, std::vector<dealii::Point<3>> &x,
                                const NormalSpaces &spaces, const std::vector<double> &inverse_mass,
                                const std::vector<double> &target, double tolerance = 1e-14) const;

    /// Least-squares pressures balancing the force @p force (per vertex)
    /// against volume change: minimises sum_i w_i |P_i (f_i + sum_b p_b
    /// grad_i V_b)|^2 (a bubble at rest gets its Laplace pressure).
    std::vector<double> balancing_pressures(const SurfaceMesh &mesh, const std::vector<Tangent> &force,
                                            const NormalSpaces &spaces,
                                            const std::vector<double> &inverse_mass) const;

    /// grad_i V_r for every (vertex, region) pair that has one.
    void gradients(const SurfaceMesh &mesh, std::vector<std::vector<std::pair<unsigned int, Tangent>>> &g) const;

  private:
    std::vector<int>          regions;          ///< the bubbles' region ids
    std::vector<int>          bubble_of_region; ///< region -> index in regions, or -1
  };
} // namespace lamella
