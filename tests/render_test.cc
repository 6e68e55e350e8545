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
#include <lamella/render/environment.h>
#include <lamella/render/film_renderer.h>
#include <lamella/render/hdr_image.h>
#include <lamella/render/interference_colour.h>
#include <lamella/render/pixel_samples.h>
#include <lamella/mesh/surface_mesh.h>
#include <lamella/render/png_image.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>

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
    const double exposure = renderer.exposure(), grey = renderer.environment().backdrop();
    // The mirror direction of the centre pixel is (0, -1, 0): the horizon.
    const double sky = Environment::sky_radiance(vec(0, -1, 0), vec(0, 0, 1));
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
    const double    sky = Environment::sky_radiance(mirror, vec(0, 0, 1));
    const LinearRGB r60 = film_reflectance(d, std::cos(angle));
    const LinearRGB r0  = film_reflectance(d, 1.0);
    const LinearRGB pixel = linear_pixel(image, 50, 50);
    double worst = 0, allowed = 0;
    LinearRGB expected;
    for (unsigned int k = 0; k < 3; ++k)
      {
        expected[k] = renderer.exposure() * r60[k] * sky + (1 - r60[k]) * renderer.environment().backdrop();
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
    const double    sky = Environment::sky_radiance(vec(0, -1, 0), vec(0, 0, 1));
    const double    e = renderer.exposure(), grey = renderer.environment().backdrop();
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
    const std::string missing_map = results_dir() + "/no_such_map.hdr";
    std::filesystem::remove(missing_map);
    const std::string broken_map = results_dir() + "/broken_map.hdr";
    std::ofstream(broken_map) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n\x02\x02";
    const struct
    {
      std::string override_text, entry, problem;
    } cases[] = {{"Images/Up=0.15, -0.25, 0.12", "Images/Up", ""},
                 {"Images/Field of view=180", "Images/Field of view", ""},
                 {"Images/Field of view=0", "Images/Field of view", ""},
                 {"Images/Width=0", "Images/Width", ""},
                 {"Images/Height=9000", "Images/Height", ""},
                 {"Images/Exposure=0", "Images/Exposure", ""},
                 {"Images/Samples per pixel=0", "Images/Samples per pixel", "1 to 1024"},
                 {"Images/Samples per pixel=1025", "Images/Samples per pixel", "1 to 1024"},
                 {"Images/Anti-aliasing=4", "Images/Anti-aliasing", "replaced by Images/Samples per pixel"},
                 {"Images/Aperture=-0.01", "Images/Aperture", "lens radius"},
                 {"Images/Focus distance=-1", "Images/Focus distance", "focus distance"},
                 {"Images/Environment=sunset", "Images/Environment", "expected 'studio', 'sky' or"},
                 {"Images/Environment=map.exr", "Images/Environment", "OpenEXR"},
                 {"Images/Environment=" + missing_map, "Images/Environment = '" + missing_map + "'",
                  "No such file or directory"},
                 {"Images/Environment=" + broken_map, "Images/Environment = '" + broken_map + "'",
                  "truncated"}};
    for (const auto &c : cases)
      {
        const std::string m = error(fine, {c.override_text});
        check("'" + c.override_text + "' is an InputError naming " + c.entry,
              m.find(c.entry) != std::string::npos && m.find(c.problem) != std::string::npos &&
                m.find('\n') == std::string::npos,
              m);
      }

    FilmRenderer renderer;
    parse(fine, {"Images/Width=320"}, renderer);
    const Camera &c = renderer.camera();
    check("good file: interval, size and defaults read (studio, 4 rays a pixel, a pinhole)",
          renderer.interval() == 5 && c.width == 320 && c.height == 480 &&
            c.field_of_view_degrees == 35 && std::abs(c.position[1] + 0.25) < 1e-15 &&
            renderer.environment().look() == Environment::Look::studio && renderer.exposure() == 1 &&
            renderer.samples_per_pixel() == 4 && c.aperture == 0,
          "interval " + std::to_string(renderer.interval()) + ", " + std::to_string(c.width) +
            " x " + std::to_string(c.height) + ", fov " + text(c.field_of_view_degrees) + ", " +
            renderer.environment().name() + ", " + std::to_string(renderer.samples_per_pixel()) +
            " rays a pixel");
    FilmRenderer sky;
    parse(fine, {"Images/Environment=sky", "Images/Background=0.3"}, sky);
    check("Environment = sky with its Background read", sky.environment().look() == Environment::Look::sky &&
          sky.environment().backdrop() == 0.3, sky.environment().name() + ", " + text(sky.environment().backdrop()));
    FilmRenderer no_images;
    parse(fine, {"Images/Interval=0", "Images/Environment=" + missing_map}, no_images);
    check("without images a missing map is not read", no_images.interval() == 0, "accepted");
  }

  // Mean square difference of two images in linear light, per channel.
  double rms_difference(const RgbImage &a, const RgbImage &b)
  {
    double sum = 0;
    for (unsigned int y = 0; y < a.height; ++y)
      for (unsigned int x = 0; x < a.width; ++x)
        {
          const LinearRGB p = linear_pixel(a, x, y), q = linear_pixel(b, x, y);
          for (unsigned int k = 0; k < 3; ++k)
            sum += (p[k] - q[k]) * (p[k] - q[k]);
        }
    return std::sqrt(sum / (3.0 * a.width * a.height));
  }

  // 8: samples per pixel. The strata tile the pixel, one sample in each;
  // the samples are the same on every call. A bright square turned by 30
  // degrees in its plane (slanted edges, none along the pixel grid): the
  // RMS error against a 64-ray reference falls at 4 and 16 rays to under
  // half of one ray's, where only the edges differ.
  void samples_per_pixel(FilmRenderer &renderer)
  {
    bool        tiled = true;
    std::string worst;
    for (const unsigned int n : {1u, 2u, 3u, 4u, 5u, 8u, 16u, 64u})
      {
        const PixelSamples pattern(n);
        std::vector<PixelSamples::Point> film, lens, again, again_lens, other, other_lens;
        pattern.pixel(7, 3, film, &lens);
        pattern.pixel(7, 3, again, &again_lens);
        pattern.pixel(8, 3, other, &other_lens);
        double area = 0;
        bool   inside = film.size() == n && lens.size() == n && film == again && lens == again_lens &&
                      (n == 1 || film != other);
        for (unsigned int k = 0; k < n; ++k)
          {
            const auto c = pattern.cell(k);
            area += c[2] * c[3];
            inside = inside && film[k][0] >= c[0] && film[k][0] < c[0] + c[2] && film[k][1] >= c[1] &&
                     film[k][1] < c[1] + c[3] && std::abs(c[2] * c[3] - 1.0 / n) < 1e-15 &&
                     std::hypot(lens[k][0], lens[k][1]) <= 1.0;
          }
        if (!inside || std::abs(area - 1) > 1e-12)
          {
            tiled = false;
            worst += std::to_string(n) + " ";
          }
      }
    check("1 to 64 samples: equal cells tile the pixel, one sample each, the same every call",
          tiled, tiled ? "all" : "wrong for " + worst);

    renderer.set_camera(axis_camera());
    const double exposure = renderer.exposure();
    renderer.set_exposure(5); // a bright film, not clipped: its edge is far from the backdrop
    const double c30 = std::cos(pi / 6), s30 = std::sin(pi / 6);
    const SurfaceMesh film =
      square(dealii::Point<3>(0, 0, 0), vec(0.1 * c30, 0, 0.1 * s30), vec(-0.1 * s30, 0, 0.1 * c30), 7);
    const std::vector<double> h(film.n_vertices(), 550 * nm);
    std::map<unsigned int, RgbImage> images;
    for (const unsigned int n : {1u, 4u, 16u, 64u})
      {
        renderer.set_samples_per_pixel(n);
        images[n] = renderer.image(film, h);
      }
    renderer.set_samples_per_pixel(1);
    renderer.set_exposure(exposure);
    write_png(results_dir() + "/render_samples_1.png", images[1]);
    write_png(results_dir() + "/render_samples_4.png", images[4]);
    write_png(results_dir() + "/render_samples_64.png", images[64]);

    const double e1 = rms_difference(images[1], images[64]), e4 = rms_difference(images[4], images[64]),
                 e16 = rms_difference(images[16], images[64]);
    check("4 rays a pixel: RMS edge error against 64 rays under half of one ray's", e4 < 0.5 * e1,
          text(e4) + " < 0.5 * " + text(e1));
    check("16 rays a pixel: under 4 rays'", e16 < e4, text(e16) + " < " + text(e4));

    const unsigned char backdrop = srgb_byte(renderer.environment().backdrop());
    const auto same = [&](unsigned int x, unsigned int y, int levels) {
      for (unsigned int k = 0; k < 3; ++k)
        if (std::abs(int(images[1].at(x, y)[k]) - int(images[64].at(x, y)[k])) > levels)
          return false;
      return true;
    };
    check("64 rays: the interior as with one ray (within 1 level), the backdrop exactly",
          same(50, 50, 1) && same(40, 60, 1) && same(3, 50, 0) && images[64].at(3, 50)[0] == backdrop,
          text(linear_pixel(images[64], 50, 50)));

    bool refused = false;
    try
      {
        renderer.set_samples_per_pixel(0);
      }
    catch (const std::invalid_argument &)
      {
        refused = true;
      }
    check("0 samples per pixel are refused", refused && renderer.samples_per_pixel() == 1,
          refused ? "refused" : "accepted");
  }

  // ----------------------------------------------------- environment map

  // RGBE of the three colours of the test map, each exact in that format:
  // A = (2, 0.5, 0.25), B = (1/32, 1/8, 1/2), C = (1/8, 1/8, 1/8).
  using Rgbe = std::array<unsigned char, 4>;
  constexpr Rgbe rgbe_a{{128, 32, 16, 130}}, rgbe_b{{8, 32, 128, 128}}, rgbe_c{{128, 128, 128, 126}};
  const LinearRGB colour_a{{2.0, 0.5, 0.25}}, colour_b{{1.0 / 32, 1.0 / 8, 1.0 / 2}},
    colour_c{{1.0 / 8, 1.0 / 8, 1.0 / 8}};

  // The 8 x 4 map's column: 1 and 2 are A (about -y, with up z: u = 1/4),
  // 5 and 6 are B (+y, u = 3/4), the rest C; the same in every row.
  Rgbe map_texel(unsigned int column)
  {
    return column == 1 || column == 2 ? rgbe_a : column == 5 || column == 6 ? rgbe_b : rgbe_c;
  }

  // The map's file as Radiance writes it: the header, then the scanlines
  // flat (4 bytes a pixel), or run-length encoded by channel (2, 2, width,
  // then packets: a count c > 128 repeats the next byte c - 128 times,
  // else c bytes follow), top row first (-Y) or bottom row first (+Y).
  std::string map_file_bytes(bool run_length, bool bottom_up)
  {
    std::string bytes = "#?RADIANCE\n# lamella's render test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1\n\n";
    bytes += bottom_up ? "+Y 4 +X 8\n" : "-Y 4 +X 8\n";
    for (unsigned int row = 0; row < 4; ++row)
      {
        if (!run_length)
          {
            for (unsigned int x = 0; x < 8; ++x)
              for (const unsigned char b : map_texel(x))
                bytes += char(b);
            continue;
          }
        bytes += std::string{char(2), char(2), char(0), char(8)};
        for (unsigned int channel = 0; channel < 4; ++channel)
          for (unsigned int x = 0; x < 8;)
            {
              unsigned int n = 1;
              while (x + n < 8 && map_texel(x + n)[channel] == map_texel(x)[channel])
                ++n;
              if (n >= 2)
                bytes += std::string{char(128 + n), char(map_texel(x)[channel])};
              else
                bytes += std::string{char(1), char(map_texel(x)[channel])};
              x += n;
            }
      }
    return bytes;
  }

  // 9: an environment map. The reader gives the exact texels from flat,
  // run-length encoded and bottom-up files, and refuses a truncated one.
  // The face-on 100 nm film reflects A (the mirror direction -y) and
  // shows B through it (+y), and the backdrop around it is B.
  void environment_map(FilmRenderer &renderer)
  {
    std::vector<HdrImage> read;
    for (const auto &[run_length, bottom_up] : {std::pair{false, false}, {true, false}, {true, true}})
      {
        const std::string file = results_dir() + "/render_map_" + (run_length ? "rle" : "flat") +
                                 (bottom_up ? "_bottom_up" : "") + ".hdr";
        std::ofstream(file, std::ios::binary) << map_file_bytes(run_length, bottom_up);
        read.push_back(read_hdr(file));
      }
    bool exact = true;
    for (const HdrImage &m : read)
      {
        exact = exact && m.width == 8 && m.height == 4;
        for (unsigned int y = 0; exact && y < 4; ++y)
          for (unsigned int x = 0; x < 8; ++x)
            {
              const Rgbe      t = map_texel(x);
              const LinearRGB c = t == rgbe_a ? colour_a : t == rgbe_b ? colour_b : colour_c;
              for (unsigned int k = 0; k < 3; ++k)
                exact = exact && m.at(x, y)[k] == float(c[k]);
            }
      }
    check("8 x 4 map read exactly from flat, run-length and bottom-up files", exact,
          text(read[1].at(1, 0)[0]) + ", " + text(read[1].at(5, 0)[2]));
    // The old scheme: (1, 1, 1, n) repeats the previous pixel n times; the
    // header's EXPOSURE divides.
    const std::string old_bytes = std::string("#?RGBE\nEXPOSURE=2\n\n-Y 1 +X 6\n") +
                                  std::string{char(128), char(64), char(32), char(129), 1, 1, 1, 5};
    const HdrImage old = parse_hdr(old_bytes, "old scheme");
    bool           repeated = old.width == 6 && old.height == 1;
    for (unsigned int x = 0; repeated && x < 6; ++x)
      repeated = old.at(x, 0)[0] == 0.5f && old.at(x, 0)[1] == 0.25f && old.at(x, 0)[2] == 0.125f;
    check("the old run-length scheme repeats the previous pixel; EXPOSURE = 2 halves the values", repeated,
          text(old.at(5, 0)[0]) + ", " + text(old.at(5, 0)[1]) + ", " + text(old.at(5, 0)[2]));

    const std::string cut = results_dir() + "/render_map_truncated.hdr";
    const std::string bytes = map_file_bytes(true, false);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 5);
    std::string problem = "(read)";
    try
      {
        read_hdr(cut);
      }
    catch (const std::runtime_error &e)
      {
        problem = e.what();
      }
    check("a truncated map is refused in one line naming the file and the scanline",
          problem.find(cut) != std::string::npos && problem.find("scanline 3 is truncated") != std::string::npos,
          problem);

    renderer.set_camera(axis_camera());
    const Environment sky = renderer.environment();
    renderer.set_environment(Environment::map(read[1], "test map"));
    const double      d    = 100 * nm;
    const SurfaceMesh film = square(dealii::Point<3>(0, 0, 0), vec(0.1, 0, 0), vec(0, 0, 0.1), 7);
    const RgbImage    image = renderer.image(film, std::vector<double>(film.n_vertices(), d));
    renderer.set_environment(sky);
    write_png(results_dir() + "/render_environment_map.png", image);

    const LinearRGB r = film_reflectance(d, 1.0), pixel = linear_pixel(image, 50, 50);
    LinearRGB       expected;
    double          worst = 0, allowed = 0;
    bool            backdrop = true;
    for (unsigned int k = 0; k < 3; ++k)
      {
        expected[k] = renderer.exposure() * r[k] * colour_a[k] + (1 - r[k]) * colour_b[k];
        worst       = std::max(worst, std::abs(pixel[k] - expected[k]));
        allowed     = std::max(allowed, quantisation(image.at(50, 50)[k]) + 1e-6);
        backdrop    = backdrop && image.at(50, 5)[k] == srgb_byte(colour_b[k]);
      }
    check("map: the film's centre = exposure R A (mirrored, -y) + (1 - R) B (through it, +y)",
          worst <= allowed,
          "pixel " + text(pixel) + ", expected " + text(expected) + ", error " + text(worst) + " <= " +
            text(allowed));
    check("map: above the film the map's B is seen exactly", backdrop,
          std::to_string(image.at(50, 5)[0]) + ", " + std::to_string(image.at(50, 5)[1]) + ", " +
            std::to_string(image.at(50, 5)[2]));
  }

  // ------------------------------------------------------------- studio

  // 10: the studio. Its lights are soft rectangles (full inside, nothing
  // past the edge, between on the soft rim); around the film the floor
  // fades to black at the horizon; a face-on film mirrors the key light
  // behind the camera in vivid colour; from the default camera no light
  // is seen directly.
  void studio()
  {
    FilmRenderer renderer; // the default look
    Camera       camera = axis_camera();
    renderer.set_camera(camera);
    renderer.set_samples_per_pixel(1);
    const double      d    = 550 * nm;
    const SurfaceMesh film = square(dealii::Point<3>(0, 0, 0), vec(0.1, 0, 0), vec(0, 0, 0.1), 7);
    const RgbImage    image = renderer.image(film, std::vector<double>(film.n_vertices(), d));
    write_png(results_dir() + "/render_studio_550nm.png", image);
    const Environment &world = renderer.environment();

    const AreaLight &key = world.lights().at(0);
    const auto       at  = [&](double x, double y) { // a direction on the key's plane
      const dealii::Tensor<1, 3> p = key.centre + x * key.half_across * key.across + y * key.half_along * key.along;
      return p / p.norm();
    };
    const double inner = key(at(0.5, 0.5)), rim = key(at(0.9, 0)), outer = key(at(1.01, 0)),
                 behind = key(-key.centre);
    check("studio: 3 lights; the key is full inside, between on its soft rim, dark past its edge",
          world.lights().size() == 3 && inner == Environment::key_radiance && rim > 0 && rim < inner &&
            outer == 0 && behind == 0,
          text(inner) + ", " + text(rim) + ", " + text(outer) + ", " + text(behind));

    // Pixel (50, 90): direction forward + v down, below the horizon.
    const double               v = (2.0 * 90.5 / 101 - 1.0) * std::tan(10 * pi / 180);
    const dealii::Tensor<1, 3> below = vec(0, 1, -v) / std::sqrt(1 + v * v);
    const double               floor = Environment::floor_radiance * (-below[2]);
    check("studio: below the horizon the floor, floor radiance * (-d . up)",
          image.at(50, 90)[0] == srgb_byte(floor) && image.at(50, 90)[2] == srgb_byte(floor) &&
            image.at(50, 5)[1] == 0,
          std::to_string(image.at(50, 90)[0]) + " (expected " + std::to_string(srgb_byte(floor)) +
            "), above the horizon " + std::to_string(image.at(50, 5)[1]));

    const LinearRGB r = film_reflectance(d, 1.0), pixel = linear_pixel(image, 50, 50),
                    seen = world.reflected(vec(0, -1, 0));
    double worst = 0, allowed = 0;
    for (unsigned int k = 0; k < 3; ++k)
      {
        worst   = std::max(worst, std::abs(pixel[k] - r[k] * seen[k])); // nothing beyond: +y is black
        allowed = std::max(allowed, quantisation(image.at(50, 50)[k]) + 1e-6);
      }
    // The same film in the sky look: washed out by the grey backdrop it is
    // seen against.
    renderer.set_environment(Environment::sky(0.18));
    const RgbImage grey = renderer.image(film, std::vector<double>(film.n_vertices(), d));
    const auto     chroma_levels = [](const unsigned char *byte) {
      return *std::max_element(byte, byte + 3) - *std::min_element(byte, byte + 3);
    };
    const unsigned char *byte = image.at(50, 50);
    check("studio: the face-on film = R * key light, not clipped, 3 times as colourful as in the sky look",
          seen[0] == Environment::key_radiance && worst <= allowed &&
            chroma_levels(byte) > 3 * chroma_levels(grey.at(50, 50)) && *std::max_element(byte, byte + 3) < 255,
          "pixel " + text(pixel) + ", error " + text(worst) + " <= " + text(allowed) + ", chroma " +
            std::to_string(chroma_levels(byte)) + " levels of 255, in the sky " +
            std::to_string(chroma_levels(grey.at(50, 50))));

    // No film: only the floor and the dark, whatever the camera, from the
    // default one, one looking 11 degrees up (four_bubbles_t1.prm's, Up = y)
    // and a level one with a 100-degree field of view.
    Camera looking_up, wide_angle;
    looking_up.position = dealii::Point<3>(0, -0.05, 0.25);
    looking_up.up       = vec(0, 1, 0);
    wide_angle.position = dealii::Point<3>(0, -0.3, 0);
    wide_angle.field_of_view_degrees = 100;
    std::string brightest;
    bool        dark = true;
    for (const Camera &c : {Camera(), looking_up, wide_angle})
      {
        FilmRenderer empty_studio;
        empty_studio.set_camera(c);
        empty_studio.set_samples_per_pixel(1);
        const RgbImage empty = empty_studio.image(SurfaceMesh(), {});
        const int      top   = *std::max_element(empty.pixels.begin(), empty.pixels.end());
        brightest += std::to_string(top) + " ";
        dark = dark && top < 80;
      }
    check("studio: no light is in view of the default, an upward-looking and a wide-angle camera", dark,
          "brightest bytes " + brightest + "< 80");
  }

  // ------------------------------------------------------- depth of field

  // The 10-90 % width in pixels of the edge of the face-on square along
  // rows 40-60 (averaged), from the left of pixel 8 to pixel 40.
  double edge_width(const RgbImage &image)
  {
    std::vector<double> profile(41, 0.0);
    for (unsigned int y = 40; y <= 60; ++y)
      for (unsigned int x = 8; x <= 40; ++x)
        {
          const LinearRGB p = linear_pixel(image, x, y);
          profile[x] += (p[0] + p[1] + p[2]) / 21;
        }
    const double low = profile[8], high = profile[40];
    const auto   crossing = [&](double fraction) {
      const double level = low + fraction * (high - low);
      for (unsigned int x = 8; x < 40; ++x)
        if ((profile[x] - level) * (profile[x + 1] - level) <= 0 && profile[x] != profile[x + 1])
          return x + (level - profile[x]) / (profile[x + 1] - profile[x]);
      return -1.0;
    };
    return crossing(0.9) - crossing(0.1);
  }

  // 11: depth of field. The face-on square 1 m away with a lens of radius
  // 2 cm: in focus at 1 m its edge stays sharp; focused at 0.5 m it is
  // blurred by a disk of radius a |1/z - 1/f| in the image plane (at
  // distance 1), 5.7 pixels here, whose edge rises from 10 to 90 % over
  // 1.374 radii.
  void depth_of_field()
  {
    FilmRenderer renderer;
    renderer.set_environment(Environment::sky(0.18));
    renderer.set_samples_per_pixel(64);
    renderer.set_exposure(3);
    const SurfaceMesh         film = square(dealii::Point<3>(0, 0, 0), vec(0.1, 0, 0), vec(0, 0, 0.1), 7);
    const std::vector<double> h(film.n_vertices(), 550 * nm);
    Camera                    camera = axis_camera();
    camera.aperture                  = 0.02;
    renderer.set_camera(camera);
    const RgbImage sharp = renderer.image(film, h);
    camera.focus_distance = 0.5;
    renderer.set_camera(camera);
    const RgbImage blurred = renderer.image(film, h);
    write_png(results_dir() + "/render_depth_of_field.png", blurred);

    const double pixels_per_unit = 50.5 / std::tan(10 * pi / 180);
    const double radius          = 0.02 * std::abs(1.0 / 1.0 - 1.0 / 0.5) * pixels_per_unit;
    const double w_sharp = edge_width(sharp), w_blurred = edge_width(blurred);
    check("aperture 2 cm, focused on the film: the edge stays sharp (10-90 % within 1.5 pixels)",
          w_sharp > 0 && w_sharp < 1.5, text(w_sharp) + " pixels");
    check("focused at half the distance: the edge blurred over 1.374 blur radii (within 20 %)",
          std::abs(w_blurred - 1.374 * radius) < 0.2 * 1.374 * radius,
          text(w_blurred) + " pixels, expected " + text(1.374 * radius));

    bool refused = false;
    try
      {
        camera.aperture = -1;
        renderer.set_camera(camera);
      }
    catch (const std::invalid_argument &)
      {
        refused = true;
      }
    check("a negative aperture is refused", refused, refused ? "refused" : "accepted");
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
    const unsigned int rays = renderer.samples_per_pixel();
    renderer.set_samples_per_pixel(1);
    t0 = clock::now();
    for (unsigned int i = 0; i < repeats; ++i)
      renderer.image(ball, h);
    const double one_ray =
      std::chrono::duration<double, std::milli>(clock::now() - t0).count() / repeats;
    std::printf("TIME %u-triangle bubble, 640x480, %u threads, %u rays a pixel: first image %.1f ms "
                "(Embree scene built), then %.1f ms per image (static mesh), %.1f ms per image "
                "(vertices moving: buffer update and BVH rebuild); one ray a pixel %.1f ms; %s\n",
                ball.n_triangles(), dealii::MultithreadInfo::n_threads(), rays, first, still, moving,
                one_ray, file.c_str());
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
        // The checks of the light model by hand use the sky look and one
        // ray through each pixel's centre.
        shared = std::make_unique<FilmRenderer>();
        shared->set_environment(Environment::sky(0.18));
        shared->set_samples_per_pixel(1);
      }
    return *shared;
  };
  return lamella::testing::run_cases(
    argc, argv,
    {{"flat_film_face_on", [&] { flat_film_face_on(renderer()); }},
     {"flat_film_tilted", [&] { flat_film_tilted(renderer()); }},
     {"sphere", [&] { sphere(renderer()); }},
     {"png_file", [&] { png_file(renderer()); }},
     {"samples_per_pixel", [&] { samples_per_pixel(renderer()); }},
     {"environment_map", [&] { environment_map(renderer()); }},
     {"studio", studio},
     {"depth_of_field", depth_of_field},
     {"parameters", parameters},
     {"scene_cache", scene_cache},
     {"timing", timing}});
}
