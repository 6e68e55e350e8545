#include <deal.II/base/numbers.h>
#include <deal.II/base/parallel.h>
#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>
#include <lamella/mesh/surface_mesh.h>
#include <lamella/render/film_renderer.h>
#include <lamella/render/hdr_image.h>
#include <lamella/render/interference_colour.h>
#include <lamella/render/pixel_samples.h>

#include <embree3/rtcore.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lamella::render
{
  namespace
  {
    using Vector = dealii::Tensor<1, 3>;

    constexpr unsigned int max_pixels = 8192; // per side

    // The interference table in true reflectance: FilmOptics::exposure = 1
    // makes its linear colour R itself (a white mirror is (1, 1, 1)), so
    // the clamp to [0, 1] inside the table only removes out-of-gamut
    // negatives and never clips bright grazing reflections. Its linear()
    // colour is what its sRGB colour encodes, without the encoding.
    const InterferenceColourTable &reflectance_table()
    {
      static const InterferenceColourTable table = [] {
        FilmOptics optics;
        optics.exposure = 1.0;
        return InterferenceColourTable(3e-6, 3001, 16, optics);
      }();
      return table;
    }

    Vector parse_vector(Parameters &prm, const std::string &entry)
    {
      const auto parts = prm.get_list(entry);
      if (parts.size() != 3)
        prm.fail(entry, "expected three comma-separated numbers");
      Vector v;
      for (unsigned int d = 0; d < 3; ++d)
        v[d] = dealii::Utilities::string_to_double(parts[d]);
      return v;
    }

    bool finite(const Vector &v)
    {
      return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
    }

    // Problems of the view geometry, each blamed on one entry.
    std::string position_problem(const Camera &c)
    {
      if (!finite(c.position) || !finite(c.target))
        return "not a finite point";
      const double scale = std::max({1e-300, c.position.norm(), c.target.norm()});
      if ((c.target - c.position).norm() <= 1e-12 * scale)
        return "the camera target equals the camera position, so there is no view direction";
      return "";
    }

    std::string up_problem(const Camera &c)
    {
      if (!finite(c.up) || c.up.norm() == 0.0)
        return "the up vector must be finite and non-zero";
      const Vector forward = (c.target - c.position) / (c.target - c.position).norm();
      if (dealii::cross_product_3d(forward, c.up / c.up.norm()).norm() < 1e-6)
        return "the up vector is parallel to the view direction (camera target - camera position)";
      return "";
    }

    std::string fov_problem(const Camera &c)
    {
      if (!(c.field_of_view_degrees > 0.0 && c.field_of_view_degrees < 180.0))
        return "the field of view must be between 0 and 180 degrees (exclusive)";
      return "";
    }

    std::string aperture_problem(const Camera &c)
    {
      if (!(c.aperture >= 0.0 && std::isfinite(c.aperture)))
        return "the lens radius must be 0 (a pinhole) or positive";
      return "";
    }

    std::string focus_problem(const Camera &c)
    {
      if (!(c.focus_distance >= 0.0 && std::isfinite(c.focus_distance)))
        return "the focus distance must be positive, or 0 for the distance to the camera target";
      return "";
    }

    // The last @p length characters of @p name in lower case ("" if it is
    // shorter): how a map file's name ends.
    std::string ending(const std::string &name, std::size_t length)
    {
      std::string tail = name.size() >= length ? name.substr(name.size() - length) : "";
      for (char &ch : tail)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      return tail;
    }

    std::string size_problem(unsigned long pixels)
    {
      if (pixels == 0 || pixels > max_pixels)
        return "must be 1 to " + std::to_string(max_pixels) + " pixels";
      return "";
    }

    // An orthonormal view frame and the image plane at distance 1.
    struct View
    {
      Vector origin, forward, right, down;
      double half_width, half_height; // tan of the half angles
      Vector world_up;
      double lens_radius, focus; // focus: distance of the sharp plane along forward

      explicit View(const Camera &c)
      {
        origin   = c.position;
        forward  = (c.target - c.position) / (c.target - c.position).norm();
        world_up = c.up / c.up.norm();
        right    = dealii::cross_product_3d(forward, world_up);
        right /= right.norm();
        down        = dealii::cross_product_3d(forward, right);
        half_height = std::tan(0.5 * c.field_of_view_degrees * dealii::numbers::PI / 180.0);
        half_width  = half_height * double(c.width) / double(c.height);
        lens_radius = c.aperture;
        focus       = c.focus_distance > 0.0 ? c.focus_distance : (c.target - c.position).norm();
      }

      // Through the point (x, y) of the image, in pixels from its top left
      // corner, x to the right, y down (pixel (i, j)'s centre: i + 0.5, j + 0.5).
      Vector direction(double x, double y, unsigned int width, unsigned int height) const
      {
        const double u = (2.0 * x / width - 1.0) * half_width;
        const double v = (2.0 * y / height - 1.0) * half_height;
        const Vector d = forward + u * right + v * down;
        return d / d.norm();
      }

      // A thin lens: the ray from the point @p lens of the unit disk,
      // scaled to the lens radius, through the point that the pinhole ray
      // @p pinhole meets on the plane in focus.
      void lens_ray(const Vector &pinhole, const PixelSamples::Point &lens, Vector &from, Vector &direction) const
      {
        const Vector sharp = origin + (focus / (pinhole * forward)) * pinhole;
        from               = origin + lens_radius * (lens[0] * right - lens[1] * down);
        direction          = (sharp - from) / (sharp - from).norm();
      }
    };

    // The shading normal at each triangle corner: the area-weighted mean of
    // the normals of the triangles around the corner's vertex that lie
    // within crease_degrees of this triangle's plane (so the films meeting
    // at a Plateau border, 60 or 120 degrees apart, keep their own), each
    // turned to this triangle's side (the films are two-sided and need not
    // be oriented alike). 9 floats a triangle.
    constexpr double crease_degrees = 40.0;

    void corner_normals(const SurfaceMesh &mesh, std::vector<float> &normals)
    {
      const std::size_t n_triangles = mesh.triangles.size();
      std::vector<Vector> area_normal(n_triangles), unit_normal(n_triangles);
      std::vector<unsigned int> first(mesh.vertices.size() + 1, 0), around(3 * n_triangles);
      for (std::size_t t = 0; t < n_triangles; ++t)
        {
          const auto &tri = mesh.triangles[t];
          area_normal[t]  = dealii::cross_product_3d(mesh.vertices[tri[1]] - mesh.vertices[tri[0]],
                                                    mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
          const double length = area_normal[t].norm();
          unit_normal[t]      = length > 0.0 ? area_normal[t] / length : Vector();
          for (const unsigned int v : tri)
            ++first[v + 1];
        }
      for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        first[v + 1] += first[v];
      std::vector<unsigned int> filled(first.begin(), first.end() - 1);
      for (std::size_t t = 0; t < n_triangles; ++t)
        for (const unsigned int v : mesh.triangles[t])
          around[filled[v]++] = t;

      const double crease = std::cos(crease_degrees * dealii::numbers::PI / 180.0);
      normals.resize(9 * n_triangles);
      for (std::size_t t = 0; t < n_triangles; ++t)
        for (unsigned int k = 0; k < 3; ++k)
          {
            const unsigned int v = mesh.triangles[t][k];
            Vector             sum;
            for (unsigned int i = first[v]; i < first[v + 1]; ++i)
              {
                const double c = unit_normal[t] * unit_normal[around[i]];
                if (std::abs(c) >= crease)
                  sum += (c < 0.0 ? -1.0 : 1.0) * area_normal[around[i]];
              }
            const double length = sum.norm();
            const Vector n      = length > 0.0 ? sum / length : unit_normal[t];
            for (unsigned int d = 0; d < 3; ++d)
              normals[9 * t + 3 * k + d] = float(n[d]);
          }
    }

    // Every film a ray crosses, nearest first, from one traversal: Embree
    // hands each intersection along the ray to collect_layer(), which keeps
    // it and rejects it, so the traversal goes on to the next (instead of a
    // new traversal from the camera per layer). Twice max_layers are kept,
    // for the layers counted once (the same film twice at an edge).
    constexpr unsigned int collected_layers = 2 * FilmRenderer::max_layers;

    struct LayerHit
    {
      float        t, u, v;
      unsigned int triangle;
    };

    struct LayerCollector
    {
      RTCIntersectContext context; // first: the filter gets a pointer to it
      std::array<LayerHit, collected_layers> hits;
      unsigned int n = 0;
    };

    void collect_layer(const RTCFilterFunctionNArguments *args)
    {
      auto *layers = reinterpret_cast<LayerCollector *>(const_cast<RTCIntersectContext *>(args->context));
      for (unsigned int i = 0; i < args->N; ++i)
        {
          if (args->valid[i] == 0)
            continue;
          args->valid[i] = 0;
          const LayerHit hit{RTCRayN_tfar(args->ray, args->N, i), RTCHitN_u(args->hit, args->N, i),
                             RTCHitN_v(args->hit, args->N, i), RTCHitN_primID(args->hit, args->N, i)};
          if (layers->n == collected_layers && !(hit.t < layers->hits[collected_layers - 1].t))
            continue;
          unsigned int k = std::min(layers->n, collected_layers - 1);
          for (; k > 0 && layers->hits[k - 1].t > hit.t; --k)
            layers->hits[k] = layers->hits[k - 1];
          layers->hits[k] = hit;
          layers->n       = std::min(layers->n + 1, collected_layers);
        }
    }

    void embree_error(void *user, RTCError code, const char *message)
    {
      auto *first = static_cast<std::string *>(user);
      if (first->empty())
        *first = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
    }
  } // namespace

  // ---------------------------------------------------------------- colour

  double encode_srgb(double linear)
  {
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  }

  double decode_srgb(double encoded)
  {
    return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
  }

  unsigned char srgb_byte(double linear)
  {
    // round(255 encode(c)) is the number of byte boundaries
    // decode((k + 1/2) / 255), k = 0..254, at or below c: a binary search
    // instead of a pow per channel and pixel.
    static const std::array<double, 255> boundaries = [] {
      std::array<double, 255> b;
      for (unsigned int k = 0; k < 255; ++k)
        b[k] = decode_srgb((k + 0.5) / 255.0);
      return b;
    }();
    if (!(linear > 0.0)) // also NaN
      return 0;
    return static_cast<unsigned char>(
      std::upper_bound(boundaries.begin(), boundaries.end(), linear) - boundaries.begin());
  }

  LinearRGB film_reflectance(double thickness_m, double cos_theta)
  {
    const double d = thickness_m > 0.0 ? thickness_m : 0.0; // also NaN -> 0
    const double c = cos_theta >= 0.0 ? std::min(cos_theta, 1.0) : 0.0;
    return reflectance_table().linear(d, c);
  }

  std::string camera_problem(const Camera &c)
  {
    for (const std::string &p : {position_problem(c), fov_problem(c), size_problem(c.width),
                                 size_problem(c.height), aperture_problem(c), focus_problem(c)})
      if (!p.empty())
        return p;
    return up_problem(c);
  }

  // ----------------------------------------------------------------- scene

  struct FilmRenderer::Scene
  {
    RTCDevice   device   = nullptr;
    RTCScene    handle   = nullptr;
    RTCGeometry geometry = nullptr;
    float      *vertices = nullptr; // Embree's vertex buffer, 3 floats each
    std::vector<float> shading_normals; // corner_normals(): 9 per triangle
    std::vector<std::array<unsigned int, 3>> triangles;
    unsigned int n_vertices = 0;
    double       extent     = 0; // bounding-box diagonal
    std::string  error;          // first Embree error, if any

    Scene()
    {
      device = rtcNewDevice(nullptr);
      if (!device)
        throw std::runtime_error("cannot create the Embree device (error " +
                                 std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
      rtcSetDeviceErrorFunction(device, embree_error, &error);
    }

    ~Scene()
    {
      release();
      rtcReleaseDevice(device);
    }

    void release()
    {
      if (geometry)
        rtcReleaseGeometry(geometry);
      if (handle)
        rtcReleaseScene(handle);
      geometry = nullptr;
      handle   = nullptr;
      vertices = nullptr;
      triangles.clear();
      n_vertices = 0;
    }

    void check(const char *what)
    {
      if (!error.empty())
        {
          const std::string message = std::string(what) + ": " + error;
          error.clear();
          throw std::runtime_error(message);
        }
    }

    void build(const SurfaceMesh &mesh)
    {
      release();
      handle = rtcNewScene(device);
      // Robust: no cracks along shared edges, so rays never slip through
      // a closed film.
      rtcSetSceneFlags(handle, RTC_SCENE_FLAG_ROBUST);
      geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      vertices = static_cast<float *>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              mesh.vertices.size()));
      auto *index = static_cast<unsigned int *>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned int),
        mesh.triangles.size()));
      check("creating the Embree geometry");
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (unsigned int k = 0; k < 3; ++k)
          index[3 * t + k] = mesh.triangles[t][k];
      copy_vertices(mesh);
      rtcSetGeometryIntersectFilterFunction(geometry, collect_layer);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(handle, geometry);
      rtcCommitScene(handle);
      check("building the Embree scene");
      triangles  = mesh.triangles;
      n_vertices = mesh.vertices.size();
      corner_normals(mesh, shading_normals);
    }

    // True if any coordinate changed (compared as the floats Embree holds).
    bool copy_vertices(const SurfaceMesh &mesh)
    {
      bool     changed = false;
      Vector   low, high;
      for (unsigned int d = 0; d < 3; ++d)
        low[d] = high[d] = mesh.vertices.empty() ? 0.0 : mesh.vertices[0][d];
      for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        for (unsigned int d = 0; d < 3; ++d)
          {
            const double x = mesh.vertices[v][d];
            if (!std::isfinite(x))
              throw std::invalid_argument("FilmRenderer: vertex " + std::to_string(v) +
                                          " is not finite");
            low[d]  = std::min(low[d], x);
            high[d] = std::max(high[d], x);
            const float f = float(x);
            if (vertices[3 * v + d] != f)
              {
                vertices[3 * v + d] = f;
                changed             = true;
              }
          }
      extent = (high - low).norm();
      return changed;
    }

    void update_vertices(const SurfaceMesh &mesh, Statistics &stats)
    {
      if (!copy_vertices(mesh))
        return; // a static mesh costs nothing
      corner_normals(mesh, shading_normals);
      rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(geometry);
      rtcCommitScene(handle);
      check("updating the Embree scene");
      ++stats.vertex_updates;
    }
  };

  // -------------------------------------------------------------- renderer

  FilmRenderer::FilmRenderer()                                  = default;
  FilmRenderer::~FilmRenderer()                                 = default;
  FilmRenderer::FilmRenderer(FilmRenderer &&) noexcept            = default;
  FilmRenderer &FilmRenderer::operator=(FilmRenderer &&) noexcept = default;

  void FilmRenderer::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    const auto point = Patterns::List(Patterns::Double(), 3, 3);
    prm.enter_subsection("Images");
    prm.declare_entry("Interval", "0", Patterns::Integer(0),
                      "Time steps between PNG images of the film in its interference "
                      "colours (ray cast, see doc/rendering.md); 0 = no images.");
    prm.declare_entry("Camera position", "0.15, -0.25, 0.12", point,
                      "Where the camera is [m]; three numbers x, y, z.");
    prm.declare_entry("Camera target", "0, 0, 0", point,
                      "The point the camera looks at, at the image centre [m]; "
                      "must differ from the camera position.");
    prm.declare_entry("Up", "0, 0, 1", Patterns::List(Patterns::Double(), 3, 3),
                      "World up: points to the top of the image, to the sky's zenith, "
                      "the studio's ceiling and an environment map's top row. Not "
                      "parallel to the view direction.");
    prm.declare_entry("Field of view", "35", Patterns::Double(),
                      "Vertical opening angle of the camera in degrees, between 0 "
                      "and 180 (exclusive).");
    prm.declare_entry("Width", "640", Patterns::Integer(),
                      "Image width in pixels, 1 to 8192.");
    prm.declare_entry("Height", "480", Patterns::Integer(),
                      "Image height in pixels, 1 to 8192.");
    prm.declare_entry("Environment", "studio", Patterns::Anything(),
                      "What the film reflects and what is seen through it and around "
                      "it. 'studio': black surroundings, a dark floor and three soft "
                      "rectangular area lights placed around the camera. 'sky': a grey "
                      "sky brightening towards the zenith, reflected, in front of a "
                      "uniform grey backdrop (Background). Or the path of an "
                      "equirectangular Radiance .hdr map (relative to the working "
                      "directory or to this file's folder), reflected and seen; its "
                      "top row is Up, its middle column faces x.");
    prm.declare_entry("Background", "0.18", Patterns::Double(0, 1),
                      "The sky look's backdrop, seen through the film and around it, as "
                      "linear grey radiance 0..1 (0.18 = mid grey, sRGB 118 of 255). "
                      "Not affected by the exposure; the other looks ignore it.");
    prm.declare_entry("Exposure", "1", Patterns::Double(0),
                      "Multiplier on the light the film reflects (its reflectance "
                      "times the environment's radiance), not on the light seen through "
                      "the film or around it. Above 1 makes the faint true colours "
                      "stronger. Must be positive.");
    prm.declare_entry("Samples per pixel", "4", Patterns::Integer(),
                      "Rays a pixel, 1 to 1024, one in each of as many equal cells of "
                      "the pixel at a random place (fixed seed: the same image every "
                      "run), their light averaged before the sRGB encoding: smooth "
                      "silhouettes and facet edges at that many times the cost. 1: one "
                      "ray through the pixel's centre.");
    prm.declare_entry("Anti-aliasing", "", Patterns::Anything(),
                      "Replaced by Samples per pixel (N here was N x N rays on a "
                      "regular grid: Samples per pixel = N^2 is the like). Setting it "
                      "is an error that says so.");
    prm.declare_entry("Aperture", "0", Patterns::Double(),
                      "Radius of the camera's lens [m] for depth of field: points off "
                      "the plane in focus are blurred (use several samples per pixel). "
                      "0: a pinhole, everything sharp.");
    prm.declare_entry("Focus distance", "0", Patterns::Double(),
                      "Distance from the camera to the plane in focus [m], along the "
                      "view direction; 0: the distance to the camera target. Only read "
                      "with an aperture.");
    prm.leave_subsection();
  }

  void FilmRenderer::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Images");
    image_interval = prm.get_integer("Interval");

    Camera c;
    c.position = dealii::Point<3>(parse_vector(prm, "Camera position"));
    c.target   = dealii::Point<3>(parse_vector(prm, "Camera target"));
    c.up       = parse_vector(prm, "Up");
    c.field_of_view_degrees = prm.get_double("Field of view");
    const long width  = prm.get_integer("Width");
    const long height = prm.get_integer("Height");
    c.aperture       = prm.get_double("Aperture");
    c.focus_distance = prm.get_double("Focus distance");

    if (!finite(c.position))
      prm.fail("Camera position", "not a finite point");
    if (const std::string p = position_problem(c); !p.empty())
      prm.fail("Camera target", p);
    if (const std::string p = up_problem(c); !p.empty())
      prm.fail("Up", p);
    if (const std::string p = fov_problem(c); !p.empty())
      prm.fail("Field of view", p);
    if (width <= 0 || width > long(max_pixels))
      prm.fail("Width", size_problem(0));
    if (height <= 0 || height > long(max_pixels))
      prm.fail("Height", size_problem(0));
    if (const std::string p = aperture_problem(c); !p.empty())
      prm.fail("Aperture", p);
    if (const std::string p = focus_problem(c); !p.empty())
      prm.fail("Focus distance", p);
    c.width  = width;
    c.height = height;
    view     = c;

    reflection_exposure = prm.get_positive("Exposure");
    if (!prm.get("Anti-aliasing").empty())
      prm.fail("Anti-aliasing", "replaced by Images/Samples per pixel (stratified, jittered): "
                                "set Samples per pixel = N^2 for N x N rays, and remove this entry");
    const long rays = prm.get_integer("Samples per pixel");
    if (rays < 1 || rays > long(max_samples_per_pixel))
      prm.fail("Samples per pixel", "must be 1 to " + std::to_string(max_samples_per_pixel));
    samples = rays;

    const double      backdrop = prm.get_double("Background");
    const std::string look     = prm.get("Environment");
    if (look == "studio")
      surroundings = Environment::studio();
    else if (look == "sky")
      surroundings = Environment::sky(backdrop);
    else if (ending(look, 4) == ".hdr")
      {
        // Read now, so that a missing or broken map stops the run before
        // it writes anything; not at all when there are no images.
        if (image_interval > 0)
          try
            {
              surroundings = Environment::map(read_hdr(prm.resolve_path(look)), look);
            }
          catch (const std::runtime_error &e)
            {
              prm.fail("Environment", e.what());
            }
      }
    else if (ending(look, 4) == ".exr")
      prm.fail("Environment", "OpenEXR maps are not read; convert it to a Radiance .hdr file "
                              "(e.g. with ImageMagick: convert MAP.exr MAP.hdr)");
    else
      prm.fail("Environment", "expected 'studio', 'sky' or the path of a Radiance .hdr file");
  }

  void FilmRenderer::set_samples_per_pixel(unsigned int rays)
  {
    if (rays < 1 || rays > max_samples_per_pixel)
      throw std::invalid_argument("FilmRenderer: the samples per pixel must be 1 to " +
                                  std::to_string(max_samples_per_pixel));
    samples = rays;
  }

  void FilmRenderer::set_camera(const Camera &camera)
  {
    if (const std::string p = camera_problem(camera); !p.empty())
      throw std::invalid_argument("FilmRenderer camera: " + p);
    view = camera;
  }

  void FilmRenderer::set_exposure(double exposure)
  {
    if (!(exposure > 0.0 && std::isfinite(exposure)))
      throw std::invalid_argument("FilmRenderer: the exposure must be positive");
    reflection_exposure = exposure;
  }

  void FilmRenderer::update_scene(const SurfaceMesh &mesh)
  {
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (const unsigned int v : mesh.triangles[t])
        if (v >= mesh.vertices.size())
          throw std::invalid_argument("FilmRenderer: triangle " + std::to_string(t) +
                                      " refers to vertex " + std::to_string(v) + " of " +
                                      std::to_string(mesh.vertices.size()));
    if (!scene)
      scene = std::make_unique<Scene>();
    if (scene->handle && scene->n_vertices == mesh.vertices.size() &&
        scene->triangles == mesh.triangles)
      scene->update_vertices(mesh, stats);
    else
      {
        scene->build(mesh);
        ++stats.scene_builds;
      }
  }

  RgbImage FilmRenderer::image(const SurfaceMesh &mesh, const std::vector<double> &thickness)
  {
    if (thickness.size() != mesh.vertices.size())
      throw std::invalid_argument("FilmRenderer: " + std::to_string(thickness.size()) +
                                  " thickness values for " +
                                  std::to_string(mesh.vertices.size()) + " vertices");
    if (const std::string p = camera_problem(view); !p.empty())
      throw std::invalid_argument("FilmRenderer camera: " + p);

    RgbImage picture(view.width, view.height);
    const bool empty = mesh.triangles.empty();
    if (!empty)
      {
        update_scene(mesh);
        reflectance_table(); // build it once, outside the threads
      }

    const View frame(view);
    surroundings.orient(frame.forward, frame.world_up,
                        std::atan(std::hypot(frame.half_width, frame.half_height)) * 180.0 / dealii::numbers::PI);
    const Environment &world    = surroundings;
    const double       exposure = reflection_exposure;
    const RTCScene     handle   = empty ? nullptr : scene->handle;
    const float       *normals  = empty ? nullptr : scene->shading_normals.data();
    const double offset = empty ? 0.0 : 1e-6 * scene->extent;

    const auto trace = [&](const Vector &from, const Vector &direction) -> LinearRGB {
      if (empty)
        return world.beyond(direction);
      LinearRGB light{{0.0, 0.0, 0.0}};
      LinearRGB through{{1.0, 1.0, 1.0}};

      LayerCollector layers;
      rtcInitIntersectContext(&layers.context);
      layers.context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT; // neighbouring primary rays
      RTCRayHit hit;
      hit.ray.org_x     = float(from[0]);
      hit.ray.org_y     = float(from[1]);
      hit.ray.org_z     = float(from[2]);
      hit.ray.dir_x     = float(direction[0]);
      hit.ray.dir_y     = float(direction[1]);
      hit.ray.dir_z     = float(direction[2]);
      hit.ray.tnear     = 0.0f;
      hit.ray.tfar      = std::numeric_limits<float>::infinity();
      hit.ray.time      = 0.0f;
      hit.ray.mask      = ~0u;
      hit.ray.id        = 0;
      hit.ray.flags     = 0;
      hit.hit.geomID    = RTC_INVALID_GEOMETRY_ID;
      hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(handle, &layers.context, &hit);

      float        next = 0.0f; // where the next layer may start
      unsigned int used = 0;
      for (unsigned int k = 0; k < layers.n && used < max_layers; ++k)
        {
          const LayerHit &layer = layers.hits[k];
          if (layer.t < next)
            continue;
          ++used;
          const auto  &tri = mesh.triangles[layer.triangle];
          const double u = layer.u, v = layer.v;
          const double h = (1.0 - u - v) * thickness[tri[0]] + u * thickness[tri[1]] +
                           v * thickness[tri[2]];
          // The smooth normal (corner normals interpolated like the
          // thickness) gives the incidence angle and the mirror direction.
          const float *corner = normals + 9 * std::size_t(layer.triangle);
          Vector       normal;
          for (unsigned int d = 0; d < 3; ++d)
            normal[d] = (1.0 - u - v) * corner[d] + u * corner[3 + d] + v * corner[6 + d];
          const double length = normal.norm();
          if (length > 0.0)
            {
              normal /= length;
              const double    along  = direction * normal;
              const Vector    mirror = direction - 2.0 * along * normal;
              const LinearRGB seen   = world.reflected(mirror);
              const LinearRGB r      = film_reflectance(h, std::abs(along));
              for (unsigned int i = 0; i < 3; ++i)
                {
                  light[i] += through[i] * exposure * r[i] * seen[i];
                  through[i] *= 1.0 - r[i];
                }
            }
          // Past a hit, the next layer must start a little beyond it, or
          // the same film (or its neighbour across an edge) counts twice.
          const double t = layer.t;
          next           = float(t + offset + 1e-6 * t);
        }
      const LinearRGB behind = world.beyond(direction);
      for (unsigned int k = 0; k < 3; ++k)
        light[k] += through[k] * behind[k];
      return light;
    };

    const unsigned int width = view.width, height = view.height;
    const PixelSamples pattern(samples);
    const bool         lens = frame.lens_radius > 0.0;
    dealii::parallel::apply_to_subranges(
      0u, height,
      [&](const unsigned int first_row, const unsigned int end_row) {
        std::vector<PixelSamples::Point> on_pixel, on_lens;
        for (unsigned int y = first_row; y < end_row; ++y)
          for (unsigned int x = 0; x < width; ++x)
            {
              // The mean light of the pixel's rays, in linear light: its
              // average radiance, encoded once.
              pattern.pixel(x, y, on_pixel, lens ? &on_lens : nullptr);
              LinearRGB c{{0.0, 0.0, 0.0}};
              for (unsigned int k = 0; k < on_pixel.size(); ++k)
                {
                  Vector from, direction;
                  const Vector pinhole = frame.direction(x + on_pixel[k][0], y + on_pixel[k][1], width, height);
                  if (lens)
                    frame.lens_ray(pinhole, on_lens[k], from, direction);
                  else
                    {
                      from      = frame.origin;
                      direction = pinhole;
                    }
                  const LinearRGB ray = trace(from, direction);
                  for (unsigned int i = 0; i < 3; ++i)
                    c[i] += ray[i];
                }
              unsigned char *pixel = picture.at(x, y);
              for (unsigned int i = 0; i < 3; ++i)
                pixel[i] = srgb_byte(c[i] / on_pixel.size());
            }
      },
      4);
    ++stats.images;
    return picture;
  }

  void FilmRenderer::render(const SurfaceMesh &mesh, const std::vector<double> &thickness,
                            const std::string &png_file)
  {
    write_png(png_file, image(mesh, thickness));
  }
} // namespace lamella::render
