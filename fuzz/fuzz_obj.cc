// libFuzzer harness: a Wavefront OBJ file as the file mesh source reads it
// (read_obj, then validate_and_orient and the deal.II triangulation built
// from the result). Every malformed file must end in InputError.

#include <deal.II/grid/tria.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/surface_mesh.h>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string file = lamella::fuzzing::scratch_file(data, size, "obj", ".obj");
  try
    {
      lamella::SurfaceMesh mesh = lamella::read_obj(file);
      lamella::validate_and_orient(mesh, file);
      // Bounded: the fuzzer should look for malformed files, not slow large ones.
      if (mesh.n_triangles() <= 2000)
        {
          dealii::Triangulation<2, 3> tria;
          lamella::build_triangulation(mesh, tria);
        }
    }
  catch (const lamella::InputError &)
    {}
  return 0;
}
