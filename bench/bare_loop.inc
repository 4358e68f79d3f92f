// One source for both ISA builds of the bare loop (see bare_loop.hpp): BARE_LANES
// doubles per vector, 4 on x86-64-v3 (one AVX2 register), 2 on the baseline
// ISA (one SSE2 register).
// SPDX-License-Identifier: Apache-2.0
#include <cstdint>
#include <cstring>

namespace {
typedef double vd __attribute__((vector_size(8 * BARE_LANES)));
typedef int64_t vl __attribute__((vector_size(8 * BARE_LANES)));
inline vd load(const double* p) {
    vd v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline bool any(vl m) {
    int64_t a = 0;
    for (int k = 0; k < BARE_LANES; ++k) a |= m[k];
    return a != 0;
}
}  // namespace

int BARE_NAME(const bare::Data& d) {
    vl stop = {}, red = {};
    for (unsigned p = 0; p < d.persons; ++p) {
        const double* hx = d.hx.data() + size_t{p} * d.padded;
        const double* hy = d.hy.data() + size_t{p} * d.padded;
        const double* hz = d.hz.data() + size_t{p} * d.padded;
        for (unsigned j = 0; j < d.robots; ++j) {
            const double* td2 = d.td2.data() + size_t{j} * d.padded;
            const double* tr2 = d.tr2.data() + size_t{j} * d.padded;
            const double rx = d.rx[j], ry = d.ry[j], rz = d.rz[j];
            for (unsigned i = 0; i < d.padded; i += BARE_LANES) {
                const vd dx = load(hx + i) - rx, dy = load(hy + i) - ry, dz = load(hz + i) - rz;
                const vd d2 = dx * dx + dy * dy + dz * dz;
                stop |= d2 <= load(td2 + i);
                red |= d2 <= load(tr2 + i);
            }
        }
    }
    return any(stop) ? 0 : (any(red) ? 1 : 2);
}
