#include <lamella/render/interference_colour.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <utility>

namespace lamella::render
{
  namespace
  {
    using Complex = std::complex<double>;

    constexpr double pi = 3.14159265358979323846;

    // Amplitude reflection coefficients of the ambient->film interface and
    // the refraction angle inside the film. cos(theta_t) is complex beyond
    // the critical angle (film less dense than ambient); the principal
    // square root then makes the in-film wave decay, as it must.
    struct Interface
    {
      Complex r_s;
      Complex r_p;
      Complex cos_t;
    };

    Interface ambient_to_film(double theta, const FilmOptics &optics)
    {
      const double n0    = optics.ambient_index;
      const double n1    = optics.refractive_index;
      const double cos_i = std::cos(theta);
      const double sin_t = n0 / n1 * std::sin(theta);
      const Complex cos_t = std::sqrt(Complex(1.0 - sin_t * sin_t, 0.0));
      return {(n0 * cos_i - n1 * cos_t) / (n0 * cos_i + n1 * cos_t),
              (n1 * cos_i - n0 * cos_t) / (n1 * cos_i + n0 * cos_t),
              cos_t};
    }

    // e^{i delta} for one round trip across the film and back, with
    // delta = 4 pi n d cos(theta_t) / lambda.
    Complex round_trip(double d, double lambda, const Interface &face, const FilmOptics &optics)
    {
      const Complex delta = 4.0 * pi * optics.refractive_index * d * face.cos_t / lambda;
      return std::exp(Complex(0.0, 1.0) * delta);
    }

    // Airy summation over all internal reflections. The back face of a
    // symmetric film reflects with r10 = -r01, and Stokes' relation gives
    // t01 t10 = 1 - r01^2:
    //   r = r01 + t01 t10 r10 e^{i delta} sum_k (r10^2 e^{i delta})^k.
    double airy_reflectance(Complex r01, Complex loop)
    {
      const Complex r10 = -r01;
      const Complex r   = r01 + (1.0 - r01 * r01) * r10 * loop / (1.0 - r10 * r10 * loop);
      return std::norm(r);
    }

    // Linear interpolation in a 5 nm CIE table; zero outside 380-780 nm.
    double interpolate_table(const std::array<double, cie::samples> &table, double lambda)
    {
      const double position = (lambda - cie::first_wavelength) / cie::wavelength_step;
      if (position < 0.0 || position > double(cie::samples - 1))
        return 0.0;
      const std::size_t k = std::min(std::size_t(position), cie::samples - 2);
      const double f      = position - double(k);
      return (1.0 - f) * table[k] + f * table[k + 1];
    }

    // Wavelength step that resolves the reflectance fringes: adjacent maxima
    // are lambda^2 / (2 n d cos theta_t) >= lambda^2 / (2 n d) apart,
    // narrowest at the blue end. With eight samples per fringe the sum
    // averages the oscillation out as the integral does, so thick films come
    // out as their incoherent grey instead of aliasing into false colour.
    // Never coarser than 1 nm, which already resolves the tabulated spectra.
    double spectral_step(double d, const FilmOptics &optics)
    {
      const double lambda_min = cie::first_wavelength;
      const double fringe     = lambda_min * lambda_min / (2.0 * optics.refractive_index * std::abs(d));
      return std::min(1e-9, fringe / 8.0);
    }

    double srgb_encode(double linear)
    {
      return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
    }

    using LinearRGB = InterferenceColourTable::LinearRGB;

    // IEC 61966-2-1 XYZ -> linear sRGB (D65 white), not yet clamped.
    LinearRGB linear_srgb(const std::array<double, 3> &xyz)
    {
      const auto [x, y, z] = xyz;
      return {{3.2406 * x - 1.5372 * y - 0.4986 * z,
               -0.9689 * x + 1.8758 * y + 0.0415 * z,
               0.0557 * x - 0.2040 * y + 1.0570 * z}};
    }

    SRGB clamp_and_encode(const LinearRGB &linear)
    {
      const auto encode = [](double c) { return srgb_encode(std::clamp(c, 0.0, 1.0)); };
      return {encode(linear[0]), encode(linear[1]), encode(linear[2])};
    }

    LinearRGB exposed_linear_srgb(double thickness_m, double theta, const FilmOptics &optics)
    {
      std::array<double, 3> xyz = reflected_xyz(thickness_m, theta, optics);
      for (double &c : xyz)
        c *= optics.exposure;
      return linear_srgb(xyz);
    }
  } // namespace

  double reflectance_s(double d, double lambda, double theta, const FilmOptics &optics)
  {
    const Interface face = ambient_to_film(theta, optics);
    return airy_reflectance(face.r_s, round_trip(d, lambda, face, optics));
  }

  double reflectance_p(double d, double lambda, double theta, const FilmOptics &optics)
  {
    const Interface face = ambient_to_film(theta, optics);
    return airy_reflectance(face.r_p, round_trip(d, lambda, face, optics));
  }

  double reflectance_unpolarised(double d, double lambda, double theta, const FilmOptics &optics)
  {
    return 0.5 * (reflectance_s(d, lambda, theta, optics) + reflectance_p(d, lambda, theta, optics));
  }

  std::array<double, 3> reflected_xyz(double d, double theta, const FilmOptics &optics)
  {
    // Trapezoidal rule over 380-780 nm; the white reference is summed on the
    // same grid so that R = 1 gives Y = 1 exactly.
    const Interface face     = ambient_to_film(theta, optics);
    const double lambda_span = cie::wavelength_step * double(cie::samples - 1);
    const auto intervals     = std::size_t(std::ceil(lambda_span / spectral_step(d, optics)));
    const double h           = lambda_span / double(intervals);

    std::array<double, 3> xyz{{0.0, 0.0, 0.0}};
    double white_y = 0.0;
    for (std::size_t i = 0; i <= intervals; ++i)
      {
        const double lambda = cie::first_wavelength + h * double(i);
        const double weight = (i == 0 || i == intervals ? 0.5 : 1.0) * interpolate_table(cie::d65, lambda);
        const Complex loop   = round_trip(d, lambda, face, optics);
        const double r_unpolarised = 0.5 * (airy_reflectance(face.r_s, loop) + airy_reflectance(face.r_p, loop));
        const double y_bar = interpolate_table(cie::y_bar, lambda);
        xyz[0] += weight * r_unpolarised * interpolate_table(cie::x_bar, lambda);
        xyz[1] += weight * r_unpolarised * y_bar;
        xyz[2] += weight * r_unpolarised * interpolate_table(cie::z_bar, lambda);
        white_y += weight * y_bar;
      }
    for (double &c : xyz)
      c /= white_y;
    return xyz;
  }

  SRGB xyz_to_srgb(const std::array<double, 3> &xyz)
  {
    return clamp_and_encode(linear_srgb(xyz));
  }

  SRGB film_colour(double thickness_m, double theta, const FilmOptics &optics)
  {
    return clamp_and_encode(exposed_linear_srgb(thickness_m, theta, optics));
  }

  InterferenceColourTable::InterferenceColourTable(double max_thickness_m,
                                                   unsigned samples,
                                                   unsigned angle_samples,
                                                   const FilmOptics &optics)
    : max_thickness(max_thickness_m)
    , n_thickness(samples)
    , n_angles(angle_samples)
    , index_ratio_squared(std::pow(optics.ambient_index / optics.refractive_index, 2))
  {
    if (!(max_thickness_m > 0.0) || samples < 2 || angle_samples < 1)
      throw std::invalid_argument("InterferenceColourTable: need max_thickness > 0, samples >= 2, angle_samples >= 1");
    if (angle_samples > 1 && !(optics.refractive_index > optics.ambient_index))
      throw std::invalid_argument("InterferenceColourTable: angle samples need refractive_index > ambient_index");

    colours.reserve(std::size_t(n_thickness) * n_angles);
    for (unsigned j = 0; j < n_angles; ++j)
      {
        const double cos_theta = n_angles == 1 ? 1.0 : double(j) / double(n_angles - 1);
        const double theta     = std::acos(cos_theta);
        const double cos_t     = cos_refracted(cos_theta);
        for (unsigned i = 0; i < n_thickness; ++i)
          {
            const double equivalent = max_thickness * double(i) / double(n_thickness - 1);
            colours.push_back(exposed_linear_srgb(equivalent / cos_t, theta, optics));
          }
      }
  }

  double InterferenceColourTable::cos_refracted(double cos_theta) const
  {
    return std::sqrt(1.0 - index_ratio_squared * (1.0 - cos_theta * cos_theta));
  }

  const InterferenceColourTable::LinearRGB &InterferenceColourTable::at(unsigned thickness_index, unsigned angle_index) const
  {
    return colours[std::size_t(angle_index) * n_thickness + thickness_index];
  }

  InterferenceColourTable::LinearRGB InterferenceColourTable::interpolate(double thickness_m,
                                                                          double cos_theta) const
  {
    const auto bracket = [](double position, unsigned count) {
      const unsigned k = std::min(unsigned(position), count - 2);
      return std::pair{k, position - double(k)};
    };
    const auto mix = [](const LinearRGB &a, const LinearRGB &b, double f) {
      return LinearRGB{{a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])}};
    };

    const double c          = n_angles == 1 ? 1.0 : std::clamp(cos_theta, 0.0, 1.0);
    const double equivalent = std::clamp(thickness_m * cos_refracted(c), 0.0, max_thickness);
    const auto [i, fi]      = bracket(equivalent / max_thickness * double(n_thickness - 1), n_thickness);
    if (n_angles == 1)
      return mix(at(i, 0), at(i + 1, 0), fi);

    const auto [j, fj] = bracket(c * double(n_angles - 1), n_angles);
    return mix(mix(at(i, j), at(i + 1, j), fi), mix(at(i, j + 1), at(i + 1, j + 1), fi), fj);
  }

  SRGB InterferenceColourTable::operator()(double thickness_m, double cos_theta) const
  {
    return clamp_and_encode(interpolate(thickness_m, cos_theta));
  }

  InterferenceColourTable::LinearRGB InterferenceColourTable::linear(double thickness_m, double cos_theta) const
  {
    LinearRGB c = interpolate(thickness_m, cos_theta);
    for (double &channel : c)
      channel = std::clamp(channel, 0.0, 1.0);
    return c;
  }
} // namespace lamella::render
