#include <deal.II/base/function_parser.h>
#include <deal.II/lac/vector.h>

#include <lamella/app/input_checks.h>
#include <lamella/base/errors.h>

#include <cmath>
#include <sstream>

namespace lamella
{
  void require_finite_expressions(const Parameters &prm, const SurfaceMesh &mesh, double t)
  {
    for (const auto &e : prm.expressions())
      {
        dealii::FunctionParser<3> f(e.n_components);
        f.initialize("x,y,z,t", e.text, e.constants, /*time_dependent=*/true);
        f.set_time(t);
        const bool per_vertex = e.n_components == 1;
        const unsigned int n  = per_vertex ? mesh.n_vertices() : mesh.n_triangles();
        dealii::Vector<double> value(e.n_components);
        for (unsigned int k = 0; k < n; ++k)
          {
            dealii::Point<3> p;
            if (per_vertex)
              p = mesh.vertices[k];
            else
              {
                for (const unsigned int v : mesh.triangles[k])
                  p += mesh.vertices[v];
                p /= 3.;
              }
            f.vector_value(p, value);
            for (unsigned int c = 0; c < e.n_components; ++c)
              if (!std::isfinite(value[c]))
                {
                  std::ostringstream msg;
                  msg << e.origin << ": not finite (" << value[c] << ")"
                      << (e.n_components > 1 ? " in component " + std::to_string(c + 1) : "")
                      << " at " << (per_vertex ? "vertex " : "the centroid of triangle ") << k
                      << ", (" << p[0] << ", " << p[1] << ", " << p[2] << "), t = " << t << " s";
                  throw InputError(msg.str());
                }
          }
      }
  }
} // namespace lamella
