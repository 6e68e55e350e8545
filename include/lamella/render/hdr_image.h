#pragma once

// High-dynamic-range images in Radiance's RGBE format (.hdr, "#?RADIANCE"):
// the environment maps of lamella/render/environment.h. Only reading: flat
// and run-length encoded scanlines (both the old and the new scheme),
// top-down (-Y) and bottom-up (+Y) rows, the header's EXPOSURE.

#include <cstddef>
#include <string>
#include <vector>

namespace lamella::render
{
  /// Linear RGB radiance, three floats per pixel, rows from top to bottom.
  struct HdrImage
  {
    unsigned int       width  = 0;
    unsigned int       height = 0;
    std::vector<float> pixels; // 3 * width * height

    const float *at(unsigned int x, unsigned int y) const
    {
      return pixels.data() + 3 * (std::size_t(y) * width + x);
    }
  };

  /// Reads a Radiance .hdr file. Its header (first line "#?RADIANCE" or
  /// another "#?" program name; FORMAT=32-bit_rle_rgbe if any; EXPOSURE=E
  /// divides the values by E) ends with an empty line, then "-Y H +X W" or
  /// "+Y H +X W" and H scanlines. A pixel is (R, G, B, e): channel c is
  /// c * 2^(e - 136), 0 when e = 0. Throws std::runtime_error with one line
  /// naming the file and what is wrong (cannot open, not an HDR file, XYZE
  /// pixels, a bad size, a truncated or corrupt scanline).
  HdrImage read_hdr(const std::string &file);

  /// The same from the file's bytes; @p name is used in messages only.
  HdrImage parse_hdr(const std::string &bytes, const std::string &name);
} // namespace lamella::render
