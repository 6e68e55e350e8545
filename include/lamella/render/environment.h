#pragma once

// What surrounds the film in an image (doc/rendering.md, "Looks"): the
// light it reflects and the light seen through it and around it. Three
// looks, chosen by Images/Environment:
//
//  - studio (the default): black surroundings, a dark floor below the
//    horizon and three soft rectangular area lights placed around the
//    camera, the way soap films are photographed;
//  - sky: a grey sky brightening towards the zenith, reflected, and a
//    uniform grey backdrop seen through the film;
//  - an equirectangular Radiance .hdr map, reflected and seen.
//
// Everything is far away: the radiance depends on the direction only.

#include <deal.II/base/tensor.h>

#include <lamella/render/hdr_image.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace lamella::render
{
  using LinearRGB = std::array<double, 3>;

  /// A rectangular light far away: the directions d with d . centre > 0
  /// whose projections x = d . across / (d . centre), y = d . along /
  /// (d . centre) onto the plane at distance 1 lie within
  /// |x| < half_across, |y| < half_along. Over the outer @p softness
  /// fraction of each half size the radiance fades smoothly to 0.
  struct AreaLight
  {
    dealii::Tensor<1, 3> centre, across, along; // orthonormal
    double               half_across = 0, half_along = 0;
    double               softness    = 0;
    double               radiance    = 0; // neutral, linear

    /// Radiance seen in the unit direction @p d.
    double operator()(const dealii::Tensor<1, 3> &d) const;
  };

  class Environment
  {
  public:
    enum class Look
    {
      studio,
      sky,
      map
    };

    /// The studio's lights (linear radiance) and floor.
    static constexpr double key_radiance  = 8.0;
    static constexpr double fill_radiance = 3.0;
    static constexpr double top_radiance  = 5.0;
    /// Floor radiance straight down; it fades to black at the horizon as
    /// floor * (-d . up).
    static constexpr double floor_radiance = 0.05;

    /// The sky: ground + (zenith - ground) ((1 + s) / 2)^2, s = d . up.
    static constexpr double sky_zenith = 4.0;
    static constexpr double sky_ground = 0.25;

    static Environment studio();
    /// The sky, with a grey backdrop of linear radiance @p backdrop in [0, 1].
    static Environment sky(double backdrop);
    /// An equirectangular map (rows from the zenith to the nadir, columns
    /// once around), named @p name in messages.
    static Environment map(HdrImage image, const std::string &name);

    Look               look() const { return kind; }
    /// "studio", "sky" or the map's name.
    const std::string &name() const { return label; }
    /// The sky's backdrop (0 in the other looks).
    double             backdrop() const { return grey; }

    /// Turns the surroundings to a camera looking along @p forward with
    /// world up @p up (not parallel) that sees directions up to
    /// @p view_radius_degrees from its axis (the image's corners): the
    /// studio's lights hang around the camera, out of its view, the floor
    /// is below; the sky's zenith and the map's top row are up, the map's
    /// middle column faces the world's x axis (y when up is within 25
    /// degrees of x) turned to the horizontal.
    void orient(const dealii::Tensor<1, 3> &forward, const dealii::Tensor<1, 3> &up,
                double view_radius_degrees);

    /// The radiance a film mirrors from the unit direction @p d.
    LinearRGB reflected(const dealii::Tensor<1, 3> &d) const;
    /// The radiance of a ray that leaves the scene in the unit direction
    /// @p d past every film: the backdrop in the sky look, else the same as
    /// reflected().
    LinearRGB beyond(const dealii::Tensor<1, 3> &d) const;

    /// The studio's lights as orient() placed them (empty in other looks).
    const std::vector<AreaLight> &lights() const { return studio_lights; }

    /// The sky's radiance in direction @p d (both unit vectors).
    static double sky_radiance(const dealii::Tensor<1, 3> &d, const dealii::Tensor<1, 3> &up);

  private:
    LinearRGB studio_radiance(const dealii::Tensor<1, 3> &d) const;
    LinearRGB map_radiance(const dealii::Tensor<1, 3> &d) const;

    Look                            kind = Look::studio;
    std::string                     label = "studio";
    double                          grey  = 0.0;
    std::shared_ptr<const HdrImage> texture;
    std::vector<AreaLight>          studio_lights;
    dealii::Tensor<1, 3>            zenith, front, side; // world up; the map's middle column and the one a quarter on (u = 3/4)
  };
} // namespace lamella::render
