#pragma once

// Images of the film in its true interference colours, ray cast with
// Embree. Light model, parameters and limits: doc/rendering.md.
//
// Every pixel casts Samples per pixel rays from the camera (stratified
// over the pixel and, with an aperture, over the lens). Each film layer a
// ray crosses (the front and back of a bubble, bubbles behind bubbles)
// reflects the environment in the mirror direction with the film's
// reflectance R(thickness, angle) per linear RGB channel and passes on
// 1 - R (the film absorbs nothing); what gets through the last layer sees
// the environment beyond (lamella/render/environment.h):
//
//   ray = sum_k T_k * exposure * R_k * L(mirror_k) + T_n * L_beyond(direction),
//   T_0 = 1,  T_{k+1} = T_k * (1 - R_k),
//
// in linear light; a pixel is its rays' mean, sRGB-encoded at the end.

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <lamella/render/environment.h>
#include <lamella/render/png_image.h>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace lamella
{
  class Parameters;   // lamella/base/parameters.h
  struct SurfaceMesh; // lamella/mesh/surface_mesh.h
} // namespace lamella

namespace lamella::render
{
  struct Camera
  {
    dealii::Point<3>     position{0.15, -0.25, 0.12};
    dealii::Point<3>     target{0.0, 0.0, 0.0};
    /// World up: tilts the image and orients the environment. Need not be
    /// orthogonal to the view direction, only not parallel to it.
    dealii::Tensor<1, 3> up{{0.0, 0.0, 1.0}};
    /// Vertical, in degrees, in (0, 180).
    double               field_of_view_degrees = 35;
    unsigned int         width  = 640;
    unsigned int         height = 480;
    /// Radius of the lens [m]; 0 = a pinhole, everything sharp.
    double               aperture = 0;
    /// Distance from the camera to the plane in focus [m], along the view
    /// direction; 0 = the distance to the target.
    double               focus_distance = 0;
  };

  /// Why @p camera cannot make an image ("" if it can).
  std::string camera_problem(const Camera &camera);

  /// The film's reflectance in linear sRGB (per channel, D65 white = 1):
  /// the colour of lamella::render::InterferenceColourTable built with
  /// exposure 1, before its sRGB encoding. Thickness [m] (negative or NaN
  /// read as 0), cos_theta of the incidence angle. Built on first use (~1 s).
  LinearRGB film_reflectance(double thickness_m, double cos_theta);

  /// The sRGB transfer curve (IEC 61966-2-1) and its inverse, on [0, 1].
  double encode_srgb(double linear);
  double decode_srgb(double encoded);
  /// Clamped to [0, 1], encoded and rounded to 8 bits.
  unsigned char srgb_byte(double linear);

  class FilmRenderer
  {
  public:
    /// Film layers a ray crosses at most (the nearest); the light left
    /// after the last one sees the environment beyond.
    static constexpr unsigned int max_layers = 16;
    /// Rays a pixel at most.
    static constexpr unsigned int max_samples_per_pixel = 1024;

    struct Statistics
    {
      unsigned int scene_builds   = 0; // new Embree geometry (topology changed)
      unsigned int vertex_updates = 0; // vertex buffer refreshed, same triangles
      unsigned int images         = 0;
    };

    FilmRenderer();
    ~FilmRenderer();
    FilmRenderer(FilmRenderer &&) noexcept;
    FilmRenderer &operator=(FilmRenderer &&) noexcept;

    /// Declares subsection "Images".
    static void declare_parameters(dealii::ParameterHandler &prm);
    /// Reads subsection "Images"; an unusable camera or size is an
    /// InputError naming the entry.
    void parse_parameters(lamella::Parameters &prm);

    /// Time steps between images; 0 = no images.
    unsigned int interval() const { return image_interval; }
    const Camera &camera() const { return view; }
    /// What the film reflects and what is seen through it (default: studio).
    const Environment &environment() const { return surroundings; }
    /// Multiplier on the light the film reflects (not on the light seen
    /// through the film or around it).
    double exposure() const { return reflection_exposure; }
    /// Rays a pixel: stratified and jittered over the pixel (one: through
    /// its centre), their light averaged before the encoding.
    unsigned int samples_per_pixel() const { return samples; }

    /// Programmatic setup; throw std::invalid_argument on bad values.
    void set_camera(const Camera &camera);
    void set_environment(Environment environment) { surroundings = std::move(environment); }
    void set_exposure(double exposure);
    void set_samples_per_pixel(unsigned int rays);
    void set_interval(unsigned int steps) { image_interval = steps; }

    /// The image of @p mesh with per-vertex film thickness @p thickness [m]
    /// (one value per vertex). The Embree scene is kept between calls: when
    /// the triangles are unchanged only the vertex buffer is refreshed, and
    /// only if a vertex moved.
    RgbImage image(const lamella::SurfaceMesh &mesh, const std::vector<double> &thickness);

    /// image() written to @p png_file.
    void render(const lamella::SurfaceMesh &mesh, const std::vector<double> &thickness,
                const std::string &png_file);

    const Statistics &statistics() const { return stats; }

  private:
    struct Scene;

    void update_scene(const lamella::SurfaceMesh &mesh);

    unsigned int image_interval = 0;
    Camera       view;
    Environment  surroundings        = Environment::studio();
    double       reflection_exposure = 1.0;
    unsigned int samples             = 4;

    std::unique_ptr<Scene> scene;
    Statistics             stats;
  };
} // namespace lamella::render
