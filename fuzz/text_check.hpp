// What the fuzz targets require of a refusal message (spec/inputs.md rule 7):
// one line of UTF-8 text.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>
#include <string>

namespace ssm_fuzz {

// Valid UTF-8 without control characters (a lead byte, then its continuation
// bytes 10xxxxxx; no byte below 0x20, so no line break, and no DEL).
inline bool utf8_text(const std::string& s) {
    for (size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        size_t n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : 9;
        if (n == 9 || (n == 0 && (c < 0x20 || c == 0x7F)) || i + n >= s.size()) return false;
        for (size_t k = 1; k <= n; ++k)
            if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return false;
        i += n + 1;
    }
    return true;
}

}  // namespace ssm_fuzz
