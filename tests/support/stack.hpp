// Test helper: fill the stack below the caller with one byte value, so that a
// kernel local read before it is written shows as that value (a test of "no
// uninitialised read" that does not depend on what happened to be there).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>

namespace ssm_test {

__attribute__((noinline)) inline void fill_stack(unsigned char value) {
    volatile unsigned char buf[65536];
    for (std::size_t k = 0; k < sizeof buf; ++k) buf[k] = value;
}

}  // namespace ssm_test
