#include <lamella/render/png_image.h>

#include <png.h>

#include <cstring>
#include <stdexcept>

namespace lamella::render
{
  namespace
  {
    png_image blank_png_image()
    {
      png_image image;
      std::memset(&image, 0, sizeof image);
      image.version = PNG_IMAGE_VERSION;
      return image;
    }

    [[noreturn]] void png_failure(const std::string &what, const std::string &file,
                                  png_image &image)
    {
      const std::string reason = image.message[0] ? image.message : "unknown libpng error";
      png_image_free(&image);
      throw std::runtime_error(what + " '" + file + "': " + reason);
    }
  } // namespace

  void write_png(const std::string &file, const RgbImage &image)
  {
    if (image.width == 0 || image.height == 0 ||
        image.pixels.size() != std::size_t(3) * image.width * image.height)
      throw std::runtime_error("cannot write PNG file '" + file +
                               "': the image is empty or its pixel array has the wrong size");
    png_image png = blank_png_image();
    png.width     = image.width;
    png.height    = image.height;
    png.format    = PNG_FORMAT_RGB;
    // 8-bit data is taken as sRGB-encoded, which is what we hand over.
    if (!png_image_write_to_file(&png, file.c_str(), /*convert_to_8bit=*/0,
                                 image.pixels.data(), png_int_32(3 * image.width),
                                 /*colormap=*/nullptr))
      png_failure("cannot write PNG file", file, png);
    png_image_free(&png);
  }

  RgbImage read_png(const std::string &file)
  {
    png_image png = blank_png_image();
    if (!png_image_begin_read_from_file(&png, file.c_str()))
      png_failure("cannot read PNG file", file, png);
    png.format = PNG_FORMAT_RGB;
    RgbImage image(png.width, png.height);
    if (!png_image_finish_read(&png, /*background=*/nullptr, image.pixels.data(),
                               png_int_32(3 * image.width), /*colormap=*/nullptr))
      png_failure("cannot read PNG file", file, png);
    png_image_free(&png);
    return image;
  }
} // namespace lamella::render
