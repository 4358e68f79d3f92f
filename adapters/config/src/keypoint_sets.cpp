// The built-in keypoint sets COCO18 and BODY25 of a cell: names, groups and
// default limbs from the one body model (adapters/model, ssm/model/body.hpp),
// the same table the perception skeleton check uses (ASM-04); a cell may
// override the limbs.
// SPDX-License-Identifier: Apache-2.0
#include "ssm/config/keypoint_sets.hpp"

#include "ssm/model/body.hpp"

namespace ssm::config {
namespace {
std::vector<LimbSpec> limbs_of(const std::vector<std::string>& names) {
    std::vector<LimbSpec> out;
    for (const model::Limb& l : model::default_limbs(names))
        out.push_back({l.a, l.b, l.max_length_m});
    return out;
}
}  // namespace

bool builtin_keypoint_set(const std::string& name, KeypointSet& out) {
    if (name == "COCO18" || name == "BODY25") {
        const auto& names = name == "COCO18" ? model::coco18_names() : model::body25_names();
        out = KeypointSet{name, names, model::body_groups(names), limbs_of(names)};
        return true;
    }
    return false;
}

std::vector<std::string> builtin_keypoint_set_names() { return {"COCO18", "BODY25"}; }

}  // namespace ssm::config
