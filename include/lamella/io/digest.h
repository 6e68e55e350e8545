#pragma once

#include <cstddef>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <string>

namespace lamella
{
  /// 64-bit FNV-1a of @p n bytes, continuing from @p hash (so a file can be
  /// digested as it grows): the checkpoint's checksum, the state digest,
  /// the digest of diagnostics.csv a checkpoint records.
  inline std::uint64_t fnv1a(const char *data, std::size_t n,
                             std::uint64_t hash = 0xcbf29ce484222325ull)
  {
    for (std::size_t k = 0; k < n; ++k)
      hash = (hash ^ static_cast<unsigned char>(data[k])) * 0x100000001b3ull;
    return hash;
  }

  /// @p value as 16 hex digits.
  inline std::string hex_digits(std::uint64_t value)
  {
    std::ostringstream hex;
    hex << std::hex << std::setw(16) << std::setfill('0') << value;
    return hex.str();
  }
} // namespace lamella
