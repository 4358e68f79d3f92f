// COCO-18 and BODY_25 as OpenPose orders them (shared/reference/domain.md s.3).
// Default limb lengths are generous upper bounds on adult segment lengths
// (keypoint to keypoint, m), chosen well above typical adult dimensions so
// that ASM-04 holds for most adults; a cell may override them.
// SPDX-License-Identifier: Apache-2.0
#include "ssm/config/keypoint_sets.hpp"

namespace ssm::config {
namespace {

const std::vector<std::string> kCoco18 = {
    "nose", "neck", "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist", "r_hip",
    "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye", "r_ear", "l_ear"};
const std::vector<std::string> kBody25 = {
    "nose", "neck", "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist", "mid_hip",
    "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye", "r_ear", "l_ear",
    "l_big_toe", "l_small_toe", "l_heel", "r_big_toe", "r_small_toe", "r_heel"};

std::map<std::string, std::vector<std::string>> common_groups(bool body25) {
    std::map<std::string, std::vector<std::string>> g = {
        {"head", {"nose", "neck", "r_eye", "l_eye", "r_ear", "l_ear"}},  // the paper's "head"
        {"eyes", {"r_eye", "l_eye"}},
        {"ears", {"r_ear", "l_ear"}},
        {"shoulders", {"r_shoulder", "l_shoulder"}},
        {"elbows", {"r_elbow", "l_elbow"}},
        {"wrists", {"r_wrist", "l_wrist"}},
        {"hips", {"r_hip", "l_hip"}},
        {"knees", {"r_knee", "l_knee"}},
        {"ankles", {"r_ankle", "l_ankle"}},
        {"arms", {"r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist"}},
        {"legs", {"r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle"}},
    };
    if (body25) {
        g["hips"].push_back("mid_hip");
        g["feet"] = {"l_big_toe", "l_small_toe", "l_heel", "r_big_toe", "r_small_toe", "r_heel"};
    }
    return g;
}

std::vector<LimbSpec> common_limbs(bool body25) {
    std::vector<LimbSpec> l = {
        {"neck", "r_shoulder", 0.30}, {"neck", "l_shoulder", 0.30}, {"r_shoulder", "r_elbow", 0.40},
        {"r_elbow", "r_wrist", 0.35}, {"l_shoulder", "l_elbow", 0.40}, {"l_elbow", "l_wrist", 0.35},
        {"r_hip", "r_knee", 0.55},    {"r_knee", "r_ankle", 0.55},     {"l_hip", "l_knee", 0.55},
        {"l_knee", "l_ankle", 0.55},  {"neck", "nose", 0.30},         {"nose", "r_eye", 0.08},
        {"r_eye", "r_ear", 0.15},     {"nose", "l_eye", 0.08},        {"l_eye", "l_ear", 0.15}};
    if (body25) {
        // BODY_25 joins the hips through mid_hip (limbs 1-8, 8-9, 8-12) and adds the feet.
        l.push_back({"neck", "mid_hip", 0.70});
        l.push_back({"mid_hip", "r_hip", 0.20});
        l.push_back({"mid_hip", "l_hip", 0.20});
        l.push_back({"l_ankle", "l_big_toe", 0.30});
        l.push_back({"l_big_toe", "l_small_toe", 0.10});
        l.push_back({"l_ankle", "l_heel", 0.15});
        l.push_back({"r_ankle", "r_big_toe", 0.30});
        l.push_back({"r_big_toe", "r_small_toe", 0.10});
        l.push_back({"r_ankle", "r_heel", 0.15});
    } else {
        l.push_back({"neck", "r_hip", 0.70});
        l.push_back({"neck", "l_hip", 0.70});
    }
    return l;
}

}  // namespace

bool builtin_keypoint_set(const std::string& name, KeypointSet& out) {
    if (name == "COCO18") {
        out = KeypointSet{name, kCoco18, common_groups(false), common_limbs(false)};
        return true;
    }
    if (name == "BODY25") {
        out = KeypointSet{name, kBody25, common_groups(true), common_limbs(true)};
        return true;
    }
    return false;
}

std::vector<std::string> builtin_keypoint_set_names() { return {"COCO18", "BODY25"}; }

}  // namespace ssm::config
