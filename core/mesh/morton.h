// Morton (Z-curve) codes: points close in space get close codes, for
// orders that keep neighbours close in memory.
#pragma once

#include <cstdint>

namespace nonobtuse {

// Spreads the low 21 bits of x to every third bit (bit i to bit 3i).
inline uint64_t spread_bits_21(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace nonobtuse
