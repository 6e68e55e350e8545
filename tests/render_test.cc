// Checks of the film renderer (lamella/render/film_renderer.h) against its
// light model worked out by hand: flat films face-on and tilted, the two
// layers of a bubble, the backdrop, the PNG file, parameter errors and the
// scene cache. Prints "PASS name: value" or "FAIL name: value" per check
// and exits non-zero if any fails. Images go to $LAMELLA_RESULTS_DIR (else
// ./results); the 640x480 bubble there is a sample of what the renderer
// makes.

#include "test_support.h"

#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parameter_handler.h>

#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>
#include <lamella/render/film_renderer.h>
#include <lamella/render/interference_colour.h>
#include <lamella/mesh/surface_mesh.h>
#include <lamella/render/png_image.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

using namespace lamella;
using namespace lamella::render;

namespace
{
  using lamella::testing::check;
  using lamella::testing::failures;
  using lamella::testing::text;

  constexpr double nm = 1e-9;
  constexpr double pi = 3.14159265358979323846;

  std::string text(const LinearRGB &c)
  {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "(%.4f, %.4f, %.4f)", c[0], c[1], c[2]);
    return buffer;
  }

  std::string results_dir()
  {
    const char *env = std::getenv("LAMELLA_RESULTS_DIR");
    const std::string dir = env ? env : "results";
    std::filesystem::create_directories(dir);
    return dir;
  }

  dealii::Tensor<1, 3> vec(double x, double y, double z)
  {
    dealii::Tensor<1, 3> v;
    v[0] = x;
    v[1] = y;
    v[2] = z;
    return v;
  }

  // ------------------------------------------------------------- meshes

  // The square centre + s*a + t*b, s, t in [-1, 1], as n x n quads of two
  // triangles.
  SurfaceMesh square(const dealii::Point<3> &centre, const dealii::Tensor<1, 3> &a,
                     const dealii::Tensor<1, 3> &b, unsigned int n)
  {
    SurfaceMesh mesh;
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        mesh.vertices.push_back(centre + (2.0 * i / n - 1.0) * a + (2.0 * j / n - 1.0) * b);
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const unsigned int v = j * (n + 1) + i;
          mesh.triangles.push_back({{v, v + 1, v + n + 2}});
          mesh.triangles.push_back({{v, v + n + 2, v + n + 1}});
        }
    return mesh;
  }

  // UV sphere about the z axis: n_lon meridians, n_lat bands from pole to
  // pole. Each quad of a UV sphere is a planar trapezoid, so its two
  // triangles share one normal. With half = true only the half y < 0 is
  // kept (meridians 0 and n_lon/2 lie in the plane y = 0; n_lon even).
  SurfaceMesh uv_sphere(double radius, unsigned int n_lon, unsigned int n_lat, bool half = false)
  {
    SurfaceMesh  mesh;
    const unsigned int columns = half ? n_lon / 2 + 1 : n_lon;
    const double first_phi     = half ? pi : 0.0;
    // Vertex (ring k = 1..n_lat-1, column i); the poles separately.
    mesh.vertices.emplace_back(0, 0, radius);
    for (unsigned int k = 1; k < n_lat; ++k)
      for (unsigned int i = 0; i < columns; ++i)
        {
          const double theta = pi * k / n_lat, phi = first_phi + 2 * pi * i / n_lon;
          mesh.vertices.emplace_back(radius * std::sin(theta) * std::cos(phi),
                                     radius * std::sin(theta) * std::sin(phi),
                                     radius * std::cos(theta));
        }
    mesh.vertices.emplace_back(0, 0, -radius);
    const unsigned int south = mesh.vertices.size() - 1;
    const auto at = [&](unsigned int k, unsigned int i) {
      return 1 + (k - 1) * columns + (half ? i : i % n_lon);
    };
    const unsigned int quads = half ? n_lon / 2 : n_lon;
    for (unsigned int i = 0; i < quads; ++i)
      {
        mesh.triangles.push_back({{0, at(1, i), at(1, i + 1)}});
        for (unsigned int k = 1; k + 1 < n_lat; ++k)
          {
            mesh.triangles.push_back({{at(k, i), at(k + 1, i), at(k + 1, i + 1)}});
            mesh.triangles.push_back({{at(k, i), at(k + 1, i + 1), at(k, i + 1)}});
          }
        mesh.triangles.push_back({{south, at(n_lat - 1, i + 1), at(n_lat - 1, i)}});
      }
    return mesh;
  }

  // ------------------------------------------------------------- pixels

  LinearRGB linear_pixel(const RgbImage &image, unsigned int x, unsigned int y)
  {
    const unsigned char *p = image.at(x, y);
    return {{decode_srgb(p[0] / 255.0), decode_srgb(p[1] / 255.0), decode_srgb(p[2] / 255.0)}};
  }

  // Largest change of the linear value within half an 8-bit step of the
  // stored byte: how far the pixel can be from the renderer's exact result.
  double quantisation(unsigned char byte)
  {
    const double s = byte / 255.0, h = 0.5 / 255.0;
    return std::max(decode_srgb(std::min(1.0, s + h)) - decode_srgb(s),
                    decode_srgb(s) - decode_srgb(std::max(0.0, s - h)));
  }

  double chroma(const LinearRGB &c)
  {
    return std::max({c[0], c[1], c[2]}) - std::min({c[0], c[1], c[2]});
  }

  // rg chromaticity distance of two colours: differs when the hue or the
  // saturation differs, not when only the brightness does.
  double chromaticity_distance(const LinearRGB &a, const LinearRGB &b)
  {
    const double sa = a[0] + a[1] + a[2], sb = b[0] + b[1] + b[2];
    return std::hypot(a[0] / sa - b[0] / sb, a[1] / sa - b[1] / sb);
  }

  LinearRGB table_linear(const InterferenceColourTable &table, double d, double cos_theta)
  {
    const SRGB s = table(d, cos_theta);
    return {{decode_srgb(s.r), decode_srgb(s.g), decode_srgb(s.b)}};
  }

  // A 101 x 101 camera on the -y axis looking at the origin: the centre
  // pixel (50, 50) looks exactly along +y.
  Camera axis_camera()
  {
    Camera c;
    c.position              = dealii::Point<3>(0, -1, 0);
    c.target                = dealii::Point<3>(0, 0, 0);
    c.up                    = vec(0, 0, 1);
    c.field_of_view_degrees = 20;
    c.width = c.height = 101;
    return c;
  }

  // ------------------------------------------------------------- checks

  // 1-3: a square film in the plane y = 0, half-width 0.1 (the image half-
  // width at the film is tan(10 deg) = 0.176), seen face-on.
  void flat_film_face_on(FilmRenderer &renderer)
  {
    renderer.set_camera(axis_camera());
    const double exposure = renderer.exposure(), grey = renderer.background();
    // The mirror direction of the centre pixel is (0, -1, 0): the horizon.
    const double sky = environment::radiance(vec(0, -1, 0), vec(0, 0, 1));
    const SurfaceMesh film = square(dealii::Point<3>(0, 0, 0), vec(0.1, 0, 0), vec(0, 0, 0.1), 7);

    // The project's table with its own exposure (10): the reference colours.
    const InterferenceColourTable table;
    const double table_exposure = FilmOptics().exposure;

    std::vector<LinearRGB> measured;
    for (const double d : {100.0, 200.0, 550.0})
      {
        const RgbImage image = renderer.image(film, std::vector<double>(film.n_vertices(), d * nm));
        write_png(results_dir() + "/render_flat_" + std::to_string(int(d)) + "nm.png", image);
        const unsigned char *byte = image.at(50, 50);
        const LinearRGB pixel     = linear_pixel(image, 50, 50);
        // pixel = exposure R sky + (1 - R) grey  =>  R = (pixel - grey) / (exposure sky - grey),
        // compared with the table colour, which is table_exposure * R.
        const LinearRGB expected = table_linear(table, d * nm, 1.0);
        LinearRGB colour;
        double worst = 0, allowed = 0;
        bool   ok    = true;
        for (unsigned int k = 0; k < 3; ++k)
          {
            colour[k] = table_exposure * (pixel[k] - grey) / (exposure * sky - grey);
            // 8-bit rounding of the pixel, scaled like the inversion, plus
            // the table's own interpolation error (0.001, doc/interference_colour.md).
            const double tolerance =
              table_exposure * quantisation(byte[k]) / (exposure * sky - grey) + 0.002;
            worst   = std::max(worst, std::abs(colour[k] - expected[k]));
            allowed = std::max(allowed, tolerance);
            ok      = ok && std::abs(colour[k] - expected[k]) <= tolerance;
          }
        measured.push_back(colour);
        check("face-on film " + text(d) + " nm: centre colour minus backdrop = table colour",
              ok,
              "measured " + text(colour) + ", table " + text(expected) + ", max error " +
                text(worst) + " <= " + text(allowed));

        if (d == 100.0)
          {
            // 3: outside the square (|x|, |z| > 0.1 at the film plane, i.e.
            // more than 0.1 / 0.176 * 50.5 = 28.6 pixels off centre) every
            // pixel is the backdrop, byte for byte.
            const unsigned char expected_byte = srgb_byte(grey);
            unsigned int        wrong = 0, outside = 0;
            for (unsigned int y = 0; y < image.height; ++y)
              for (unsigned int x = 0; x < image.width; ++x)
                if (std::abs(int(x) - 50) > 30 || std::abs(int(y) - 50) > 30)
                  {
                    ++outside;
                    for (unsigned int k = 0; k < 3; ++k)
                      wrong += image.at(x, y)[k] != expected_byte;
                  }
            check("pixels outside the film are the backdrop exactly",
                  wrong == 0 && outside > 0,
                  std::to_string(wrong) + " wrong channels of " + std::to_string(outside) +
                    " pixels, backdrop byte " + std::to_string(int(expected_byte)));
          }
      }

    // The three thicknesses show their own hues in the image.
    check("100 nm is white: chroma / brightest channel",
          chroma(measured[0]) / std::max({measured[0][0], measured[0][1], measured[0][2]}) < 0.15,
          text(chroma(measured[0]) / std::max({measured[0][0], measured[0][1], measured[0][2]})) +
            " < 0.15");
    check("200 nm is purple: green below half of red and of blue",
          measured[1][1] < 0.5 * std::min(measured[1][0], measured[1][2]),
          text(measured[1]));
    check("550 nm is pink-orange: red the strongest, blue the weakest",
          measured[2][0] > measured[2][1] && measured[2][1] > measured[2][2], text(measured[2]));
    const double d12 = chromaticity_distance(measured[0], measured[1]);
    const double d13 = chromaticity_distance(measured[0], measured[2]);
    const double d23 = chromaticity_distance(measured[1], measured[2]);
    check("hues differ between 100, 200 and 550 nm (rg chromaticity distance)",
          std::min({d12, d13, d23}) > 0.05,
          text(d12) + ", " + text(d13) + ", " + text(d23) + " > 0.05");

    // 2: a 5 nm (black) film is nearly invisible.
    const RgbImage black = renderer.image(film, std::vector<double>(film.n_vertices(), 5 * nm));
    int worst = 0;
    for (unsigned int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(int(black.at(50, 50)[k]) - int(srgb_byte(grey))));
    check("5 nm film is transparent: centre pixel vs backdrop", worst <= 1,
          std::to_string(worst) + " levels of 255 <= 1");
  }

  // A square tilted by 60 degrees about the vertical axis: the centre pixel
  // sees the film at exactly 60 degrees incidence.
  void flat_film_tilted(FilmRenderer &renderer)
  {
    renderer.set_camera(axis_camera());
    const double angle = 60 * pi / 180, d = 300 * nm;
    const dealii::Tensor<1, 3> normal = vec(std::sin(angle), -std::cos(angle), 0);
    const SurfaceMesh film =
      square(dealii::Point<3>(0, 0, 0), 0.1 * vec(std::cos(angle), std::sin(angle), 0),
             vec(0, 0, 0.1), 7);
    const RgbImage image = renderer.image(film, std::vector<double>(film.n_vertices(), d));
    write_png(results_dir() + "/render_tilted_60deg.png", image);

    const dealii::Tensor<1, 3> view = vec(0, 1, 0);
    const dealii::Tensor<1, 3> mirror = view - 2 * (view * normal) * normal;
    const double    sky = environment::radiance(mirror, vec(0, 0, 1));
    const LinearRGB r60 = film_reflectance(d, std::cos(angle));
    const LinearRGB r0  = film_reflectance(d, 1.0);
    const LinearRGB pixel = linear_pixel(image, 50, 50);
    double worst = 0, allowed = 0;
    LinearRGB expected;
    for (unsigned int k = 0; k < 3; ++k)
      {
        expected[k] = renderer.exposure() * r60[k] * sky + (1 - r60[k]) * renderer.background();
        worst       = std::max(worst, std::abs(pixel[k] - expected[k]));
        allowed     = std::max(allowed, quantisation(image.at(50, 50)[k]) + 1e-6);
      }
    check("film at 60 degrees: centre pixel = exposure R(60) sky + (1 - R(60)) backdrop",
          worst <= allowed,
          "pixel " + text(pixel) + ", expected " + text(expected) + ", error " + text(worst) +
            " <= " + text(allowed));
    check("the 300 nm film's reflectance at 60 degrees differs from face-on",
          chromaticity_distance(r60, r0) > 0.1,
          "R(60) " + text(r60) + ", R(0) " + text(r0) + ", distance " +
            text(chromaticity_distance(r60, r0)) + " > 0.1");
  }

  // 4: a 300 nm bubble of radius 0.1 at the origin: its silhouette is
  // asin(0.1) = 5.74 degrees off axis, 28.6 pixels from the centre.
  void sphere(FilmRenderer &renderer)
  {
    renderer.set_camera(axis_camera());
    const double d = 300 * nm;
    // 130 meridians and 65 bands: the centre ray meets the middle of a quad
    // (on its diagonal) whose normal is exactly -y.
    const SurfaceMesh full = uv_sphere(0.1, 130, 65);
    const SurfaceMesh half = uv_sphere(0.1, 130, 65, true);
    const RgbImage both  = renderer.image(full, std::vector<double>(full.n_vertices(), d));
    const RgbImage front = renderer.image(half, std::vector<double>(half.n_vertices(), d));
    write_png(results_dir() + "/render_sphere_300nm.png", both);
    write_png(results_dir() + "/render_hemisphere_300nm.png", front);

    const LinearRGB r   = film_reflectance(d, 1.0);
    const double    sky = environment::radiance(vec(0, -1, 0), vec(0, 0, 1));
    const double    e = renderer.exposure(), grey = renderer.background();
    LinearRGB one, two;
    for (unsigned int k = 0; k < 3; ++k)
      {
        // Front face only; front and back face (the back face also sends
        // its reflection towards the camera, mirror direction -y again).
        one[k] = e * r[k] * sky + (1 - r[k]) * grey;
        two[k] = e * r[k] * sky + (1 - r[k]) * (e * r[k] * sky + (1 - r[k]) * grey);
      }
    const LinearRGB p_half = linear_pixel(front, 50, 50), p_full = linear_pixel(both, 50, 50);
    double err_one = 0, err_two = 0, tol_one = 0, tol_two = 0, apart = 0;
    for (unsigned int k = 0; k < 3; ++k)
      {
        err_one = std::max(err_one, std::abs(p_half[k] - one[k]));
        err_two = std::max(err_two, std::abs(p_full[k] - two[k]));
        tol_one = std::max(tol_one, quantisation(front.at(50, 50)[k]) + 1e-6);
        tol_two = std::max(tol_two, quantisation(both.at(50, 50)[k]) + 1e-6);
        apart   = std::max(apart, std::abs(int(both.at(50, 50)[k]) - int(front.at(50, 50)[k])) + 0.0);
      }
    check("hemisphere centre = one layer", err_one <= tol_one,
          "pixel " + text(p_half) + ", expected " + text(one) + ", error " + text(err_one) +
            " <= " + text(tol_one));
    check("sphere centre = two layers (front and back film)", err_two <= tol_two,
          "pixel " + text(p_full) + ", expected " + text(two) + ", error " + text(err_two) +
            " <= " + text(tol_two));
    check("sphere and hemisphere centre pixels differ", apart >= 3,
          text(apart) + " levels of 255 >= 3");

    // Grazing view near the silhouette vs the face-on centre.
    const unsigned int edge = 50 + 27;
    const LinearRGB p_edge = linear_pixel(both, edge, 50);
    const double distance  = chromaticity_distance(p_edge, p_full);
    check("sphere: colour near the silhouette differs from the centre (rg chromaticity)",
          distance > 0.03,
          "centre " + text(p_full) + ", pixel (" + std::to_string(edge) + ", 50) " +
            text(p_edge) + ", distance " + text(distance) + " > 0.03");
    check("sphere: the grazing rim is brighter (Fresnel)",
          p_edge[0] + p_edge[1] + p_edge[2] > p_full[0] + p_full[1] + p_full[2],
          text(p_edge[0] + p_edge[1] + p_edge[2]) + " > " +
            text(p_full[0] + p_full[1] + p_full[2]));
  }

  // 5: the PNG has the requested size and holds exactly the image.
  void png_file(FilmRenderer &renderer)
  {
    Camera c = axis_camera();
    c.width  = 97;
    c.height = 61;
    renderer.set_camera(c);
    const SurfaceMesh ball = uv_sphere(0.1, 40, 20);
    const std::vector<double> h(ball.n_vertices(), 400 * nm);
    const std::string file = results_dir() + "/render_97x61.png";
    renderer.render(ball, h, file);
    const RgbImage back = read_png(file);
    check("PNG size read back with libpng", back.width == 97 && back.height == 61,
          std::to_string(back.width) + " x " + std::to_string(back.height) + " (expected 97 x 61)");
    const RgbImage direct = renderer.image(ball, h);
    check("PNG pixels equal the rendered image", back.pixels == direct.pixels,
          std::to_string(back.pixels.size()) + " bytes");
  }

  // 6: input errors are one-line InputErrors naming the entry.
  void parameters()
  {
    const std::string file = results_dir() + "/render_test_images.prm";
    const auto parse = [&](const std::string &body, const std::vector<std::string> &overrides,
                           FilmRenderer &renderer) {
      std::ofstream(file) << body;
      dealii::ParameterHandler handler;
      FilmRenderer::declare_parameters(handler);
      Parameters prm(handler);
      prm.parse(file, overrides);
      renderer.parse_parameters(prm);
    };
    const auto error = [&](const std::string &body, const std::vector<std::string> &overrides) {
      FilmRenderer renderer;
      try
        {
          parse(body, overrides, renderer);
        }
      catch (const InputError &e)
        {
          return std::string(e.what());
        }
      return std::string("(no error)");
    };

    const std::string bad_camera = "subsection Images\n"
                                   "  set Interval = 5\n"
                                   "  set Camera position = 0.1, 0.2, 0.3\n"
                                   "  set Camera target   = 0.1, 0.2, 0.3\n"
                                   "end\n";
    const std::string message = error(bad_camera, {});
    check("camera position = target is an InputError naming Images/Camera target",
          message.find("Images/Camera target") != std::string::npos &&
            message.find(file + ":4:") != std::string::npos &&
            message.find('\n') == std::string::npos,
          message);

    const std::string fine = "subsection Images\n"
                             "  set Interval = 5\n"
                             "end\n";
    const struct
    {
      std::string override_text, entry;
    } cases[] = {{"Images/Up=0.15, -0.25, 0.12", "Images/Up"},
                 {"Images/Field of view=180", "Images/Field of view"},
                 {"Images/Field of view=0", "Images/Field of view"},
                 {"Images/Width=0", "Images/Width"},
                 {"Images/Height=9000", "Images/Height"},
                 {"Images/Exposure=0", "Images/Exposure"},
                 {"Images/Anti-aliasing=0", "Images/Anti-aliasing"},
                 {"Images/Anti-aliasing=9", "Images/Anti-aliasing"}};
    for (const auto &c : cases)
      {
        const std::string m = error(fine, {c.override_text});
        check("'" + c.override_text + "' is an InputError naming " + c.entry,
              m.find(c.entry) != std::string::npos && m.find('\n') == std::string::npos, m);
      }

    FilmRenderer renderer;
    parse(fine, {"Images/Width=320"}, renderer);
    const Camera &c = renderer.camera();
    check("good file: interval, size and defaults read",
          renderer.interval() == 5 && c.width == 320 && c.height == 480 &&
            c.field_of_view_degrees == 35 && std::abs(c.position[1] + 0.25) < 1e-15 &&
            renderer.background() == 0.18 && renderer.exposure() == 1,
          "interval " + std::to_string(renderer.interval()) + ", " + std::to_string(c.width) +
            " x " + std::to_string(c.height) + ", fov " + text(c.field_of_view_degrees));
  }

  // 8: anti-aliasing. The face-on square's left edge is at x = 50.5 -
  // 50.5 * 0.1 / tan(10 deg) = 21.86 pixels: pixel 21 is 14 % film. One
  // ray per pixel sees it as backdrop; 4 x 4 rays see 1 of 4 columns of
  // sub-pixels (centres 21.125 ... 21.875) on the film, so the pixel is a
  // quarter film, three quarters backdrop, averaged in linear light. The
  // interior and the backdrop stay as they were.
  void anti_aliasing(FilmRenderer &renderer)
  {
    renderer.set_camera(axis_camera());
    const double exposure = renderer.exposure();
    renderer.set_exposure(10); // a bright film: the mix is far from both
    const SurfaceMesh film = square(dealii::Point<3>(0, 0, 0), vec(0.1, 0, 0), vec(0, 0, 0.1), 7);
    const std::vector<double> h(film.n_vertices(), 550 * nm);
    const RgbImage one = renderer.image(film, h);
    renderer.set_anti_aliasing(4);
    const RgbImage sixteen = renderer.image(film, h);
    renderer.set_anti_aliasing(1);
    renderer.set_exposure(exposure);
    write_png(results_dir() + "/render_anti_aliasing_4x4.png", sixteen);

    const unsigned char backdrop = srgb_byte(renderer.background());
    const auto same = [](const RgbImage &a, const RgbImage &b, unsigned int x, unsigned int y, int levels) {
      for (unsigned int k = 0; k < 3; ++k)
        if (std::abs(int(a.at(x, y)[k]) - int(b.at(x, y)[k])) > levels)
          return false;
      return true;
    };
    check("4 x 4 rays: the interior as with one ray (within 1 level)", same(one, sixteen, 50, 50, 1) &&
          same(one, sixteen, 30, 70, 1), text(linear_pixel(sixteen, 50, 50)));
    check("4 x 4 rays: the backdrop exactly", same(one, sixteen, 5, 50, 0) && one.at(5, 50)[0] == backdrop,
          std::to_string(sixteen.at(5, 50)[0]));
    check("one ray: pixel 21 is backdrop, 22 film", one.at(21, 50)[1] == backdrop && one.at(22, 50)[1] != backdrop,
          std::to_string(one.at(21, 50)[1]) + ", " + std::to_string(one.at(22, 50)[1]));
    const LinearRGB mixed = linear_pixel(sixteen, 21, 50), inside = linear_pixel(sixteen, 22, 50);
    const double    grey  = decode_srgb(backdrop / 255.0);
    bool            quarter = true;
    std::string     fractions;
    for (unsigned int k = 0; k < 3; ++k)
      {
        // The film's share of the pixel's light, in each channel that
        // differs and is not clipped to white (the rays' light is averaged
        // before the clip, so a clipped channel's share is larger).
        if (std::abs(inside[k] - grey) < 0.05 || inside[k] > 0.99)
          continue;
        const double f = (mixed[k] - grey) / (inside[k] - grey);
        fractions += text(f) + " ";
        quarter = quarter && std::abs(f - 0.25) < 0.02;
      }
    check("4 x 4 rays: the edge pixel is a quarter film in linear light", quarter && !fractions.empty(),
          "film fraction per channel " + fractions);

    bool refused = false;
    try
      {
        renderer.set_anti_aliasing(0);
      }
    catch (const std::invalid_argument &)
      {
        refused = true;
      }
    check("anti-aliasing 0 is refused", refused && renderer.anti_aliasing() == 1, refused ? "refused" : "accepted");
  }

  // The Embree scene is built once per topology; a static mesh costs no
  // update, a moving one only a vertex-buffer refresh.
  void scene_cache()
  {
    FilmRenderer renderer;
    Camera c = axis_camera();
    c.width = c.height = 31;
    renderer.set_camera(c);
    SurfaceMesh ball = uv_sphere(0.1, 40, 20);
    const std::vector<double> h(ball.n_vertices(), 250 * nm);
    const RgbImage first = renderer.image(ball, h);
    renderer.image(ball, h);
    renderer.image(ball, h);
    const auto s1 = renderer.statistics();
    check("static mesh: built once, never updated",
          s1.scene_builds == 1 && s1.vertex_updates == 0,
          std::to_string(s1.scene_builds) + " builds, " + std::to_string(s1.vertex_updates) +
            " updates in 3 images");
    for (auto &v : ball.vertices)
      v[2] += 0.03; // bubble rises
    const RgbImage moved = renderer.image(ball, h);
    const auto s2 = renderer.statistics();
    check("moved vertices: vertex buffer updated, no rebuild, image changes",
          s2.scene_builds == 1 && s2.vertex_updates == 1 && moved.pixels != first.pixels,
          std::to_string(s2.scene_builds) + " builds, " + std::to_string(s2.vertex_updates) +
            " updates");
    const SurfaceMesh other = uv_sphere(0.1, 30, 15);
    renderer.image(other, std::vector<double>(other.n_vertices(), 250 * nm));
    check("new triangles: rebuilt", renderer.statistics().scene_builds == 2,
          std::to_string(renderer.statistics().scene_builds) + " builds");
  }

  // 7: a 40k-triangle bubble with a draining film (thin on top, thick at
  // the bottom, with swirls), 640x480 from the default camera.
  void timing()
  {
    FilmRenderer renderer; // default camera: 0.3 m away, looking at the origin
    const double radius = 0.05;
    SurfaceMesh  ball   = uv_sphere(radius, 200, 100);
    std::vector<double> h(ball.n_vertices());
    for (unsigned int v = 0; v < ball.n_vertices(); ++v)
      {
        const auto  &p   = ball.vertices[v];
        const double z   = p[2] / radius, phi = std::atan2(p[1], p[0]);
        h[v] = 30 * nm + 900 * nm * std::pow(0.5 * (1 - z), 1.6) +
               50 * nm * (1 - z * z) * std::sin(5 * phi + 6 * z);
      }
    const std::string file = results_dir() + "/render_bubble_640x480.png";
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    renderer.render(ball, h, file);
    const double first = std::chrono::duration<double, std::milli>(clock::now() - t0).count();

    const unsigned int repeats = 5;
    t0 = clock::now();
    for (unsigned int i = 0; i < repeats; ++i)
      renderer.image(ball, h);
    const double still =
      std::chrono::duration<double, std::milli>(clock::now() - t0).count() / repeats;

    t0 = clock::now();
    for (unsigned int i = 0; i < repeats; ++i)
      {
        for (auto &v : ball.vertices)
          v[2] += 1e-4;
        renderer.image(ball, h);
      }
    const double moving =
      std::chrono::duration<double, std::milli>(clock::now() - t0).count() / repeats;
    std::printf("TIME %u-triangle bubble, 640x480, %u threads: first image %.1f ms (Embree "
                "scene built), then %.1f ms per image (static mesh), %.1f ms per image "
                "(vertices moving: buffer update and BVH rebuild); %s\n",
                ball.n_triangles(), dealii::MultithreadInfo::n_threads(), first, still, moving,
                file.c_str());
  }
} // namespace

int main(int argc, char **argv)
{
  // One renderer for the cases that draw, made when the first needs it
  // (its reflectance table is built once per process: timed here).
  std::unique_ptr<FilmRenderer> shared;
  const auto renderer = [&]() -> FilmRenderer & {
    if (!shared)
      {
        const auto start = std::chrono::steady_clock::now();
        film_reflectance(100 * nm, 1.0);
        std::printf("TIME reflectance table (built once per process): %.0f ms\n",
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                              start).count());
        shared = std::make_unique<FilmRenderer>();
      }
    return *shared;
  };
  return lamella::testing::run_cases(
    argc, argv,
    {{"flat_film_face_on", [&] { flat_film_face_on(renderer()); }},
     {"flat_film_tilted", [&] { flat_film_tilted(renderer()); }},
     {"sphere", [&] { sphere(renderer()); }},
     {"png_file", [&] { png_file(renderer()); }},
     {"anti_aliasing", [&] { anti_aliasing(renderer()); }},
     {"parameters", parameters},
     {"scene_cache", scene_cache},
     {"timing", timing}});
}
