// Implements: REQ-PER-005, REQ-PER-006
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/session.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace ssm::perception {
namespace fs = std::filesystem;

Session load_session(const std::string& dir) {
    const std::string path = (fs::path(dir) / "session.json").string();
    std::ifstream in(path);
    if (!in) throw CameraError(path + ": cannot open file (a session is a folder with session.json)");
    nlohmann::json j;
    try {
        in >> j;
    } catch (const std::exception& e) {
        throw CameraError(path + ": not valid JSON: " + e.what());
    }
    auto str = [&](const nlohmann::json& o, const char* k, const std::string& where) {
        if (!o.contains(k) || !o[k].is_string()) throw CameraError(path + ": " + where + "/" + k + ": missing or not a string");
        return o[k].get<std::string>();
    };
    auto rel = [&](const std::string& p) { return (fs::path(dir) / p).string(); };
    if (str(j, "format", "") != "ssm-session/1") throw CameraError(path + ": /format: must be \"ssm-session/1\"");
    Session s;
    s.dir = dir;
    try {
        s.model = pose_model_from_name(str(j, "pose_model", ""));
    } catch (const PoseError& e) {
        throw CameraError(path + ": /pose_model: " + e.what());
    }
    if (s.model == PoseModel::Coco17) throw CameraError(path + ": /pose_model: COCO17 files hold many images; convert to frames first");
    s.intrinsics = load_intrinsics(rel(str(j, "intrinsics", "")));
    if (j.contains("depth_scale")) {
        if (!j["depth_scale"].is_number() || !(j["depth_scale"].get<double>() > 0))
            throw CameraError(path + ": /depth_scale: must be a number > 0");
        s.intrinsics.depth_scale = j["depth_scale"].get<double>();
    }
    s.calibration = load_calibration(rel(str(j, "calibration", "")));
    if (j.contains("lift")) {
        const auto& l = j["lift"];
        auto num = [&](const char* k, double def) {
            if (!l.contains(k)) return def;
            if (!l[k].is_number()) throw CameraError(path + ": /lift/" + k + ": not a number");
            return l[k].get<double>();
        };
        s.lift.window = int(num("window", s.lift.window));
        s.lift.min_valid = int(num("min_valid", s.lift.min_valid));
        s.lift.min_depth_m = num("min_depth", s.lift.min_depth_m);
        s.lift.max_depth_m = num("max_depth", s.lift.max_depth_m);
        s.lift.max_spread_m = num("max_spread", s.lift.max_spread_m);
        s.lift.skeleton_slack_m = num("skeleton_slack", s.lift.skeleton_slack_m);
        s.lift.skeleton_min_confidence = num("skeleton_min_confidence", s.lift.skeleton_min_confidence);
        if (s.lift.window < 0 || s.lift.window > 32 || s.lift.min_valid < 1 || !(s.lift.min_depth_m < s.lift.max_depth_m))
            throw CameraError(path + ": /lift: window in [0, 32], min_valid >= 1, min_depth < max_depth");
    }
    if (j.contains("joints")) s.joints = rel(str(j, "joints", ""));
    if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
        throw CameraError(path + ": /frames: missing or empty");
    for (size_t k = 0; k < j["frames"].size(); ++k) {
        const auto& f = j["frames"][k];
        const std::string where = "/frames/" + std::to_string(k);
        if (!f.is_object() || !f.contains("t") || !f["t"].is_number()) throw CameraError(path + ": " + where + "/t: missing or not a number");
        SessionFrame sf{f["t"].get<double>(), rel(str(f, "keypoints", where)), rel(str(f, "depth", where)), ""};
        if (f.contains("color")) sf.color = rel(str(f, "color", where));
        if (!s.frames.empty() && sf.t < s.frames.back().t) throw CameraError(path + ": " + where + "/t: time goes backwards");
        s.frames.push_back(sf);
    }
    return s;
}

std::vector<SkeletonLimb> skeleton_limbs(PoseModel model) {
    // The bounds of the cell configuration's default limbs (adapters/config keypoint_sets.cpp).
    static const struct {
        const char *a, *b;
        double m;
    } kLimbs[] = {{"neck", "r_shoulder", 0.30}, {"neck", "l_shoulder", 0.30}, {"r_shoulder", "r_elbow", 0.40},
                  {"r_elbow", "r_wrist", 0.35},  {"l_shoulder", "l_elbow", 0.40}, {"l_elbow", "l_wrist", 0.35},
                  {"r_hip", "r_knee", 0.55},     {"r_knee", "r_ankle", 0.55},     {"l_hip", "l_knee", 0.55},
                  {"l_knee", "l_ankle", 0.55},   {"neck", "nose", 0.30},          {"nose", "r_eye", 0.08},
                  {"r_eye", "r_ear", 0.15},      {"nose", "l_eye", 0.08},         {"l_eye", "l_ear", 0.15},
                  {"neck", "mid_hip", 0.70},     {"mid_hip", "r_hip", 0.20},      {"mid_hip", "l_hip", 0.20},
                  {"l_ankle", "l_big_toe", 0.30}, {"l_big_toe", "l_small_toe", 0.10}, {"l_ankle", "l_heel", 0.15},
                  {"r_ankle", "r_big_toe", 0.30}, {"r_big_toe", "r_small_toe", 0.10}, {"r_ankle", "r_heel", 0.15}};
    const auto& names = pose_model_names(model);
    auto idx = [&](const char* n) {
        for (size_t i = 0; i < names.size(); ++i)
            if (names[i] == n) return i;
        return names.size();
    };
    std::vector<SkeletonLimb> out;
    for (const auto& l : kLimbs) {
        const size_t a = idx(l.a), b = idx(l.b);
        if (a < names.size() && b < names.size()) out.push_back({a, b, l.m});
    }
    const bool has_mid_hip = idx("mid_hip") < names.size();
    if (!has_mid_hip) {
        const size_t n = idx("neck"), r = idx("r_hip"), l = idx("l_hip");
        if (n < names.size() && r < names.size()) out.push_back({n, r, 0.70});
        if (n < names.size() && l < names.size()) out.push_back({n, l, 0.70});
    }
    return out;
}

namespace {
// Keeps the largest set of keypoints connected by agreeing limbs.
void skeleton_check(Person3D& p, const std::vector<SkeletonLimb>& limbs, double slack, double min_conf) {
    const size_t n = p.kp.size();
    std::vector<size_t> comp(n);
    for (size_t i = 0; i < n; ++i) comp[i] = i;
    auto root = [&](size_t i) {
        while (comp[i] != i) i = comp[i] = comp[comp[i]];
        return i;
    };
    for (const SkeletonLimb& l : limbs) {
        if (l.a >= n || l.b >= n || !p.kp[l.a].present || !p.kp[l.b].present) continue;
        if ((p.kp[l.a].p - p.kp[l.b].p).norm() <= l.max_m + slack) comp[root(l.a)] = root(l.b);
    }
    std::vector<size_t> size(n, 0);
    for (size_t i = 0; i < n; ++i)
        if (p.kp[i].present && p.kp[i].confidence >= min_conf) ++size[root(i)];
    size_t best = n;
    for (size_t i = 0; i < n; ++i)
        if (p.kp[i].present && (best == n || size[root(i)] > size[best])) best = root(i);
    // Another set is dropped when a limb joins it to the kept set and disagrees
    // (merely disconnected sets, e.g. behind a missing keypoint, stay).
    std::vector<char> drop(n, 0);
    for (const SkeletonLimb& l : limbs) {
        if (l.a >= n || l.b >= n || !p.kp[l.a].present || !p.kp[l.b].present) continue;
        const size_t ra = root(l.a), rb = root(l.b);
        if (ra == best && rb != best) drop[rb] = 1;
        if (rb == best && ra != best) drop[ra] = 1;
    }
    for (size_t i = 0; i < n; ++i)
        if (p.kp[i].present && drop[root(i)]) p.kp[i].present = false;
}
}  // namespace

std::vector<Person3D> lift_frame(const Session& s, const Frame2D& f2d, const DepthImage& depth) {
    if (depth.width != s.intrinsics.width || depth.height != s.intrinsics.height)
        throw CameraError(f2d.file + ": depth image " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                          " does not match the intrinsics " + std::to_string(s.intrinsics.width) + "x" +
                          std::to_string(s.intrinsics.height) + " (depth must be aligned to colour)");
    std::vector<Person3D> out;
    const std::vector<SkeletonLimb> limbs = skeleton_limbs(s.model);
    for (const Person2D& p : f2d.people) {
        Person3D q;
        for (const Keypoint2D& k : p.kp) {
            Keypoint3D r;
            if (k.present) {
                const auto z = keypoint_depth(depth, s.intrinsics.depth_scale, k.x, k.y, s.lift);
                if (z) {
                    const auto pc = deproject(s.intrinsics, k.x, k.y, *z);
                    if (pc) {
                        r.p = s.calibration.apply(*pc);
                        r.confidence = k.confidence;
                        r.present = true;  // else missing: the kernel bounds it
                    }
                }
            }
            q.kp.push_back(r);
        }
        if (s.lift.skeleton_slack_m >= 0) skeleton_check(q, limbs, s.lift.skeleton_slack_m, s.lift.skeleton_min_confidence);
        out.push_back(q);
    }
    return out;
}

}  // namespace ssm::perception
