#include <lamella/base/errors.h>
#include <lamella/mesh/wire_curves.h>

#include <gmsh.h>

#include <cmath>
#include <limits>

namespace lamella
{
  WireCurves::WireCurves(const std::string &geo_file, double scale)
    : file_name(geo_file)
    , scale(scale)
  {}

  void WireCurves::open()
  {
    if (session)
      return;
    session = std::make_unique<GmshSession>();
    try
      {
        gmsh::open(file_name);
      }
    catch (...)
      {
        throw InputError(file_name + ": gmsh cannot read it again for the wires' curves: " +
                         GmshSession::last_error("unknown error"));
      }
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, 1);
    for (const auto &[dim, tag] : groups)
      {
        auto &of_wire = curves[dealii::types::boundary_id(tag)];
        gmsh::model::getEntitiesForPhysicalGroup(dim, tag, of_wire);
        for (const int c : of_wire)
          {
            std::vector<double> low, high, ends;
            gmsh::model::getParametrizationBounds(1, c, low, high);
            gmsh::model::getValue(1, c, {low[0], high[0]}, ends);
            const double size = std::hypot(ends[0], ends[1], ends[2]) + std::hypot(ends[3], ends[4], ends[5]);
            parameter[c]      = {low[0], high[0] - low[0],
                                 std::hypot(ends[0] - ends[3], ends[1] - ends[4], ends[2] - ends[5]) <= 1e-9 * size};
          }
      }
  }

  namespace
  {
    std::vector<double> coordinates(const dealii::Point<3> &p, double scale)
    {
      return {p[0] / scale, p[1] / scale, p[2] / scale};
    }

    double gap(const std::vector<double> &x, const std::vector<double> &y, unsigned int k)
    {
      return std::hypot(x[3 * k] - y[3 * k], x[3 * k + 1] - y[3 * k + 1], x[3 * k + 2] - y[3 * k + 2]);
    }
  } // namespace

  double WireCurves::distance(dealii::types::boundary_id wire, const dealii::Point<3> &p)
  {
    open();
    double              best = std::numeric_limits<double>::infinity();
    std::vector<double> closest, t;
    const auto          x = coordinates(p, scale);
    for (const int c : curves[wire])
      {
        gmsh::model::getClosestPoint(1, c, x, closest, t);
        best = std::min(best, gap(x, closest, 0));
      }
    return best * scale;
  }

  std::optional<dealii::Point<3>> WireCurves::middle(dealii::types::boundary_id wire, const dealii::Point<3> &a,
                                                     const dealii::Point<3> &b)
  {
    open();
    std::vector<double> x = coordinates(a, scale), closest, t;
    const auto          xb = coordinates(b, scale);
    x.insert(x.end(), xb.begin(), xb.end());
    // Both ends on the curve to far below the edge (gmsh's nodes are on it
    // to round-off, its projection to about 1e-12 of the model).
    const double tolerance = 1e-6 * a.distance(b) / scale;
    for (const int c : curves[wire])
      {
        gmsh::model::getClosestPoint(1, c, x, closest, t);
        if (!(gap(x, closest, 0) <= tolerance && gap(x, closest, 1) <= tolerance))
          continue;
        // (OpenCASCADE's curves give no parameters with the closest point.)
        gmsh::model::getParametrization(1, c, closest, t);
        // A closed curve's parameter jumps at its seam: the edge's middle is
        // then half a period away from the plain mean.
        const Parameter &range  = parameter[c];
        double           middle = 0.5 * (t[0] + t[1]);
        if (range.closed && std::abs(t[0] - t[1]) > 0.5 * range.period)
          middle += middle < range.low + 0.5 * range.period ? 0.5 * range.period : -0.5 * range.period;
        std::vector<double> m;
        gmsh::model::getValue(1, c, {middle}, m);
        const dealii::Point<3> p(scale * m[0], scale * m[1], scale * m[2]);
        // Near the chord's middle (an arc of an edge bows out by far less);
        // a parameter far from arc length could put it elsewhere.
        if (p.distance(0.5 * (a + b)) <= 0.25 * a.distance(b))
          return p;
      }
    return std::nullopt;
  }
} // namespace lamella
