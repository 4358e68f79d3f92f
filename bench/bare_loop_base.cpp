// The bare loop for the baseline ISA (no -march option).
// SPDX-License-Identifier: Apache-2.0
#include "bare_loop.hpp"
#define BARE_NAME bare::mode_base
#define BARE_LANES 2
#include "bare_loop.inc"
