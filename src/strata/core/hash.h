// Counter-based hashing: the source of every random number in strata.
// A random number is hash(seed, pixel, sample index, dimension) — a pure function, so an image is
// bit-identical for any thread count or tile order and any single sample can be replayed.
#pragma once

#include <cstdint>
#include <string_view>

namespace strata {

// SplitMix64's finaliser (Steele et al. 2014): a bijective 64-bit mixer with full avalanche.
constexpr uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Combines a hash with one more word; the golden-ratio increment keeps (a, b) and (b, a) apart.
constexpr uint64_t hashCombine(uint64_t h, uint64_t v) {
  return mix64(h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2)));
}

// A hash of a byte string (file contents, names): FNV-1a, finished with mix64.
constexpr uint64_t hashBytes(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return mix64(h ^ bytes.size());
}

// Output `counter` of the SplitMix64 stream keyed by `key`: the golden-ratio Weyl sequence, mixed.
constexpr uint64_t counterBits(uint64_t key, uint64_t counter) {
  return mix64(key + counter * 0x9e3779b97f4a7c15ull);
}

// The top 24 bits as a float in [0, 1): exactly representable, never 1.
constexpr float toUnitFloat(uint64_t bits) { return static_cast<float>(bits >> 40) * 0x1p-24f; }

}  // namespace strata
