// SHA-256 (FIPS 180-4), for configuration hashes. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <string>

namespace ssm::config {
// Lower-case hex digest of the bytes of `data`.
std::string sha256_hex(const std::string& data);
}  // namespace ssm::config
