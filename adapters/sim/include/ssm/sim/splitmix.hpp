// SplitMix64 (Steele, Lea and Flood, 2014): the small seeded generator of the
// compensation sampling, identical on every platform (std:: distributions
// are not). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>

namespace ssm::sim {

inline uint64_t splitmix_next(uint64_t& s) {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
// Uniform in [0, 1) from the top 53 bits.
inline double splitmix_uniform(uint64_t& s) { return double(splitmix_next(s) >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace ssm::sim
