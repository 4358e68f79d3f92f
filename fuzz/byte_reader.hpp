// Deterministic decoding of fuzzer bytes into structured values.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace ssm_fuzz {

class ByteReader {
public:
    ByteReader(const uint8_t* d, size_t n) : d_(d), n_(n) {}
    uint8_t u8() { return pos_ < n_ ? d_[pos_++] : 0; }
    uint32_t u32() { uint32_t v = 0; for (int k = 0; k < 4; ++k) v = (v << 8) | u8(); return v; }
    uint32_t below(uint32_t n) { return n == 0 ? 0 : u32() % n; }
    double raw_double() {
        uint64_t b = 0;
        for (int k = 0; k < 8; ++k) b = (b << 8) | u8();
        double v;
        std::memcpy(&v, &b, sizeof v);
        return v;
    }
    // Mostly meaningful values, sometimes special ones (NaN, inf, subnormal, huge, raw bits).
    double value(double lo, double hi) {
        switch (u8() % 16) {
            case 0: return std::numeric_limits<double>::quiet_NaN();
            case 1: return std::numeric_limits<double>::infinity();
            case 2: return -std::numeric_limits<double>::infinity();
            case 3: return std::numeric_limits<double>::denorm_min();
            case 4: return raw_double();
            case 5: return -lo - 1.0;
            case 6: return hi * 2.0 + 1.0;
            case 7: return 0.0;
            default: return lo + (hi - lo) * (u32() / 4294967295.0);
        }
    }
    double sane(double lo, double hi) { return lo + (hi - lo) * (u32() / 4294967295.0); }
    bool empty() const { return pos_ >= n_; }

private:
    const uint8_t* d_;
    size_t n_;
    size_t pos_ = 0;
};

}  // namespace ssm_fuzz
