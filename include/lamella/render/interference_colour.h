#pragma once

// Thin-film interference colour of a soap film seen in reflection.
//
// Light reflected from the front and back faces of a film of thickness d
// interferes with phase difference delta = 4 pi n d cos(theta_t) / lambda;
// summing all internal reflections (Airy) gives the reflectance R(lambda),
// which is integrated against the CIE 1931 observer under D65 light and
// mapped to sRGB. See doc/interference_colour.md.

#include <array>
#include <cstddef>
#include <vector>

namespace lamella::render
{
  // CIE 1931 2-degree colour-matching functions and the D65 illuminant,
  // tabulated at 5 nm from 380 nm to 780 nm (source/render/cie1931_tables.cc).
  namespace cie
  {
    constexpr double first_wavelength = 380e-9; // [m]
    constexpr double wavelength_step  = 5e-9;   // [m]
    constexpr std::size_t samples     = 81;
    extern const std::array<double, samples> x_bar;
    extern const std::array<double, samples> y_bar;
    extern const std::array<double, samples> z_bar;
    extern const std::array<double, samples> d65;
  } // namespace cie

  struct FilmOptics
  {
    double refractive_index = 1.33; // soapy water, dispersion neglected
    double ambient_index    = 1.0;  // air on both sides

    // A soap film reflects at most 4r^2/(1+r^2)^2 ~ 7.7 % (r = (n-1)/(n+1)),
    // so its true reflected colour is nearly black. film_colour() multiplies
    // the reflected XYZ by this fixed exposure, as a camera exposed for the
    // film would. At 10 (for n = 1.33 at normal incidence) the brightest
    // first-order colour, the white-yellow near 120 nm, reaches a linear
    // channel value of 0.79 (sRGB 0.90) and the brightest colour of any
    // order (third-order pink near 570 nm) 0.985, so no thickness clips at
    // the top; thick films show their incoherent mean reflectance
    // 2R1/(1+R1) ~ 3.9 % as a mid grey (sRGB 0.66). Being fixed rather
    // than per-colour, it keeps thicknesses comparable: a black film stays
    // darker than its neighbours instead of being normalised up.
    double exposure = 10.0;
  };

  // Gamma-encoded sRGB, each channel in [0, 1].
  struct SRGB
  {
    double r, g, b;
  };

  // Reflectance (intensity) of a non-absorbing film of thickness d [m] in a
  // symmetric ambient/film/ambient stack, at vacuum wavelength lambda [m] and
  // incidence angle theta [rad] measured in the ambient medium.
  double reflectance_s(double d, double lambda, double theta, const FilmOptics &);
  double reflectance_p(double d, double lambda, double theta, const FilmOptics &);
  double reflectance_unpolarised(double d, double lambda, double theta, const FilmOptics &);

  // CIE XYZ of the light the film reflects under D65, normalised so that a
  // perfect white reflector (R = 1 at all wavelengths) has Y = 1. The
  // spectrum is integrated finely enough to resolve every fringe, so thick
  // films average correctly instead of aliasing.
  std::array<double, 3> reflected_xyz(double d, double theta, const FilmOptics &);

  // Linear sRGB (D65 white) from XYZ, clamped to [0,1], then sRGB-encoded.
  SRGB xyz_to_srgb(const std::array<double, 3> &xyz);

  // Reflected colour of the film as displayed: xyz_to_srgb(exposure * XYZ).
  SRGB film_colour(double thickness_m, double theta, const FilmOptics & = {});

  // Precomputed film_colour for rendering many vertices, bilinear in
  // (normal-equivalent thickness d cos(theta_t), cos(theta)).
  //
  // The phase depends on thickness and angle only through d cos(theta_t);
  // at fixed d cos(theta_t) the angle changes only the Fresnel coefficients,
  // which vary slowly away from grazing, so a few angle samples suffice
  // even for thick films.
  // Thicknesses beyond max_thickness_m (after the cos(theta_t) reduction)
  // are clamped to it. angle_samples = 1 tabulates normal incidence only
  // and ignores cos_theta; otherwise cos(theta) is sampled uniformly on
  // [0, 1], which needs refractive_index > ambient_index (no total internal
  // reflection, so d cos(theta_t) stays real).
  //
  // Accuracy with the defaults (n = 1.33): within 0.001 per channel of
  // film_colour face-on and 0.01 up to 45 degrees. Towards grazing incidence
  // the Fresnel reflectance rises steeply (at 90 degrees any film is a
  // mirror), and the error grows to ~0.01 at 60 degrees and to tenths
  // beyond 80; raise angle_samples for such views.
  class InterferenceColourTable
  {
  public:
    using LinearRGB = std::array<double, 3>;

    InterferenceColourTable(double max_thickness_m  = 3e-6,
                            unsigned samples        = 3001,
                            unsigned angle_samples  = 16,
                            const FilmOptics &optics = {});

    SRGB operator()(double thickness_m, double cos_theta = 1.0) const;

    /// The same colour before the sRGB encoding: linear sRGB clamped to
    /// [0, 1] (the renderer's reflectance, without a pow per channel).
    LinearRGB linear(double thickness_m, double cos_theta = 1.0) const;

  private:
    /// Interpolated exposed linear sRGB, before clamping.
    LinearRGB interpolate(double thickness_m, double cos_theta) const;
    double cos_refracted(double cos_theta) const;
    const LinearRGB &at(unsigned thickness_index, unsigned angle_index) const;

    double max_thickness;
    unsigned n_thickness;
    unsigned n_angles;
    double index_ratio_squared; // (ambient_index / refractive_index)^2
    // Exposed linear sRGB before clamping, [angle_index * n_thickness + thickness_index]:
    // it is smooth in thickness and angle, whereas the gamut clip and the
    // steep transfer curve near black would spoil linear interpolation.
    std::vector<LinearRGB> colours;
  };
} // namespace lamella::render
