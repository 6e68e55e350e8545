#pragma once

// Shared by the fuzz harnesses: the readers take file names, so each input
// is written to a scratch file first. A harness accepts InputError (the
// one-line rejection every bad input must get) and nothing else: any other
// exception, a crash or a sanitizer report is a finding.

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

namespace lamella::fuzzing
{
  /// /tmp/lamella-fuzz-PID-TAG.EXT holding @p data (one per process and
  /// harness, rewritten for every input).
  inline std::string scratch_file(const std::uint8_t *data, std::size_t size, const std::string &tag,
                                  const std::string &extension)
  {
    const std::string name = "/tmp/lamella-fuzz-" + std::to_string(::getpid()) + "-" + tag + extension;
    static const struct Cleanup
    {
      std::string file;
      ~Cleanup() { std::remove(file.c_str()); }
    } cleanup{name};
    std::ofstream(name, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
    return name;
  }
} // namespace lamella::fuzzing
