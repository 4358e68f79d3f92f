// Built-in human keypoint sets (COCO-18, BODY_25, BODY_25B), their body groups and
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
    std::string name;                                        // "COCO18", "BODY25", "BODY25B" or "custom"
    std::vector<std::string> names;                          // in the estimator's order
    std::map<std::string, std::vector<std::string>> groups;  // built-in groups
    std::vector<LimbSpec> default_limbs;                     // custom sets: the body model's among its names
};

// Returns false when `name` is not a built-in set.
bool builtin_keypoint_set(const std::string& name, KeypointSet& out);
std::vector<std::string> builtin_keypoint_set_names();
// A cell's own list of names: no built-in groups; its default limbs are the body
// model's limbs between two of its names (a subset of a pose model, REQ-PER-012),
// so the cell and the perception skeleton check share one table (ASM-04).
KeypointSet custom_keypoint_set(const std::vector<std::string>& names);

}  // namespace ssm::config
