// The bare loop for x86-64-v3 (AVX2); compiled with -march=x86-64-v3.
// SPDX-License-Identifier: Apache-2.0
#include "bare_loop.hpp"
#define BARE_NAME bare::mode_v3
#define BARE_LANES 4
#include "bare_loop.inc"
