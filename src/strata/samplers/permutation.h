// Hash-based permutations and scrambles, the shared tools of the stratified and Sobol samplers.
#pragma once

#include <bit>
#include <cstdint>

#include "strata/core/hash.h"

namespace strata {

// Element i of a pseudo-random permutation of [0, n) chosen by `seed` (Kensler 2013, "Correlated
// Multi-Jittered Sampling", permute(): a hash on the next power of two, cycle-walked into [0, n)).
// A bijection for every seed, so each element appears exactly once.
constexpr uint32_t permutationElement(uint32_t i, uint32_t n, uint32_t seed) {
  uint32_t w = n - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= seed;
    i *= 0xe170893d;
    i ^= seed >> 16;
    i ^= (i & w) >> 4;
    i ^= seed >> 8;
    i *= 0x0929eb3f;
    i ^= seed >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | seed >> 27;
    i *= 0x6935fa69;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & w) >> 2;
    i *= 0xc860a3df;
    i &= w;
    i ^= i >> 5;
  } while (i >= n);
  return (i + seed) % n;
}

// Bits within each byte swapped in three steps, then the bytes by one bswap (std::byteswap is
// C++23): the Sobol samplers reverse three words per 2-D sample.
constexpr uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  return __builtin_bswap32(x);
}

// The Laine–Karras-style hash of Burley 2020 ("Practical Hash-based Owen Scrambling", its
// improved constants): bit k of the result depends only on bits 0…k of x (additions and
// multiplications carry upwards only), so on bit-reversed values it is a nested scramble.
constexpr uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Owen scrambling of a 32-bit fixed-point number, by hashing: each bit is flipped by a function
// of the bits above it only, so the scramble is a nested uniform permutation of the binary
// intervals — the Laine–Karras hash applied to the bit-reversed value. Samplers that already hold
// reversed values call laineKarras directly and save the two reversals.
constexpr uint32_t owenScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

// 64 hashed bits for (pixel key, dimension): the per-dimension seeds of a sample, one mix each.
constexpr uint64_t dimensionHash(uint64_t pixelKey, uint32_t dimension) {
  return counterBits(pixelKey, uint64_t(dimension) + 1);
}

}  // namespace strata
