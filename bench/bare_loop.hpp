// The reference of issue #18: a bare mode loop, no validation, no state, no
// smallest-margin pair, no missing keypoints. Structure of arrays, squared
// distances against precomputed squared thresholds, comparison masks
// OR-reduced. Built twice: for x86-64-v3 (AVX2, bare_loop_v3.cpp) and for the
// baseline ISA (bare_loop_base.cpp), from one source (bare_loop.inc).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>
#include <vector>

namespace bare {

struct Data {
    unsigned persons = 0, types = 0, robots = 0, padded = 0;  // padded: types rounded up to 4 (both lane counts)
    std::vector<double> hx, hy, hz;   // [person][padded type]
    std::vector<double> rx, ry, rz;   // [robot]
    std::vector<double> td2, tr2;     // [robot][padded type]: squared S_d, S_d_red (+ margin)
};

// 0 = STOP, 1 = REDUCED, 2 = NORMAL.
int mode_v3(const Data& d);
int mode_base(const Data& d);

}  // namespace bare
