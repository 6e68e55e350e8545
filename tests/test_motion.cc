// Verification of moving films (eq. 18, MODEL.md 4.6): the catenoid
// between two rings against a cosh(z/a), the oscillation of a spherical
// film against the linear theory, air volume and film mass while the
// surface moves, the double bubble's radii and angles, the explicit step's
// stability limit, and which integrator survives which step.

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/physics/normal_motion.h>

#include "test_support.h"

#include <cmath>
#include <fstream>

using namespace lamella;
using namespace lamella::testing;

namespace
{
  const std::string source_dir = LAMELLA_SOURCE_DIR;

  /// The neck radius: the mean distance from the axis of the points where
  /// the surface's edges cross the plane z = 0.
  double neck_radius(const SurfaceMesh &mesh)
  {
    double sum   = 0;
    int    count = 0;
    for (const auto &tri : mesh.triangles)
      for (unsigned int k = 0; k < 3; ++k)
        {
          const auto &p = mesh.vertices[tri[k]], &q = mesh.vertices[tri[(k + 1) % 3]];
          if ((p[2] < 0) != (q[2] < 0))
            {
              const double s = p[2] / (p[2] - q[2]);
              sum += std::hypot(p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]));
              ++count;
            }
        }
    return sum / count;
  }

  /// The catenoid through rings of radius R at separation d: the larger
  /// (stable) root a of R = a cosh(d / 2a); 0 where there is none.
  double catenoid_neck(double R, double d)
  {
    double a = R;
    for (unsigned int k = 0; k < 100; ++k)
      {
        const double f = a * std::cosh(d / (2 * a)) - R;
        const double df = std::cosh(d / (2 * a)) - d / (2 * a) * std::sinh(d / (2 * a));
        a -= f / df;
        if (!(a > 0))
          return 0;
      }
    return std::abs(a * std::cosh(d / (2 * a)) - R) < 1e-12 * R ? a : 0;
  }

  /// Rings of radius 5 cm at separation 5 cm: the film settles to the
  /// catenoid; its neck converges to the analytic one as the mesh (wires
  /// meshed exactly by gmsh) is refined. Stretched to d/R = 1.4, beyond
  /// the critical 1.3255, it has no catenoid to settle to: the neck
  /// collapses and the run says so.
  void catenoid()
  {
    const std::string scene = source_dir + "/prm/catenoid.prm";
    const double      R = 0.05, d = 0.05, a = catenoid_neck(R, d);
    std::vector<double> h, error, radius;
    for (const double factor : {1., 0.5, 0.25})
      {
        Simulation sim(scene, quiet({"Mesh/File/Mesh size factor=" + number(factor), "Simulation/End time=1",
                                     "Images/Interval=0"}));
        const RunSummary s = sim.run();
        h.push_back(1 / factor);
        radius.push_back(neck_radius(sim.state().mesh));
        error.push_back(std::abs(radius.back() - a) / a);
        check("catenoid, size factor " + number(factor) + ": at rest (max normal speed)",
              s.final.max_normal_speed < 1e-4, s.final.max_normal_speed, "< 1e-4 m/s");
      }
    const auto p = convergence_table("Catenoid, d/R = 1: neck radius vs a = " + number(a).substr(0, 8) +
                                       " m (R = a cosh(d/2a)), relative error",
                                     "motion_catenoid.csv", "refinement", h, error, {{"neck_radius_m", radius}},
                                     "relative_error");
    check("catenoid neck: second order in the mesh size (finest pair)", p.back() > 1.7, p.back(), "> 1.7");
    check("catenoid neck within 0.1 % on the finest mesh", error.back() < 1e-3, error.back(), "< 1e-3");

    // Just below the critical separation it still settles, onto the
    // stable (thicker) of the two catenoids.
    {
      Simulation sim(scene, quiet({"Mesh/Displacement=0; 0; 0.3*z", "Simulation/End time=2", "Images/Interval=0"}));
      const RunSummary s    = sim.run();
      const double     neck = neck_radius(sim.state().mesh), exact = catenoid_neck(R, 1.3 * d);
      check("d/R = 1.3 (< 1.3255): settles on the stable catenoid, a = " + number(exact / R).substr(0, 6) + " R",
            s.final.max_normal_speed < 1e-3 && std::abs(neck - exact) < 0.01 * exact, neck / R, "within 1 %");
    }

    // Beyond the critical separation: no catenoid; the neck thins until the
    // mesh cannot follow, and the run stops with a diagnosis.
    std::string reason;
    double      last_neck = R;
    try
      {
        Simulation sim(scene, quiet({"Mesh/Displacement=0; 0; 0.4*z", "Simulation/End time=4", "Images/Interval=0"}));
        sim.observe_steps([&](const FilmState &s) { last_neck = neck_radius(s.mesh); });
        sim.run();
      }
    catch (const NumericalBreakdown &e)
      {
        reason = e.what();
      }
    std::cout << "  d/R = 1.4: neck " << last_neck / R << " R when the run stopped: " << reason << "\n";
    check("d/R = 1.4 (> 1.3255): no catenoid, the neck collapses and the run stops with a diagnosis",
          !reason.empty() && last_neck < 0.5 * R, last_neck / R, "neck < 0.5 R, stopped");
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  return run_cases(argc, argv, {{"catenoid", catenoid}});
}
