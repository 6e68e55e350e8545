#pragma once

// 8-bit RGB images and their PNG files (libpng's simplified API).

#include <cstdint>
#include <string>
#include <vector>

namespace lamella::render
{
  /// An 8-bit RGB image, rows from top to bottom, three bytes per pixel
  /// (sRGB-encoded, as PNG viewers expect).
  struct RgbImage
  {
    unsigned int              width  = 0;
    unsigned int              height = 0;
    std::vector<std::uint8_t> pixels; // 3 * width * height

    RgbImage() = default;
    RgbImage(unsigned int width, unsigned int height)
      : width(width), height(height), pixels(std::size_t(3) * width * height, 0)
    {}

    std::uint8_t *at(unsigned int x, unsigned int y)
    {
      return pixels.data() + 3 * (std::size_t(y) * width + x);
    }
    const std::uint8_t *at(unsigned int x, unsigned int y) const
    {
      return pixels.data() + 3 * (std::size_t(y) * width + x);
    }
  };

  /// Writes @p image as an 8-bit RGB PNG. Throws std::runtime_error naming
  /// the file and libpng's reason when it cannot.
  void write_png(const std::string &file, const RgbImage &image);

  /// Reads any PNG, converted by libpng to 8-bit RGB (alpha composited on
  /// black). Throws std::runtime_error naming the file and the reason.
  RgbImage read_png(const std::string &file);
} // namespace lamella::render
