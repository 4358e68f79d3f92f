// The built-in keypoint sets COCO18, BODY25 and BODY25B of a cell: names, groups and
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
    const std::vector<std::string>* names = name == "COCO18"    ? &model::coco18_names()
                                            : name == "BODY25"  ? &model::body25_names()
                                            : name == "BODY25B" ? &model::body25b_names()
                                                                : nullptr;
    if (names == nullptr)
        return false;
    out = KeypointSet{name, *names, model::body_groups(*names), limbs_of(*names)};
    return true;
}

KeypointSet custom_keypoint_set(const std::vector<std::string>& names) {
    return KeypointSet{"custom", names, {}, limbs_of(names)};
}

std::vector<std::string> builtin_keypoint_set_names() { return {"COCO18", "BODY25", "BODY25B"}; }

}  // namespace ssm::config
