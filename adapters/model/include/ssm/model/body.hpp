// The one model of human bodies the adapters share: the keypoint sets of the
// pose estimators (COCO-18, BODY_25, BODY_25B, COCO-17) in the estimators'
// order, the body groups a cell can name, and the default skeleton limbs with
// their length bounds. The cell configuration's default limbs and the
// perception skeleton check both come from default_limbs() (ASM-04).
// Adapter code, no dependencies.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <map>
#include <string>
#include <vector>

namespace ssm::model {

// Keypoint names in the estimator's order.
const std::vector<std::string>& coco18_names();
const std::vector<std::string>& body25_names();
const std::vector<std::string>& body25b_names();  // OpenPose experimental: COCO-17 order, neck, head top, feet
const std::vector<std::string>& coco17_names();

struct Limb {
    std::string a, b;
    double max_length_m;  // an upper bound on the keypoint-to-keypoint distance
};

// The default limbs among `names`: every limb of the one table whose two
// keypoints are both in `names`, in table order; a set without mid_hip joins
// the hips to the neck (0.70 m). Generous upper bounds on adult segment
// lengths, chosen well above typical adult dimensions (ASM-04).
std::vector<Limb> default_limbs(const std::vector<std::string>& names);

// The body groups a cell can name (the paper's "head", "arms", ...), each
// restricted to keypoints of `names`; a group with no member is left out.
std::map<std::string, std::vector<std::string>> body_groups(const std::vector<std::string>& names);

}  // namespace ssm::model
