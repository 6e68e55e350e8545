// libFuzzer harness: a face-label file (read_face_labels) for a mesh of
// n faces; the first two bytes of the input choose n (0..65535), the rest
// is the file. Every malformed file must end in InputError.

#include <lamella/base/errors.h>
#include <lamella/mesh/readers.h>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  if (size < 2)
    return 0;
  const unsigned int n_faces = data[0] | (data[1] << 8);
  const std::string  file    = lamella::fuzzing::scratch_file(data + 2, size - 2, "labels", ".txt");
  try
    {
      const auto labels = lamella::read_face_labels(file, n_faces);
      if (labels.size() != n_faces)
        __builtin_trap(); // a successful read has a label pair per face
    }
  catch (const lamella::InputError &)
    {}
  return 0;
}
