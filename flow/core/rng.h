// rng.h — a small deterministic random number generator: the same numbers on every platform and
// standard library (std::normal_distribution is implementation-defined, so it would not be).
//
// xoshiro256** (Blackman & Vigna) seeded through SplitMix64; normals by Marsaglia's polar method,
// which needs only sqrt (exact in IEEE arithmetic) and log.
#pragma once
#include <cmath>
#include <cstdint>

namespace flow {

struct Rng {
  uint64_t s[4] = {};
  bool has_spare = false;  // the polar method makes normals in pairs
  double spare = 0;
};

inline uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline Rng make_rng(uint64_t seed) {
  Rng rng;
  for (uint64_t& word : rng.s) word = splitmix64(seed);
  return rng;
}

inline uint64_t next_u64(Rng& rng) {
  const auto rotl = [](uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  uint64_t* s = rng.s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0], s[3] ^= s[1], s[1] ^= s[2], s[0] ^= s[3], s[2] ^= t, s[3] = rotl(s[3], 45);
  return result;
}

inline double next_uniform(Rng& rng) { return double(next_u64(rng) >> 11) * 0x1.0p-53; }  // [0, 1)

// Uniform in [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 for the n used here).
inline uint32_t next_below(Rng& rng, uint32_t n) { return uint32_t(((next_u64(rng) >> 32) * n) >> 32); }

inline double next_normal(Rng& rng) {  // N(0, 1)
  if (rng.has_spare) {
    rng.has_spare = false;
    return rng.spare;
  }
  double u, v, r2;
  do {
    u = 2 * next_uniform(rng) - 1;
    v = 2 * next_uniform(rng) - 1;
    r2 = u * u + v * v;
  } while (r2 >= 1 || r2 == 0);
  const double scale = std::sqrt(-2 * std::log(r2) / r2);
  rng.spare = v * scale;
  rng.has_spare = true;
  return u * scale;
}

}  // namespace flow
