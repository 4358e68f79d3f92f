// Implements: REQ-PER-005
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

std::vector<Person3D> lift_frame(const Session& s, const Frame2D& f2d, const DepthImage& depth) {
    if (depth.width != s.intrinsics.width || depth.height != s.intrinsics.height)
        throw CameraError(f2d.file + ": depth image " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                          " does not match the intrinsics " + std::to_string(s.intrinsics.width) + "x" +
                          std::to_string(s.intrinsics.height) + " (depth must be aligned to colour)");
    std::vector<Person3D> out;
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
        out.push_back(q);
    }
    return out;
}

}  // namespace ssm::perception
