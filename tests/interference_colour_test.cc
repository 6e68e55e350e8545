// Checks of the thin-film interference colour module against optics that
// can be worked out by hand and against the known Newton colour sequence.
// Prints "PASS name: value" or "FAIL name: value" per check; exits non-zero
// if any check fails (run_cases: --help lists the groups of checks).

#include "test_support.h"

#include <lamella/render/interference_colour.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

using namespace lamella::render;

namespace
{
  using lamella::testing::check;
  using lamella::testing::failures;
  using lamella::testing::text;

  constexpr double nm = 1e-9;
  constexpr double pi = 3.14159265358979323846;

  std::string text(const SRGB &c)
  {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "(%.3f, %.3f, %.3f)", c.r, c.g, c.b);
    return buffer;
  }

  double max_channel(const SRGB &c) { return std::max({c.r, c.g, c.b}); }
  double min_channel(const SRGB &c) { return std::min({c.r, c.g, c.b}); }
  double chroma(const SRGB &c) { return max_channel(c) - min_channel(c); }

  // HSV hue in degrees: 0 red, 60 yellow, 120 green, 180 cyan, 240 blue, 300 magenta.
  double hue(const SRGB &c)
  {
    const double top = max_channel(c), span = chroma(c);
    if (top == c.r)
      return std::fmod(60.0 * (c.g - c.b) / span + 360.0, 360.0);
    if (top == c.g)
      return 60.0 * (2.0 + (c.b - c.r) / span);
    return 60.0 * (4.0 + (c.r - c.g) / span);
  }

  // Hue in the arc from..to (degrees, going upwards, may wrap past 360).
  bool hue_within(double h, double from, double to)
  {
    return std::fmod(h - from + 360.0, 360.0) <= std::fmod(to - from + 360.0, 360.0);
  }

  double luminance(double d) { return reflected_xyz(d, 0.0, FilmOptics{})[1]; }

  std::array<double, 2> chromaticity(const std::array<double, 3> &xyz)
  {
    const double sum = xyz[0] + xyz[1] + xyz[2];
    return {{xyz[0] / sum, xyz[1] / sum}};
  }

  double distance(const std::array<double, 2> &a, const std::array<double, 2> &b)
  {
    return std::hypot(a[0] - b[0], a[1] - b[1]);
  }

  // The typed CIE tables reproduce their defining properties: equal-energy
  // white has x = y = z, and D65 has the chromaticity (0.3127, 0.3290).
  void check_tables()
  {
    double sx = 0, sy = 0, sz = 0, wx = 0, wy = 0, wz = 0;
    for (std::size_t k = 0; k < cie::samples; ++k)
      {
        sx += cie::x_bar[k], sy += cie::y_bar[k], sz += cie::z_bar[k];
        wx += cie::x_bar[k] * cie::d65[k], wy += cie::y_bar[k] * cie::d65[k], wz += cie::z_bar[k] * cie::d65[k];
      }
    const double spread = (std::max({sx, sy, sz}) - std::min({sx, sy, sz})) / sy;
    check("cie_equal_energy_sums_agree", spread < 1e-4, text(spread));
    const double x = wx / (wx + wy + wz), y = wy / (wx + wy + wz);
    check("cie_d65_white_point", std::abs(x - 0.3127) < 2e-4 && std::abs(y - 0.3290) < 2e-4, text(x) + ", " + text(y));
    const SRGB white = xyz_to_srgb({{wx / wy, 1.0, wz / wy}});
    check("d65_white_maps_to_srgb_white", min_channel(white) > 0.999, text(white));
  }

  // 1. Black film. For d << lambda the phase is small and R ~ r01^2 delta^2,
  //    so the reflected luminance grows as d^2: relative to the brightest
  //    first-order film (~100 nm) it is ~0.6 % at 5 nm (Newton black film),
  //    ~2.5 % at 10 nm and ~10 % at 20 nm.
  void check_black_film()
  {
    const double y100 = luminance(100 * nm);
    const double ratio5 = luminance(5 * nm) / y100, ratio10 = luminance(10 * nm) / y100,
                 ratio20 = luminance(20 * nm) / y100;
    check("black_film_Y5nm_below_1pc_of_Y100nm", ratio5 < 0.01, text(ratio5));
    check("black_film_Y10nm_below_3pc_of_Y100nm", ratio10 < 0.03, text(ratio10));
    check("black_film_Y20nm_below_10pc_of_Y100nm", ratio20 < 0.10, text(ratio20));
    check("black_film_Y_grows_as_d_squared", std::abs(ratio20 / ratio10 / 4.0 - 1.0) < 0.05, text(ratio20 / ratio10));
    const SRGB c5 = film_colour(5 * nm, 0.0), c10 = film_colour(10 * nm, 0.0);
    check("black_film_5nm_dark", max_channel(c5) < 0.1, text(c5));
    check("black_film_10nm_dark", max_channel(c10) < 0.25, text(c10));
  }

  // 2. Single-wavelength optics of the Airy formula.
  void check_reflectance()
  {
    const FilmOptics optics;
    const double n = optics.refractive_index, lambda = 550 * nm;
    double worst = 0.0;
    for (double d = 0.0; d <= 2000 * nm; d += 37 * nm)
      worst = std::max(worst, std::abs(reflectance_s(d, lambda, 0.0, optics) - reflectance_p(d, lambda, 0.0, optics)));
    check("normal_incidence_s_equals_p", worst < 1e-12, text(worst));

    const double r0 = reflectance_unpolarised(0.0, lambda, 0.3, optics);
    check("zero_thickness_reflects_nothing", r0 < 1e-15, text(r0));

    const double r = (n - 1.0) / (n + 1.0), analytic = 4 * r * r / ((1 + r * r) * (1 + r * r));
    const double quarter_wave = reflectance_s(lambda / (4 * n), lambda, 0.0, optics);
    check("quarter_wave_maximum_4r2_over_(1+r2)^2", std::abs(quarter_wave - analytic) < 1e-12,
          text(quarter_wave) + " vs " + text(analytic));

    const double half_wave = reflectance_s(lambda / (2 * n), lambda, 0.0, optics);
    check("half_wave_film_is_transparent", half_wave < 1e-15, text(half_wave));

    const double brewster = reflectance_p(137 * nm, lambda, std::atan(n), optics);
    check("p_vanishes_at_brewster_angle", brewster < 1e-15, text(brewster));
  }

  // 3. Newton's colour sequence in reflection for n = 1.33. Reflectance goes
  //    as sin^2(pi * 2 n d / lambda), the same spectral law as the
  //    Michel-Levy birefringence chart at retardation 2 n d, so the sequence
  //    is that chart's: first order black, grey, white, yellow, red-purple
  //    ("sensitive tint" at 2nd = 550 nm, d ~ 207 nm); second order blue,
  //    green, yellow, red, purple; third order blue, green, yellow, pink;
  //    fourth order green. Each point below sits mid-band, >= 15 degrees of
  //    hue from the band edges in this model.
  void check_newton_sequence()
  {
    const SRGB white = film_colour(100 * nm, 0.0);
    check("newton_100nm_first_order_white", chroma(white) < 0.08 && min_channel(white) > 0.8, text(white));

    struct Band
    {
      const char *name;
      double thickness_nm;
      double hue_from, hue_to;
    };
    const Band bands[] = {
      {"newton_150nm_first_order_yellow", 150, 30, 70},
      {"newton_200nm_first_order_purple", 200, 270, 330},
      {"newton_240nm_second_order_blue", 240, 190, 240},
      {"newton_295nm_second_order_green", 295, 90, 160},
      {"newton_340nm_second_order_yellow", 340, 30, 70},
      {"newton_370nm_second_order_red", 370, 330, 30},
      {"newton_400nm_second_order_purple", 400, 270, 330},
      {"newton_440nm_third_order_blue", 440, 190, 240},
      {"newton_495nm_third_order_green", 495, 90, 160},
      {"newton_580nm_third_order_pink", 580, 300, 345},
      {"newton_690nm_fourth_order_green", 690, 140, 170},
    };
    for (const Band &band : bands)
      {
        const SRGB c = film_colour(band.thickness_nm * nm, 0.0);
        const double h = hue(c);
        check(band.name, chroma(c) > 0.2 && hue_within(h, band.hue_from, band.hue_to),
              "hue " + text(h) + " " + text(c));
      }
    // The yellows are yellow because blue is missing, the purples because
    // green is missing: check the channel that carries the hue directly.
    const SRGB yellow = film_colour(150 * nm, 0.0), purple = film_colour(200 * nm, 0.0),
               blue = film_colour(440 * nm, 0.0), green = film_colour(495 * nm, 0.0);
    check("newton_150nm_blue_smallest", yellow.b < 0.5 * std::min(yellow.r, yellow.g), text(yellow));
    check("newton_200nm_green_smallest", purple.g < 0.5 * std::min(purple.r, purple.b), text(purple));
    check("newton_440nm_blue_largest", blue.b > blue.g + 0.2 && blue.b > blue.r + 0.2, text(blue));
    check("newton_495nm_green_largest", green.g > green.r + 0.2 && green.g > green.b + 0.2, text(green));
  }

  // 4. Thick films: across 380-780 nm a 5 um film has ~30 fringes, so every
  //    colour-matching function averages over many of them and the colour
  //    is the neutral incoherent reflectance. At 20 um the blue fringes are
  //    only 2.7 nm apart: sampling the spectrum at the tables' 5 nm would
  //    alias them into false colour (chroma ~0.2), so the 20 and 100 um
  //    cases check that the integration resolves the fringes. Each case
  //    takes the worst of five thicknesses 7 nm apart.
  void check_thick_films()
  {
    for (double um : {5.0, 10.0, 20.0, 100.0})
      {
        double worst = 0.0;
        SRGB c{};
        for (int k = 0; k < 5; ++k)
          {
            c     = film_colour(um * 1e-6 + k * 7 * nm, 0.0);
            worst = std::max(worst, chroma(c));
          }
        check("thick_film_" + text(um) + "um_neutral", worst < 0.05 && min_channel(c) > 0.5,
              "max-min " + text(worst) + " " + text(c));
      }
    const double r1 = std::pow(0.33 / 2.33, 2), incoherent = 2 * r1 / (1 + r1);
    const double y = luminance(10e-6);
    check("thick_film_Y_equals_incoherent_reflectance", std::abs(y / incoherent - 1.0) < 0.01,
          text(y) + " vs " + text(incoherent));
  }

  // 5. Oblique incidence: the phase is 4 pi n d cos(theta_t) / lambda, so a
  //    film seen at theta has nearly the hue of a film d cos(theta_t) thick
  //    seen face-on. Not exactly: at 60 degrees r_s^2 = 0.11 and r_p^2 =
  //    0.004 instead of 0.02, which changes fringe contrast and sharpness.
  void check_angle()
  {
    const FilmOptics optics;
    const double d = 400 * nm, theta = 60.0 * pi / 180.0;
    const double sin_t = std::sin(theta) / optics.refractive_index, cos_t = std::sqrt(1 - sin_t * sin_t);
    const auto oblique    = chromaticity(reflected_xyz(d, theta, optics));
    const auto equivalent = chromaticity(reflected_xyz(d * cos_t, 0.0, optics));
    const double to_face_on    = distance(oblique, chromaticity(reflected_xyz(d, 0.0, optics)));
    const double to_equivalent = distance(oblique, equivalent);
    check("angle_60deg_400nm_differs_from_normal", to_face_on > 0.1, "dxy " + text(to_face_on));
    check("angle_60deg_400nm_close_to_normal_at_d_cos_theta_t", to_equivalent < 0.1 * to_face_on,
          "dxy " + text(to_equivalent));

    // The face-on thickness whose chromaticity matches best is d cos(theta_t).
    double best_thickness = 0.0, best_distance = 1.0;
    for (double u = 250 * nm; u <= 350 * nm; u += 0.25 * nm)
      {
        const double dist = distance(oblique, chromaticity(reflected_xyz(u, 0.0, optics)));
        if (dist < best_distance)
          best_distance = dist, best_thickness = u;
      }
    check("angle_60deg_400nm_best_match_within_2pc_of_d_cos_theta_t",
          std::abs(best_thickness / (d * cos_t) - 1.0) < 0.02,
          text(best_thickness / nm) + " nm vs " + text(d * cos_t / nm) + " nm");
  }

  // 6. The lookup table reproduces film_colour, face-on and up to 45
  //    degrees (the documented range of 0.01 accuracy with 16 angles).
  void check_table()
  {
    const InterferenceColourTable table;
    std::mt19937 random(20240611);
    std::uniform_real_distribution<double> thickness(0.0, 3e-6), cosine(std::sqrt(0.5), 1.0);
    double worst_normal = 0.0, worst_oblique = 0.0;
    const auto error = [](const SRGB &a, const SRGB &b) {
      return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
    };
    for (int k = 0; k < 500; ++k)
      {
        const double d = thickness(random);
        worst_normal = std::max(worst_normal, error(table(d), film_colour(d, 0.0)));

        // d cos(theta_t) <= d, so oblique samples stay inside the table.
        const double c = cosine(random);
        worst_oblique  = std::max(worst_oblique, error(table(d, c), film_colour(d, std::acos(c))));
      }
    check("table_matches_direct_normal_incidence", worst_normal < 0.01, text(worst_normal));
    check("table_matches_direct_up_to_45deg", worst_oblique < 0.01, text(worst_oblique));
  }
} // namespace

int main(int argc, char **argv)
{
  return lamella::testing::run_cases(argc, argv,
                                     {{"tables", check_tables},
                                      {"black_film", check_black_film},
                                      {"reflectance", check_reflectance},
                                      {"newton_sequence", check_newton_sequence},
                                      {"thick_films", check_thick_films},
                                      {"angle", check_angle},
                                      {"table", check_table}});
}
