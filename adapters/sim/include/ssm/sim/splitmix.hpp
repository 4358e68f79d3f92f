// SplitMix64 (Steele, Lea and Flood, 2014): the one small seeded generator of
// the simulator, the compensation sampling and `ssm verify`, with its
// samplers (uniform, Box-Muller normal). The same numbers on every platform
// and standard library (std:: distributions are not), so a printed seed
// reproduces anywhere. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ssm::sim {

// The SplitMix64 output function (also a good 64-bit hash of z).
inline uint64_t splitmix_mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
inline uint64_t splitmix_next(uint64_t& s) { return splitmix_mix(s += 0x9E3779B97F4A7C15ull); }
// Uniform in [0, 1) from the top 53 bits.
inline double splitmix_unit(uint64_t z) { return double(z >> 11) * (1.0 / 9007199254740992.0); }
inline double splitmix_uniform(uint64_t& s) { return splitmix_unit(splitmix_next(s)); }

// The generator as an object, with the samplers every user shares.
struct SplitMix64 {
    uint64_t s;
    explicit SplitMix64(uint64_t seed) : s(seed) {}
    uint64_t next() { return splitmix_next(s); }
    double uniform() { return splitmix_uniform(s); }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    // Standard normal (Box-Muller, one value per two uniforms).
    double normal() {
        const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * 3.14159265358979323846 * u2);
    }
};

}  // namespace ssm::sim
