// libFuzzer harness: a gmsh .msh file (any format version) as the file mesh
// source reads it: read_gmsh, then validate_and_orient. Every malformed
// file must end in InputError.

#include <lamella/base/errors.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/surface_mesh.h>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string file = lamella::fuzzing::scratch_file(data, size, "msh", ".msh");
  try
    {
      lamella::SurfaceMesh mesh = lamella::read_gmsh(file);
      lamella::validate_and_orient(mesh, file);
    }
  catch (const lamella::InputError &)
    {}
  return 0;
}
