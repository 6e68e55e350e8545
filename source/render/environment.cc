#include <deal.II/base/numbers.h>

#include <lamella/render/environment.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lamella::render
{
  namespace
  {
    using Direction = dealii::Tensor<1, 3>;

    Direction unit(const Direction &v) { return v / v.norm(); }

    // 1 inside, 0 outside, a smoothstep over the outer fraction @p soft of
    // the half size (q = |offset| / half size).
    double edge_fade(double q, double soft)
    {
      if (q >= 1.0)
        return 0.0;
      if (q <= 1.0 - soft)
        return 1.0;
      const double s = (1.0 - q) / soft;
      return s * s * (3.0 - 2.0 * s);
    }

    // A light centred on @p centre, its width along @p across_hint (made
    // orthogonal to the centre), half opening angles in degrees.
    AreaLight area_light(const Direction &centre, const Direction &across_hint, double half_across_degrees,
                         double half_along_degrees, double radiance)
    {
      const double degree = dealii::numbers::PI / 180.0;
      AreaLight    light;
      light.centre      = unit(centre);
      light.across      = unit(across_hint - (across_hint * light.centre) * light.centre);
      light.along       = dealii::cross_product_3d(light.centre, light.across);
      light.half_across = std::tan(half_across_degrees * degree);
      light.half_along  = std::tan(half_along_degrees * degree);
      light.softness    = 0.35;
      light.radiance    = radiance;
      return light;
    }
  } // namespace

  double AreaLight::operator()(const Direction &d) const
  {
    const double t = d * centre;
    if (t <= 0.0)
      return 0.0;
    const double x = std::abs(d * across) / (t * half_across);
    const double y = std::abs(d * along) / (t * half_along);
    if (x >= 1.0 || y >= 1.0)
      return 0.0;
    return radiance * edge_fade(x, softness) * edge_fade(y, softness);
  }

  Environment Environment::studio()
  {
    return Environment();
  }

  Environment Environment::sky(double backdrop)
  {
    if (!(backdrop >= 0.0 && backdrop <= 1.0))
      throw std::invalid_argument("Environment: the sky's backdrop must be in [0, 1]");
    Environment e;
    e.kind  = Look::sky;
    e.label = "sky";
    e.grey  = backdrop;
    return e;
  }

  Environment Environment::map(HdrImage image, const std::string &name)
  {
    if (image.width == 0 || image.height == 0 ||
        image.pixels.size() != std::size_t(3) * image.width * image.height)
      throw std::invalid_argument("Environment: the map '" + name + "' is empty or malformed");
    Environment e;
    e.kind    = Look::map;
    e.label   = name;
    e.texture = std::make_shared<const HdrImage>(std::move(image));
    return e;
  }

  void Environment::orient(const Direction &forward_in, const Direction &up, double view_radius_degrees)
  {
    const double degree     = dealii::numbers::PI / 180.0;
    zenith                  = unit(up);
    const Direction forward = unit(forward_in);
    const Direction right   = unit(dealii::cross_product_3d(forward, zenith));
    const Direction above   = dealii::cross_product_3d(right, forward); // the image's up
    const Direction back    = -forward;

    // The map: its middle column faces x (or y) laid horizontal.
    Direction axis;
    axis[std::abs(zenith[0]) > std::cos(25.0 * degree) ? 1 : 0] = 1.0;
    front = unit(axis - (axis * zenith) * zenith);
    side  = dealii::cross_product_3d(zenith, front);

    // The studio, arranged around the camera: a large key light behind it
    // and above to its left (every film facing the camera mirrors it), a
    // tall fill light on its right, and a wide strip high up beyond the
    // films that the tops of bubbles and films seen from above catch: 48
    // degrees above the horizon, or higher (leaning back over the camera)
    // until its lower edge is 5 degrees above the highest direction the
    // camera sees.
    studio_lights.clear();
    if (kind != Look::studio)
      return;
    Direction ahead = forward - (forward * zenith) * zenith;
    if (ahead.norm() < 1e-6) // looking straight down or up
      ahead = above - (above * zenith) * zenith;
    ahead                  = unit(ahead);
    const double elevation = std::asin(std::clamp(forward * zenith, -1.0, 1.0)) / degree;
    const double strip     = std::max(48.0, elevation + view_radius_degrees + 25.0 + 5.0) * degree;
    studio_lights.push_back(area_light(back + 0.2 * above - 0.35 * right, right, 45, 40, key_radiance));
    studio_lights.push_back(area_light(right + 0.3 * back + 0.1 * above, back, 20, 35, fill_radiance));
    studio_lights.push_back(
      area_light(std::cos(strip) * ahead + std::sin(strip) * zenith, right, 60, 25, top_radiance));
  }

  double Environment::sky_radiance(const Direction &d, const Direction &up)
  {
    const double s = std::clamp(d * up, -1.0, 1.0);
    const double w = 0.5 * (1.0 + s);
    return sky_ground + (sky_zenith - sky_ground) * w * w;
  }

  LinearRGB Environment::studio_radiance(const Direction &d) const
  {
    double light = floor_radiance * std::max(0.0, -(d * zenith));
    for (const AreaLight &a : studio_lights)
      light += a(d);
    return {{light, light, light}};
  }

  // Bilinear between texel centres: u wraps around, v stops at the poles.
  LinearRGB Environment::map_radiance(const Direction &d) const
  {
    const HdrImage &m  = *texture;
    const double    pi = dealii::numbers::PI;
    const double    u  = 0.5 + std::atan2(d * side, d * front) / (2.0 * pi);
    const double    v  = std::acos(std::clamp(d * zenith, -1.0, 1.0)) / pi;
    const double    x  = u * m.width - 0.5;
    const double    y  = std::clamp(v * m.height - 0.5, 0.0, m.height - 1.0);
    const double    x0 = std::floor(x), y0 = std::floor(y);
    const double    fx = x - x0, fy = y - y0;
    const long      w  = m.width;
    const unsigned  c0 = ((long(x0) % w) + w) % w, c1 = (c0 + 1) % w;
    const unsigned  r0 = y0, r1 = std::min<unsigned>(r0 + 1, m.height - 1);
    LinearRGB       out;
    for (unsigned int k = 0; k < 3; ++k)
      out[k] = (1 - fy) * ((1 - fx) * m.at(c0, r0)[k] + fx * m.at(c1, r0)[k]) +
               fy * ((1 - fx) * m.at(c0, r1)[k] + fx * m.at(c1, r1)[k]);
    return out;
  }

  LinearRGB Environment::reflected(const Direction &d) const
  {
    switch (kind)
      {
        case Look::studio:
          return studio_radiance(d);
        case Look::sky:
          {
            const double s = sky_radiance(d, zenith);
            return {{s, s, s}};
          }
        case Look::map:
          break;
      }
    return map_radiance(d);
  }

  LinearRGB Environment::beyond(const Direction &d) const
  {
    if (kind == Look::sky)
      return {{grey, grey, grey}};
    return reflected(d);
  }
} // namespace lamella::render
