// libFuzzer harness: a Radiance .hdr environment map as Images/Environment
// reads it (read_hdr). Every malformed file must end in the reader's
// one-line std::runtime_error, within bounded memory (the size in the
// header is checked against the file's length before anything is
// allocated).

#include <lamella/render/hdr_image.h>

#include "fuzz_support.h"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string file = lamella::fuzzing::scratch_file(data, size, "hdr", ".hdr");
  try
    {
      const lamella::render::HdrImage image = lamella::render::read_hdr(file);
      if (image.pixels.size() != std::size_t(3) * image.width * image.height)
        __builtin_trap();
    }
  catch (const std::runtime_error &)
    {}
  return 0;
}
