// The model of human bodies: keypoint sets, groups, default limbs.
// SPDX-License-Identifier: Apache-2.0
#include "ssm/model/body.hpp"

#include <algorithm>

namespace ssm::model {

const std::vector<std::string>& coco18_names() {
    static const std::vector<std::string> n = {"nose",    "neck",    "r_shoulder", "r_elbow", "r_wrist", "l_shoulder",
                                               "l_elbow", "l_wrist", "r_hip",      "r_knee",  "r_ankle", "l_hip",
                                               "l_knee",  "l_ankle", "r_eye",      "l_eye",   "r_ear",   "l_ear"};
    return n;
}
const std::vector<std::string>& body25_names() {
    static const std::vector<std::string> n = {
        "nose",  "neck",      "r_shoulder",  "r_elbow", "r_wrist",   "l_shoulder",  "l_elbow", "l_wrist", "mid_hip",
        "r_hip", "r_knee",    "r_ankle",     "l_hip",   "l_knee",    "l_ankle",     "r_eye",   "l_eye",   "r_ear",
        "l_ear", "l_big_toe", "l_small_toe", "l_heel",  "r_big_toe", "r_small_toe", "r_heel"};
    return n;
}
const std::vector<std::string>& body25b_names() {
    static const std::vector<std::string> n = {"nose",        "l_eye",      "r_eye",     "l_ear",       "r_ear",
                                               "l_shoulder",  "r_shoulder", "l_elbow",   "r_elbow",     "l_wrist",
                                               "r_wrist",     "l_hip",      "r_hip",     "l_knee",      "r_knee",
                                               "l_ankle",     "r_ankle",    "neck",      "head_top",    "l_big_toe",
                                               "l_small_toe", "l_heel",     "r_big_toe", "r_small_toe", "r_heel"};
    return n;
}
const std::vector<std::string>& coco17_names() {
    static const std::vector<std::string> n = {"nose",       "l_eye",   "r_eye",   "l_ear",   "r_ear",   "l_shoulder",
                                               "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist", "l_hip",
                                               "r_hip",      "l_knee",  "r_knee",  "l_ankle", "r_ankle"};
    return n;
}

namespace {
bool has(const std::vector<std::string>& names, const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
}
}  // namespace

std::vector<Limb> default_limbs(const std::vector<std::string>& names) {
    // The one table (m). BODY_25 joins the hips through mid_hip (limbs 1-8,
    // 8-9, 8-12) and adds the feet; BODY_25B (no mid_hip) joins the top of
    // the head to the neck (0.35 m: above an adult's neck-to-crown length).
    // clang-format off
    static const std::vector<Limb> kTable = {
        {"neck", "r_shoulder", 0.30}, {"neck", "l_shoulder", 0.30}, {"r_shoulder", "r_elbow", 0.40},
        {"r_elbow", "r_wrist", 0.35}, {"l_shoulder", "l_elbow", 0.40}, {"l_elbow", "l_wrist", 0.35},
        {"r_hip", "r_knee", 0.55},    {"r_knee", "r_ankle", 0.55},     {"l_hip", "l_knee", 0.55},
        {"l_knee", "l_ankle", 0.55},  {"neck", "nose", 0.30},          {"nose", "r_eye", 0.08},
        {"r_eye", "r_ear", 0.15},     {"nose", "l_eye", 0.08},         {"l_eye", "l_ear", 0.15},
        {"neck", "mid_hip", 0.70},    {"mid_hip", "r_hip", 0.20},      {"mid_hip", "l_hip", 0.20},
        {"l_ankle", "l_big_toe", 0.30}, {"l_big_toe", "l_small_toe", 0.10}, {"l_ankle", "l_heel", 0.15},
        {"r_ankle", "r_big_toe", 0.30}, {"r_big_toe", "r_small_toe", 0.10}, {"r_ankle", "r_heel", 0.15},
        {"neck", "head_top", 0.35}};
    // clang-format on
    std::vector<Limb> out;
    for (const Limb& l : kTable)
        if (has(names, l.a) && has(names, l.b))
            out.push_back(l);
    if (!has(names, "mid_hip")) {
        if (has(names, "neck") && has(names, "r_hip"))
            out.push_back({"neck", "r_hip", 0.70});
        if (has(names, "neck") && has(names, "l_hip"))
            out.push_back({"neck", "l_hip", 0.70});
    }
    return out;
}

std::map<std::string, std::vector<std::string>> body_groups(const std::vector<std::string>& names) {
    static const std::vector<std::pair<std::string, std::vector<std::string>>> kGroups = {
        {"head", {"nose", "neck", "r_eye", "l_eye", "r_ear", "l_ear", "head_top"}},  // the paper's "head"
        {"eyes", {"r_eye", "l_eye"}},
        {"ears", {"r_ear", "l_ear"}},
        {"shoulders", {"r_shoulder", "l_shoulder"}},
        {"elbows", {"r_elbow", "l_elbow"}},
        {"wrists", {"r_wrist", "l_wrist"}},
        {"hips", {"r_hip", "l_hip", "mid_hip"}},
        {"knees", {"r_knee", "l_knee"}},
        {"ankles", {"r_ankle", "l_ankle"}},
        {"arms", {"r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist"}},
        {"legs", {"r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle"}},
        {"feet", {"l_big_toe", "l_small_toe", "l_heel", "r_big_toe", "r_small_toe", "r_heel"}},
    };
    std::map<std::string, std::vector<std::string>> out;
    for (const auto& [g, members] : kGroups) {
        std::vector<std::string> in;
        for (const std::string& m : members)
            if (has(names, m))
                in.push_back(m);
        if (!in.empty())
            out[g] = in;
    }
    return out;
}

}  // namespace ssm::model
