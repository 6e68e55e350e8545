#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/types.h>

#include <lamella/mesh/gmsh_session.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lamella
{
  /// The curves of a .geo file's physical curves (the wires), so that a
  /// vertex added on a wire goes onto gmsh's geometry, not onto a chord: a
  /// ring stays a circle, a spline wire its spline. gmsh is opened on the
  /// first query and closed with the object (gmsh has one global state:
  /// keep it for one remesh, not for the run).
  class WireCurves
  {
  public:
    /// @p scale: the mesh's coordinates are the model's times this.
    WireCurves(const std::string &geo_file, double scale);

    /// The point halfway (in the curve's parameter) between @p a and @p b
    /// on the curve of wire @p wire that holds both; none where no curve of
    /// that wire does (a mesh displaced or refined off the model).
    std::optional<dealii::Point<3>> middle(dealii::types::boundary_id wire, const dealii::Point<3> &a,
                                           const dealii::Point<3> &b);

    /// The distance from @p p to the nearest curve of wire @p wire.
    double distance(dealii::types::boundary_id wire, const dealii::Point<3> &p);

  private:
    void open();

    std::string                                          file_name;
    double                                               scale;
    std::unique_ptr<GmshSession>                         session;
    std::map<dealii::types::boundary_id, std::vector<int>> curves; ///< the model's curves of each wire
    /// Per model curve: its parameter's start and range, and whether it is
    /// closed (its parameter jumps at the seam).
    struct Parameter
    {
      double low = 0, period = 1;
      bool   closed = false;
    };
    std::map<int, Parameter> parameter;
  };
} // namespace lamella
