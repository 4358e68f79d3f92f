// Built-in human keypoint sets (COCO-18, BODY_25), their body groups and
// default skeleton limbs. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <map>
#include <string>
#include <vector>

namespace ssm::config {

struct LimbSpec {
    std::string a, b;
    double max_length_m;
};

struct KeypointSet {
    std::string name;                                        // "COCO18", "BODY25" or "custom"
    std::vector<std::string> names;                          // in the estimator's order
    std::map<std::string, std::vector<std::string>> groups;  // built-in groups
    std::vector<LimbSpec> default_limbs;                     // empty for custom sets
};

// Returns false when `name` is not a built-in set.
bool builtin_keypoint_set(const std::string& name, KeypointSet& out);
std::vector<std::string> builtin_keypoint_set_names();

}  // namespace ssm::config
