// Implements: REQ-CLI-002, REQ-CLI-005, REQ-CLI-008, REQ-INP-001
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include "ssm/json/strict.hpp"

namespace ssm::pipeline {

using nlohmann::json;

bool seconds_to_ns(double s, int64_t& ns) {
    if (!std::isfinite(s) || std::fabs(s) > 9.0e9)
        return false;
    ns = static_cast<int64_t>(std::llround(s * 1e9));
    return true;
}

namespace {
const ssm::json::Limits kFrameLimits{1u << 20, 16};  // a frame line: at most 1 MiB, 16 levels

bool number(const json& j, double& v) {
    if (!j.is_number())
        return false;
    v = j.get<double>();
    return true;
}
bool only_keys(const json& o, std::initializer_list<const char*> keys, std::string& problem, const std::string& where) {
    for (auto it = o.begin(); it != o.end(); ++it) {
        bool ok = false;
        for (const char* k : keys)
            ok = ok || it.key() == k;
        if (!ok) {
            problem = where + "/" + ssm::json::escape_pointer(it.key()) + ": " + ssm::json::show(it.value()) +
                      ": unknown key";
            return false;
        }
    }
    return true;
}
// n numbers [a0, ...]: names the element that is not a number.
bool numbers(const json& a, size_t n, double* v, const std::string& where, const char* shape, std::string& problem) {
    if (!a.is_array() || a.size() != n) {
        problem = where + ": " + ssm::json::show(a) + ": must be " + shape;
        return false;
    }
    for (size_t k = 0; k < n; ++k) {
        if (!number(a[k], v[k])) {
            problem = where + "/" + std::to_string(k) + ": " + ssm::json::show(a[k]) + ": must be a number";
            return false;
        }
    }
    return true;
}
// Joint encoder values by name, rad or m (REQ-CLI-005).
bool parse_joints(const json& rj, const config::CellConfig& cc, Frame& f, std::string& problem) {
    if (rj.contains("keypoints")) {
        problem = "/robot: give either keypoints or joints, not both";
        return false;
    }
    if (!cc.chain) {
        problem = "/robot/joints: the configuration has no kinematic chain (robot.chain)";
        return false;
    }
    const json& js = rj["joints"];
    if (!js.is_object()) {
        problem = "/robot/joints: must be an object of joint values";
        return false;
    }
    std::memset(f.joints.get(), 0, sizeof(ssm_joint_input));
    f.joints->struct_size = sizeof(ssm_joint_input);
    f.joints->capture_ns = f.robot_ns;
    f.joints->n_joints = uint32_t(cc.joint_names.size());
    // A URDF chain's frames name its input joints; mimic joints are filled from their masters.
    const std::vector<std::string>& inputs = cc.urdf ? cc.urdf->input_joints : cc.joint_names;
    for (auto it = js.begin(); it != js.end(); ++it) {
        if (std::find(inputs.begin(), inputs.end(), it.key()) == inputs.end()) {
            problem =
                "/robot/joints/" + ssm::json::escape_pointer(it.key()) + ": unknown joint of chain " + cc.chain_name;
            return false;
        }
    }
    if (cc.urdf) {
        std::map<std::string, double> named;
        for (const std::string& n : inputs) {
            double v = 0;
            if (!js.contains(n) || !number(js[n], v)) {
                problem = "/robot/joints/" + n + ": missing or not a number (every joint is required)";
                return false;
            }
            named[n] = v;
        }
        const std::vector<double> q = cc.urdf->joint_values(named);
        for (size_t k = 0; k < q.size(); ++k)
            f.joints->q[k] = q[k];
        return true;
    }
    for (size_t k = 0; k < cc.joint_names.size(); ++k) {
        const std::string where = "/robot/joints/" + cc.joint_names[k];
        double v = 0;
        if (!js.contains(cc.joint_names[k])) {
            problem = where + ": missing (every joint is required)";
            return false;
        }
        if (!number(js[cc.joint_names[k]], v)) {
            problem = where + ": must be a number";
            return false;
        }
        f.joints->q[k] = v;
    }
    return true;
}

// Every configured robot keypoint, [x, y, z] in the robot frame.
bool parse_robot_keypoints(const json& rj, const config::CellConfig& cc, Frame& f, std::string& problem) {
    if (!rj.contains("keypoints") || !rj["keypoints"].is_object()) {
        problem = "/robot/keypoints: missing or not an object";
        return false;
    }
    for (auto it = rj["keypoints"].begin(); it != rj["keypoints"].end(); ++it) {
        if (cc.robot_index(it.key()) < 0) {
            problem = "/robot/keypoints/" + ssm::json::escape_pointer(it.key()) + ": unknown robot keypoint";
            return false;
        }
    }
    for (size_t k = 0; k < cc.robot.size(); ++k) {
        const std::string where = "/robot/keypoints/" + cc.robot[k];
        if (!rj["keypoints"].contains(cc.robot[k])) {
            problem = where + ": missing (every robot keypoint is required)";
            return false;
        }
        const json& p = rj["keypoints"][cc.robot[k]];
        double v[3];
        if (!numbers(p, 3, v, where, "[x, y, z] (m)", problem))
            return false;
        f.robot->kp[k] = ssm_vec3{v[0], v[1], v[2]};
    }
    return true;
}

// Implements: REQ-CFG-018. Optional velocities of every robot keypoint at
// full commanded speed, [vx, vy, vz] m/s in the robot frame (REQ-KER-073):
// with them the kernel may use the robot's speed toward each person.
bool parse_robot_velocities(const json& rj, const config::CellConfig& cc, Frame& f, std::string& problem) {
    if (!rj.contains("velocities"))
        return true;
    if (rj.contains("joints")) {
        problem = "/robot/velocities: only with keypoints (the kernel does not differentiate its FK)";
        return false;
    }
    const json& vj = rj["velocities"];
    if (!vj.is_object()) {
        problem = "/robot/velocities: must be an object of [vx, vy, vz] (m/s) by robot keypoint";
        return false;
    }
    for (auto it = vj.begin(); it != vj.end(); ++it) {
        if (cc.robot_index(it.key()) < 0) {
            problem = "/robot/velocities/" + ssm::json::escape_pointer(it.key()) + ": unknown robot keypoint";
            return false;
        }
    }
    for (size_t k = 0; k < cc.robot.size(); ++k) {
        const std::string where = "/robot/velocities/" + cc.robot[k];
        if (!vj.contains(cc.robot[k])) {
            problem = where + ": missing (every robot keypoint's velocity is required)";
            return false;
        }
        double v[3];
        if (!numbers(vj[cc.robot[k]], 3, v, where, "[vx, vy, vz] (m/s)", problem))
            return false;
        f.robot->v[k] = ssm_vec3{v[0], v[1], v[2]};
    }
    f.robot->has_velocity = 1u;
    return true;
}

// The robot: its capture time, then joint values or keypoints.
bool parse_robot(const json& j, const config::CellConfig& cc, Frame& f, double tv, double& rt, std::string& problem) {
    if (!j.contains("robot") || !j["robot"].is_object()) {
        problem = "/robot: missing or not an object";
        return false;
    }
    const json& rj = j["robot"];
    if (!only_keys(rj, {"t", "keypoints", "joints", "velocities"}, problem, "/robot"))
        return false;
    rt = tv;
    if (rj.contains("t") && !number(rj["t"], rt)) {
        problem = "/robot/t: not a number";
        return false;
    }
    if (!seconds_to_ns(rt, f.robot_ns)) {
        problem = "/robot/t: time out of range";
        return false;
    }
    f.robot->capture_ns = f.robot_ns;
    f.use_joints = rj.contains("joints");
    f.robot->n_keypoints = uint32_t(cc.robot.size());
    if (!parse_robot_velocities(rj, cc, f, problem))
        return false;
    return f.use_joints ? parse_joints(rj, cc, f, problem) : parse_robot_keypoints(rj, cc, f, problem);
}

// Persons: keypoints by name, [x, y, z, confidence]; absent = missing.
bool parse_persons(const json& j, const config::CellConfig& cc, Frame& f, std::string& problem) {
    if (!j.contains("persons") || !j["persons"].is_array()) {
        problem = "/persons: missing or not a list";
        return false;
    }
    const json& ps = j["persons"];
    if (ps.size() > SSM_MAX_PERSONS) {
        problem = "/persons: " + std::to_string(ps.size()) + " persons, at most " + std::to_string(SSM_MAX_PERSONS);
        return false;
    }
    f.human->n_persons = uint32_t(ps.size());
    for (size_t p = 0; p < ps.size(); ++p) {
        const std::string where = "/persons/" + std::to_string(p);
        if (!ps[p].is_object() || !ps[p].contains("keypoints") || !ps[p]["keypoints"].is_object()) {
            problem = where + "/keypoints: missing or not an object";
            return false;
        }
        if (!only_keys(ps[p], {"keypoints", "id"}, problem, where))
            return false;
        // Implements: REQ-CFG-015. The tracker's person id: an integer in [0, 2^32 - 1], 0 = untracked.
        if (ps[p].contains("id")) {
            const json& id = ps[p]["id"];
            if (!id.is_number_unsigned() || id.get<uint64_t>() > 0xFFFFFFFFull) {
                problem = where + "/id: " + ssm::json::show(id) + ": must be an integer in [0, 4294967295]";
                return false;
            }
            f.human->persons[p].id = uint32_t(id.get<uint64_t>());
        }
        for (auto it = ps[p]["keypoints"].begin(); it != ps[p]["keypoints"].end(); ++it) {
            const int i = cc.human_index(it.key());
            if (i < 0) {
                problem = where + "/keypoints/" + ssm::json::escape_pointer(it.key()) + ": unknown human keypoint";
                return false;
            }
            double v[4];
            if (!numbers(it.value(), 4, v, where + "/keypoints/" + ssm::json::escape_pointer(it.key()),
                         "[x, y, z, confidence]", problem))
                return false;
            ssm_human_keypoint& k = f.human->persons[p].kp[i];
            k.p = ssm_vec3{v[0], v[1], v[2]};
            k.confidence = v[3];
            k.valid = 1;
        }
    }
    return true;
}
}  // namespace

bool parse_frame(const std::string& line, const config::CellConfig& cc, Frame& f, std::string& problem,
                 std::optional<double>& t) {
    json j;
    try {
        // The strict reader: a duplicate key anywhere (a second keypoint, a
        // second "persons") is a bad frame, never last-wins (REQ-INP-001).
        j = ssm::json::parse(line, "frame", kFrameLimits);
    } catch (const ssm::json::InputError& e) {
        problem = e.pointer() + ": " + e.value() + ": " + e.reason();
        return false;
    }
    if (!j.is_object()) {
        problem = "a frame must be a JSON object";
        return false;
    }
    double tv = 0;
    if (!j.contains("t") || !number(j["t"], tv)) {
        problem = "/t: missing or not a number";
        return false;
    }
    t = tv;
    if (!only_keys(j, {"t", "now", "persons", "robot", "frame"}, problem, ""))
        return false;
    f.t = tv;
    if (!seconds_to_ns(tv, f.human_ns)) {
        problem = "/t: time out of range";
        return false;
    }
    std::memset(f.human.get(), 0, sizeof(ssm_human_input));
    std::memset(f.robot.get(), 0, sizeof(ssm_robot_input));
    f.human->struct_size = sizeof(ssm_human_input);
    f.robot->struct_size = sizeof(ssm_robot_input);
    f.human->capture_ns = f.human_ns;
    double rt = tv;
    if (!parse_robot(j, cc, f, tv, rt, problem) || !parse_persons(j, cc, f, problem))
        return false;
    double now = std::max(tv, rt);
    if (j.contains("now") && !number(j["now"], now)) {
        problem = "/now: not a number";
        return false;
    }
    if (!seconds_to_ns(now, f.now_ns)) {
        problem = "/now: time out of range";
        return false;
    }
    return true;
}

namespace {
LineResult fresh_result(const std::string& problem = "") {
    LineResult r;
    std::memset(&r.decision, 0, sizeof r.decision);
    r.decision.struct_size = sizeof r.decision;
    r.problem = problem;
    return r;
}
// The kernel step on the frame's data (joint values through the kernel's FK, or keypoints).
void step_frame(ssm_monitor& mon, Frame& f, ssm_decision& d) {
    const ssm_status st = f.use_joints ? ssm_monitor_step_joints(&mon, f.human.get(), f.joints.get(), f.now_ns, &d)
                                       : ssm_monitor_step(&mon, f.human.get(), f.robot.get(), f.now_ns, &d);
    if (st != SSM_OK)
        throw std::runtime_error(std::string("kernel step failed: ") + ssm_status_name(st));
}
}  // namespace

LineResult step_line(ssm_monitor& mon, const config::CellConfig& cc, const std::string& line, Frame& f,
                     int64_t& last_now_ns) {
    if (line.find_first_not_of(" \t\r") == std::string::npos)
        return step_bad(mon, cc, "blank line: no frame", f, last_now_ns);
    LineResult r = fresh_result();
    if (!parse_frame(line, cc, f, r.problem, r.t)) {
        const std::optional<double> t = r.t;
        r = step_bad(mon, cc, r.problem, f, last_now_ns);
        r.t = t;
        return r;
    }
    step_frame(mon, f, r.decision);
    last_now_ns = std::max(last_now_ns, f.now_ns);
    return r;
}

LineResult step_bad(ssm_monitor& mon, const config::CellConfig& cc, const std::string& problem, Frame& f,
                    int64_t& last_now_ns) {
    LineResult r = fresh_result(problem);
    std::memset(f.human.get(), 0, sizeof(ssm_human_input));
    std::memset(f.robot.get(), 0, sizeof(ssm_robot_input));
    f.human->struct_size = sizeof(ssm_human_input);
    f.robot->struct_size = sizeof(ssm_robot_input);
    f.human->n_persons = SSM_MAX_PERSONS + 1;
    f.human->capture_ns = f.robot->capture_ns = last_now_ns;
    f.robot->n_keypoints = uint32_t(cc.robot.size());
    f.use_joints = false;
    f.now_ns = last_now_ns;
    step_frame(mon, f, r.decision);
    return r;
}

LineResult step_stale(ssm_monitor& mon, const config::CellConfig& cc, const std::string& problem, Frame& f,
                      bool last_ok, int64_t line_now_ns, int64_t elapsed_ns, int64_t& last_now_ns) {
    if (!last_ok)
        return step_bad(mon, cc, problem, f, last_now_ns);
    LineResult r = fresh_result(problem);
    // Past both maximum ages: the kernel finds the data stale (age > max).
    const double max_age_s = std::max(cc.kernel->max_human_age_s, cc.kernel->max_robot_age_s);
    const int64_t past = int64_t(max_age_s * 1e9) + 1;
    // The kernel time of the last line plus the wall time since (never backwards).
    last_now_ns = std::max(last_now_ns, line_now_ns + std::max(elapsed_ns, past));
    f.now_ns = last_now_ns;
    step_frame(mon, f, r.decision);
    return r;
}

std::string decision_line(const ssm_decision& d, const config::CellConfig& cc, std::optional<double> t,
                          const std::string& problem, std::optional<long> frame_index, bool frame_fault) {
    json o = json::object();
    if (frame_index)
        o["frame"] = *frame_index;
    o["t"] = t ? json(*t) : json(nullptr);
    o["mode"] = ssm_mode_name(d.mode);
    o["speed"] = d.speed_fraction;
    if (d.has_pair) {
        json pair = {{"person", d.pair.person}, {"human", cc.human.at(d.pair.human)}};
        pair["robot"] = d.pair.robot == SSM_NO_INDEX ? json(nullptr) : json(cc.robot.at(d.pair.robot));
        o["pair"] = pair;
        if (d.pair.robot != SSM_NO_INDEX) {
            o["distance"] = d.distance_m;
            o["threshold"] = d.threshold_m;
            o["margin"] = d.margin_m;
        }
    } else {
        o["pair"] = nullptr;
    }
    json faults = json::array();
    for (uint32_t b = 0; b < SSM_FAULT_COUNT; ++b)
        if (d.faults & (1u << b))
            faults.push_back(ssm_fault_name(1u << b));
    if (!problem.empty() && frame_fault)
        faults.push_back("FRAME");
    o["faults"] = faults;
    json flags = json::array();
    for (uint32_t b = 0; b < SSM_FLAG_COUNT; ++b)
        if (d.flags & (1u << b))
            flags.push_back(ssm_flag_name(1u << b));
    o["flags"] = flags;
    if (!problem.empty())
        o["problem"] = problem;
    o["config_hash"] = cc.hash;
    // A problem text may quote raw input bytes (cut UTF-8): replace, never throw.
    return o.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace ssm::pipeline
