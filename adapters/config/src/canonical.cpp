// Implements: REQ-CFG-005
// SPDX-License-Identifier: Apache-2.0
#include "ssm/config/cell_config.hpp"

namespace ssm::config {
namespace {
nlohmann::json normalise(const nlohmann::json& j) {
    if (j.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = j.begin(); it != j.end(); ++it)
            out[it.key()] = normalise(it.value());
        return out;
    }
    if (j.is_array()) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& v : j)
            out.push_back(normalise(v));
        return out;
    }
    if (j.is_number())
        return nlohmann::json(j.get<double>());
    return j;
}
}  // namespace

std::string canonical_json(const nlohmann::json& j) { return normalise(j).dump(); }
}  // namespace ssm::config
