// Implements: REQ-SIM-001, REQ-SIM-002, REQ-SIM-006, REQ-SIM-008, REQ-SIM-009, REQ-SIM-010
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/scene.hpp"
#include "ssm/sim/splitmix.hpp"

#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "ssm/perception/png.hpp"
#include "ssm/robots/joint_log.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/robots/sim_nao.hpp"

namespace ssm::sim {
namespace fs = std::filesystem;
using V = Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Portable deterministic random numbers (ssm/sim/splitmix.hpp).
using Rng = SplitMix64;

double smooth(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
}

HumanPose blend(const HumanPose& a, const HumanPose& b, double w) {
    HumanPose p = b;
    auto mix = [w](double x, double y) { return x + (y - x) * w; };
    p.x = mix(a.x, b.x);
    p.y = mix(a.y, b.y);
    p.yaw = mix(a.yaw, b.yaw);
    p.lean = mix(a.lean, b.lean);
    p.crouch = mix(a.crouch, b.crouch);
    p.reach_r = mix(a.reach_r, b.reach_r);
    p.reach_l = mix(a.reach_l, b.reach_l);
    // A reach target belongs to the keyframe whose arm is the more extended.
    p.target_r = b.reach_r >= a.reach_r ? b.target_r : a.target_r;
    p.target_l = b.reach_l >= a.reach_l ? b.target_l : a.target_l;
    return p;
}

// The arm's end effector in the middle of its swing (the paper's Nao moves
// its hand back and forth in front of the chest).
const V kHand(0.19, 0.084, 0.094);

Keyframe key(double t, double x, double y, double lean = 0, double crouch = 0, double rr = 0, V tr = V::Zero(),
             double rl = 0, V tl = V::Zero()) {
    Keyframe k;
    k.t = t;
    k.pose.x = x;
    k.pose.y = y;
    k.pose.lean = lean;
    k.pose.crouch = crouch;
    k.pose.reach_r = rr;
    k.pose.target_r = tr;
    k.pose.reach_l = rl;
    k.pose.target_l = tl;
    return k;
}

// REQ-SIM-011: an industrial arm on a 0.8 m bench, its base at z = 0.
void workbench(Script& s) {
    s.description =
        "walks up to the workbench in front of the arm (1.5 m from its base), reaches the right hand "
        "into the shared workspace to 1.05 m from the base for 3 s, steps back and walks away";
    s.floor_z = -0.8;
    const V tgt(1.05, -0.15, 0.20);
    s.keys = {key(0, 3.6, -0.10),
              key(5, 1.5, -0.10),
              key(7, 1.5, -0.10),
              key(9, 1.5, -0.10, 0.25, 0, 1, tgt),
              key(12, 1.5, -0.10, 0.25, 0, 1, tgt),
              key(14, 1.5, -0.10),
              key(15, 1.5, -0.10),
              key(20, 3.6, -0.10),
              key(22, 3.6, -0.10)};
    s.duration = 22;
}
}  // namespace

Script builtin_script(const std::string& name) {
    Script s;
    s.name = name;
    if (name == "wrist") {
        s.description =
            "walks in, reaches the right wrist to ~0.15 m of the Nao's hand, holds, retracts, walks away; "
            "a pillar passes between camera and person during the retreat";
        const V tgt = kHand + V(0.14, 0.0, 0.03);
        s.keys = {key(0, 2.3, -0.10),
                  key(5, 0.80, -0.10),
                  key(6, 0.80, -0.10),
                  key(9, 0.80, -0.10, 0.30, 0, 1, tgt),
                  key(11, 0.80, -0.10, 0.30, 0, 1, tgt),
                  key(13, 0.80, -0.10),
                  key(18, 2.3, -0.10),
                  key(20, 2.3, -0.10)};
        Occluder o;
        o.t0 = 14.0;
        o.t1 = 17.0;
        o.from = Capsule{V(-0.6, -0.9, -0.95), V(-0.6, -0.9, 0.7), 0.15};
        o.to = Capsule{V(0.6, -0.9, -0.95), V(0.6, -0.9, 0.7), 0.15};
        s.occluders = {o};
        s.duration = 20;
    } else if (name == "head") {
        s.description =
            "walks in, reaches the right wrist to ~0.3 m of the Nao's hand and back, then leans the head "
            "in to ~0.25 m, straightens up and walks away";
        const V tgt = kHand + V(0.36, 0.0, 0.04);
        s.keys = {key(0, 2.3, -0.10),
                  key(5, 0.85, -0.10),
                  key(6, 0.85, -0.10),
                  key(8, 0.85, -0.10, 0, 0, 1, tgt),
                  key(10, 0.85, -0.10, 0, 0, 1, tgt),
                  key(12, 0.85, -0.10),
                  key(13, 0.85, -0.10),
                  key(16, 0.85, -0.10, 0.80, 0.15),
                  key(18, 0.85, -0.10, 0.80, 0.15),
                  key(20, 0.85, -0.10),
                  key(25, 2.3, -0.10),
                  key(26, 2.3, -0.10)};
        s.duration = 26;
    } else if (name == "workbench") {
        workbench(s);
    } else if (name.rfind("random:", 0) == 0) {
        const std::string n = name.substr(7);
        char* end = nullptr;
        errno = 0;
        const unsigned long long seed = std::strtoull(n.c_str(), &end, 10);
        // Digits only: strtoull also takes white space, a sign ("-1" wraps) and overflows to its maximum.
        if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos || *end != '\0' || errno != 0)
            throw std::invalid_argument("script '" + ssm::json::show_text(name) + "': SEED must be a number");
        return random_script(seed);
    } else {
        throw std::invalid_argument("unknown script '" + ssm::json::show_text(name) +
                                    "' (wrist, head, workbench, random:SEED)");
    }
    for (Keyframe& k : s.keys)
        k.pose.yaw = kPi;
    return s;
}

Script random_script(uint64_t seed) {
    Rng r(seed * 0x2545F4914F6CDD1Dull + 7);
    Script s;
    s.name = "random:" + std::to_string(seed);
    s.description = "random approach";
    const double y = r.uniform(-0.35, 0.25), yaw = kPi + r.uniform(-0.3, 0.3);
    const double x0 = r.uniform(1.8, 2.4), x1 = r.uniform(0.55, 1.0);
    const double walk = (x0 - x1) / r.uniform(0.3, 1.0);  // smoothstep: peak speed 1.5x the mean
    double t = 0;
    auto push = [&](Keyframe k) {
        k.t = t;
        k.pose.yaw = yaw;
        s.keys.push_back(k);
    };
    push(key(0, x0, y));
    t += walk;
    push(key(0, x1, y));
    const int action = int(r.uniform() * 4);  // 0 right wrist, 1 left wrist, 2 head, 3 both wrists
    const V tgt = kHand + V(r.uniform(0.0, 0.35), r.uniform(-0.15, 0.15), r.uniform(-0.05, 0.15));
    const V tgt2 = kHand + V(r.uniform(0.0, 0.35), r.uniform(-0.15, 0.15), r.uniform(-0.05, 0.15));
    const double lean = action == 2 ? r.uniform(0.3, 1.0) : r.uniform(0.0, 0.35);
    const double crouch = action == 2 ? r.uniform(0.0, 0.2) : 0.0;
    Keyframe act = key(0, x1, y, lean, crouch, action == 0 || action == 3 ? 1 : 0, tgt,
                       action == 1 || action == 3 ? 1 : 0, action == 3 ? tgt2 : tgt);
    t += r.uniform(0.3, 1.0);
    push(key(0, x1, y));
    t += r.uniform(0.5, 2.0);
    push(act);
    t += r.uniform(0.5, 2.0);
    push(act);
    t += r.uniform(0.5, 2.0);
    push(key(0, x1, y));
    t += r.uniform(1.5, 3.0);
    push(key(0, x0, y));
    s.duration = t;
    if (r.uniform() < 0.3) {
        Occluder o;
        o.t0 = r.uniform(0, t * 0.8);
        o.t1 = o.t0 + r.uniform(1.0, 3.0);
        const double oy = r.uniform(-1.0, -0.8);
        o.from = Capsule{V(-0.6, oy, -0.95), V(-0.6, oy, 0.7), 0.15};
        o.to = Capsule{V(0.6, oy, -0.95), V(0.6, oy, 0.7), 0.15};
        s.occluders = {o};
    }
    return s;
}

HumanPose pose_at(const Script& s, double t) {
    if (s.keys.empty())
        throw std::invalid_argument("script '" + s.name + "' has no keyframes");
    if (t <= s.keys.front().t)
        return s.keys.front().pose;
    for (size_t k = 1; k < s.keys.size(); ++k) {
        const Keyframe &a = s.keys[k - 1], &b = s.keys[k];
        if (t <= b.t)
            return blend(a.pose, b.pose, smooth((t - a.t) / std::max(b.t - a.t, 1e-9)));
    }
    return s.keys.back().pose;
}

std::vector<Capsule> occluders_at(const Script& s, double t) {
    std::vector<Capsule> out;
    for (const Occluder& o : s.occluders) {
        if (t < o.t0 || t > o.t1)
            continue;
        const double w = (t - o.t0) / std::max(o.t1 - o.t0, 1e-9);
        out.push_back(Capsule{o.from.a + w * (o.to.a - o.from.a), o.from.b + w * (o.to.b - o.from.b), o.from.r});
    }
    return out;
}

perception::CameraToRobot looking_at(const V& eye, const V& at) {
    perception::CameraToRobot pose;
    const V z = (at - eye).normalized();
    const V x = z.cross(V::UnitZ()).normalized();
    const V y = z.cross(x);
    pose.R.col(0) = x;
    pose.R.col(1) = y;
    pose.R.col(2) = z;
    pose.t = eye;
    return pose;
}

Camera default_camera(int width, int height) {
    Camera c;
    c.in.width = width;
    c.in.height = height;
    const double f = width / (2.0 * std::tan(69.0 / 2.0 * kPi / 180.0));
    c.in.fx = c.in.fy = f;
    c.in.ppx = (width - 1) / 2.0;
    c.in.ppy = (height - 1) / 2.0;
    c.in.model = perception::Distortion::InverseBrownConrady;  // RealSense colour streams, all coefficients 0
    c.in.depth_scale = 0.001;
    c.pose = looking_at(V(-1.0, -1.3, 0.7), V(1.2, 0.0, -0.25));
    return c;
}

Camera sr300_camera() {
    Camera c;
    c.profile = "sr300";
    c.in.width = 640;
    c.in.height = 480;
    // The SR300 depth stream's 640 x 480 intrinsics (spec/simulation.md; the
    // colour image is aligned to them, as the paper's "colour aligned to depth").
    c.in.fx = c.in.fy = 475.900726318359375;
    c.in.ppx = 310.743988037109375;
    c.in.ppy = 245.1811676025390625;
    c.in.model = perception::Distortion::InverseBrownConrady;
    c.in.coeffs = {0.14655706286430358887, 0.078352205455303192139, 0.0026113723870366811752, 0.0029218809213489294052,
                   0.066788062453269958496};
    c.in.depth_scale = 0.000125;
    c.min_range_m = 0.2;
    c.max_range_m = 1.5;
    c.pose = looking_at(V(-0.3, 0.3, 0.4), V(1.0, -0.1, 0.3));
    return c;
}

Camera camera_for(const SimParams& p) {
    if (p.camera == "d435")
        return default_camera(p.width, p.height);
    if (p.camera == "sr300") {
        if (p.width != 640 || p.height != 480)
            throw std::invalid_argument("the sr300 camera is 640 x 480 (its calibration), not " +
                                        std::to_string(p.width) + " x " + std::to_string(p.height));
        return sr300_camera();
    }
    throw std::invalid_argument("unknown camera '" + p.camera + "' (d435, sr300)");
}

ErrorModels realistic_errors() {
    ErrorModels e;
    e.swap = 0.02;
    e.ghost = 0.03;
    e.jitter_px = 2.0;
    e.jitter_s = 0.4;
    e.edge = 0.5;
    e.shadow_px = 4;
    e.dark_holes = 0.3;
    e.visibility_at_reported = true;
    return e;
}

namespace {
struct ErrorField {
    const char* name;
    double lo, hi;
    bool whole;
    const char* what;
};
// The value of one NAME=VALUE item, checked against its field's range.
double error_value(const ErrorField& f, const std::string& value) {
    const double x = ssm::json::decimal(value).value_or(std::numeric_limits<double>::quiet_NaN());  // REQ-INP-005
    if (!(x >= f.lo && x <= f.hi) || (f.whole && x != std::floor(x))) {
        char range[96];
        std::snprintf(range, sizeof range, "must be %s in [%g, %g]", f.what, f.lo, f.hi);
        throw std::invalid_argument(std::string(f.name) + "='" + ssm::json::show_text(value) + "': " + range);
    }
    return x;
}
}  // namespace

ErrorModels parse_errors(const std::string& text) {
    if (text == "realistic")
        return realistic_errors();
    ErrorModels e;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t end = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, end - start);
        start = end + 1;
        if (item == "reported-visibility") {
            e.visibility_at_reported = true;
            continue;
        }
        const size_t eq = item.find('=');
        const std::string name = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
        static const ErrorField fields[] = {{"swap", 0, 1, false, "a probability per frame"},
                                            {"ghost", 0, 1, false, "a probability per frame"},
                                            {"jitter", 0, 50, false, "pixels"},
                                            {"jitter-s", 0.05, 10, false, "seconds"},
                                            {"edge", 0, 1, false, "a probability per edge pixel"},
                                            {"shadow", 0, 20, true, "whole pixels"},
                                            {"dark", 0, 1, false, "a probability per dark pixel"},
                                            {"robot-person", 0, 1, false, "a probability per frame"}};
        const ErrorField* f = nullptr;
        for (const ErrorField& c : fields)
            if (name == c.name)
                f = &c;
        if (!f)
            throw std::invalid_argument("'" + ssm::json::show_text(item) +
                                        "': unknown error model (realistic, or swap=, ghost=, jitter=, jitter-s=, "
                                        "edge=, shadow=, dark=, robot-person=, reported-visibility, comma-separated)");
        const double x = error_value(*f, value);
        const std::string n = f->name;
        if (n == "shadow")
            e.shadow_px = int(x);
        else
            (n == "swap"       ? e.swap
             : n == "ghost"    ? e.ghost
             : n == "jitter"   ? e.jitter_px
             : n == "jitter-s" ? e.jitter_s
             : n == "edge"     ? e.edge
             : n == "dark"     ? e.dark_holes
                               : e.robot_person) = x;
    }
    return e;
}

size_t frame_count(const Script& s, const SimParams& p) {
    if (!(p.fps > 0 && p.fps <= 120))
        throw std::invalid_argument("fps must be in (0, 120]");
    return size_t(std::floor(s.duration * p.fps + 1e-9)) + 1;
}

std::vector<Eigen::Vector3d> nao_left_arm_keypoints(const std::vector<double>& q) {
    static const robots::BuiltinChain chain = robots::builtin_chain("nao_left_arm");
    return robots::forward_eigen(chain.chain, q);
}

const SimRobot& robot_of(const SimParams& p) { return p.robot ? *p.robot : *nao_robot(); }

std::vector<std::vector<double>> open_loop_joints(const Script& s, const SimParams& p) {
    robots::SimulatedArm nao(robots::SimNaoParams{}, robot_of(p).motion);
    nao.command(0.0, 1.0);
    std::vector<std::vector<double>> q;
    const size_t n = frame_count(s, p);
    for (size_t k = 0; k < n; ++k)
        q.push_back(nao.sense(double(k) / p.fps));
    return q;
}

namespace {
cv::Vec3d part_colour(const std::string& name) {
    if (name == "head" || name == "neck" || name.find("hand") != std::string::npos)
        return {120, 150, 215};  // skin
    if (name.find("thigh") != std::string::npos || name.find("shank") != std::string::npos || name == "pelvis")
        return {90, 60, 50};  // trousers
    if (name.find("foot") != std::string::npos)
        return {40, 40, 40};
    return {170, 110, 50};  // shirt
}
}  // namespace

namespace {
uint64_t mix64(uint64_t z) { return splitmix_mix(z); }
// Per-pixel random numbers from (seed, frame, pixel, stream): a pixel's noise
// does not depend on which other pixels were rendered.
double pixel_uniform(uint64_t seed, size_t k, size_t i, uint64_t stream) {
    const uint64_t z =
        mix64(mix64(mix64(seed + 0x9E3779B97F4A7C15ull) ^ (k * 0xD1B54A32D192ED03ull)) ^ (i * 4 + stream));
    return splitmix_unit(z);
}

// The error models' own streams (REQ-SIM-008): salted, so the draws above are
// the same whether or not a model is on.
constexpr uint64_t kErrSalt = 0xE5A7C0FFEE1234ABull;
double err_uniform(const SimParams& p, size_t k, size_t i, uint64_t stream) {
    return pixel_uniform(p.seed ^ kErrSalt, k, i, stream);
}
Rng frame_stream(const SimParams& p, size_t k, uint64_t model) {
    return Rng(mix64(mix64((p.seed ^ kErrSalt) + model * 0x9E3779B97F4A7C15ull) ^ (k * 0xD1B54A32D192ED03ull)));
}

struct Obj {
    Capsule c;
    cv::Vec3d colour;
    bool occluder;
};

// What one pixel sees: camera z of the nearest surface (inf: nothing within
// the room), whether that surface is an occluder's, and its shaded colour.
struct PixelHit {
    double z = std::numeric_limits<double>::infinity();
    bool occluder = false;
    cv::Vec3d colour{200, 200, 200};
};

class Renderer {
public:
    // whole_frame: every pixel will be asked for (then each row's objects are listed once).
    Renderer(const Script& s, const Camera& cam, std::vector<Obj> objs, bool whole_frame)
        : s_(s), cam_(cam), objs_(std::move(objs)) {
        Rt_ = cam.pose.R.transpose();
        for (double c : cam.in.coeffs)
            distorted_ = distorted_ || c != 0.0;
        const int W = cam.in.width, H = cam.in.height;
        for (const Obj& ob : objs_) {
            // The pixels a capsule can cover: its axis-aligned box, projected (conservative).
            int u0 = W, u1 = -1, v0 = H, v1 = -1;
            bool behind = false;
            const V lo = ob.c.a.cwiseMin(ob.c.b) - V::Constant(ob.c.r),
                    hi = ob.c.a.cwiseMax(ob.c.b) + V::Constant(ob.c.r);
            for (int corner = 0; corner < 8; ++corner) {
                const V w((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                          (corner & 4) ? hi.z() : lo.z());
                const V pc = Rt_ * (w - cam.pose.t);
                if (pc.z() < 0.05) {
                    behind = true;
                    break;
                }
                const double u = cam.in.fx * pc.x() / pc.z() + cam.in.ppx, v = cam.in.fy * pc.y() / pc.z() + cam.in.ppy;
                u0 = std::min(u0, int(std::floor(u)) - 1);
                u1 = std::max(u1, int(std::ceil(u)) + 1);
                v0 = std::min(v0, int(std::floor(v)) - 1);
                v1 = std::max(v1, int(std::ceil(v)) + 1);
            }
            if (behind)
                u0 = std::numeric_limits<int>::min(), u1 = std::numeric_limits<int>::max(), v0 = u0, v1 = u1;
            // Through a lens the box is in ideal pinhole pixels (a pixel is tested by its ray's), which
            // may lie outside the image: not clipped then.
            if (distorted_)
                boxes_.push_back({u0, u1, v0, v1});
            else
                boxes_.push_back({std::max(u0, 0), std::min(u1, W - 1), std::max(v0, 0), std::min(v1, H - 1)});
        }
        if (whole_frame)
            index_rows(H);
    }
    PixelHit pixel(int u, int v) const {
        PixelHit h;
        const V o = cam_.pose.t;
        // The pixel's ray: through the inverse of the lens model when it has one (the SR300).
        V dc((u - cam_.in.ppx) / cam_.in.fx, (v - cam_.in.ppy) / cam_.in.fy, 1.0);
        if (distorted_) {
            const auto q = perception::deproject(cam_.in, u, v, 1.0);
            if (!q)
                return h;
            dc = *q;
        }
        const V d = cam_.pose.R * dc;  // not normalised: the ray parameter is the camera z
        // Background: the floor and two walls.
        if (d.z() < 0) {
            const double sz = (s_.floor_z - o.z()) / d.z();
            if (sz > 0 && sz < h.z)
                h.z = sz, h.colour = cv::Vec3d(150, 150, 150);
        }
        if (d.x() > 0) {
            const double sx = (3.2 - o.x()) / d.x();
            if (sx > 0 && sx < h.z)
                h.z = sx, h.colour = cv::Vec3d(170, 200, 215);
        }
        if (d.y() > 0) {
            const double sy = (1.6 - o.y()) / d.y();
            if (sy > 0 && sy < h.z)
                h.z = sy, h.colour = cv::Vec3d(175, 205, 220);
        }
        const double n = dc.norm();
        const V dn = d / n;
        // The pixel's place in the boxes: itself, or through a lens its ray's ideal pinhole pixel
        // (the boxes are pinhole projections of each capsule's bounding box, conservative for the ray).
        const double bu = distorted_ ? cam_.in.fx * dc.x() + cam_.in.ppx : u;
        const double bv = distorted_ ? cam_.in.fy * dc.y() + cam_.in.ppy : v;
        // Without a lens, only the objects whose box spans this row (in scene order, as all of them).
        const bool by_row = !row_start_.empty();
        const size_t first = by_row ? row_start_[size_t(v)] : 0,
                     last = by_row ? row_start_[size_t(v) + 1] : objs_.size();
        for (size_t at = first; at < last; ++at) {
            const size_t i = by_row ? row_objs_[at] : at;
            const Box& b = boxes_[i];
            if (bu < b.u0 || bu > b.u1 || bv < b.v0 || bv > b.v1)
                continue;
            const auto hit = ray_capsule(o, dn, objs_[i].c);
            if (!hit || hit->s / n >= h.z)
                continue;
            h.z = hit->s / n;
            h.occluder = objs_[i].occluder;
            const V normal = ((o + hit->s * dn) - hit->axis_point).normalized();
            h.colour = objs_[i].colour * (0.35 + 0.65 * std::max(0.0, -normal.dot(dn)));
        }
        return h;
    }

private:
    struct Box {
        int u0, u1, v0, v1;
    };
    // Row v's objects are row_objs_[row_start_[v] .. row_start_[v + 1]), in scene order (no lens:
    // the boxes are clipped to the image).
    void index_rows(int H) {
        if (distorted_)
            return;  // a pixel is placed in the boxes by its ray's pinhole pixel, not its row
        row_start_.assign(size_t(H) + 1, 0);
        for (int v = 0; v < H; ++v) {
            row_start_[size_t(v)] = row_objs_.size();
            for (size_t i = 0; i < boxes_.size(); ++i)
                if (boxes_[i].v0 <= v && v <= boxes_[i].v1 && boxes_[i].u0 <= boxes_[i].u1)
                    row_objs_.push_back(i);
        }
        row_start_[size_t(H)] = row_objs_.size();
    }
    const Script& s_;
    const Camera& cam_;
    std::vector<Obj> objs_;
    std::vector<Box> boxes_;
    std::vector<size_t> row_start_, row_objs_;
    Eigen::Matrix3d Rt_;
    bool distorted_ = false;
};
}  // namespace

SimFrame render_frame(const Script& s, const SimParams& p, const Camera& cam, size_t k,
                      const std::vector<double>* robot_q) {
    SimFrame out;
    render_frame_into(s, p, cam, k, out, robot_q);
    return out;
}

namespace {
// One keypoint's projection and its draws from the frame's sequence.
struct KpDraw {
    std::optional<Eigen::Vector2d> px;
    double z = 0, nu = 0, nv = 0, drop = 0, conf = 0, own_r = 0.02;
};

// Keypoints first (their noise comes from the frame's own sequence, in keypoint order).
std::vector<KpDraw> keypoint_draws(const Body& body, const SimParams& p, const Camera& cam, Rng& rng) {
    const Eigen::Matrix3d Rt = cam.pose.R.transpose();
    const auto& kps = body.keypoints;
    std::vector<KpDraw> kv(kps.size());
    for (size_t i = 0; i < kps.size(); ++i) {
        const V pc = Rt * (kps[i] - cam.pose.t);
        kv[i].z = pc.z();
        kv[i].px = pc.z() > 0.05 ? perception::project(cam.in, pc) : std::nullopt;
        kv[i].nu = p.noise.pixel_sigma * rng.normal();
        kv[i].nv = p.noise.pixel_sigma * rng.normal();
        kv[i].drop = rng.uniform();
        kv[i].conf = rng.uniform(p.noise.conf_min, p.noise.conf_max);
        for (const Part& part : body.parts)
            if (part.kp_a == int(i) || part.kp_b == int(i))
                kv[i].own_r = std::max(kv[i].own_r, part.c.r);
    }
    return kv;
}

// Temporally correlated jitter (REQ-SIM-008): smooth noise in time, one
// standard normal knot every jitter_s seconds per keypoint coordinate, blended
// with smoothstep; a function of the frame time only, so frames stay independent.
void add_jitter(std::vector<KpDraw>& kv, const SimParams& p, double t) {
    const ErrorModels& e = p.noise.errors;
    if (!(e.jitter_px > 0))
        return;
    const double x = t / e.jitter_s, f = smooth(x - std::floor(x));
    const uint64_t n = uint64_t(std::floor(x));
    auto knot = [&](size_t i, uint64_t c, uint64_t m) {
        Rng g(mix64(mix64((p.seed ^ kErrSalt) + (i * 2 + c) * 0xBF58476D1CE4E5B9ull) ^ (m * 0x94D049BB133111EBull)));
        return g.normal();
    };
    for (size_t i = 0; i < kv.size(); ++i) {
        kv[i].nu += e.jitter_px * (knot(i, 0, n) * (1 - f) + knot(i, 0, n + 1) * f);
        kv[i].nv += e.jitter_px * (knot(i, 1, n) * (1 - f) + knot(i, 1, n + 1) * f);
    }
}

// A ghost detection (REQ-SIM-008): 3 to 8 keypoints of random types scattered
// (25 px) about a random point of the image, confidence 0.15 to 0.6.
struct Ghost {
    std::vector<std::pair<size_t, Eigen::Vector2d>> kps;
    std::vector<double> conf;
    std::vector<double> z;  // the robot as a person: camera z of each arm joint (hidden ones are left out)
};
std::optional<Ghost> ghost_draw(const SimParams& p, size_t k, size_t n_types, int W, int H) {
    Rng g = frame_stream(p, k, 2);
    if (!(g.uniform() < p.noise.errors.ghost))
        return std::nullopt;
    Ghost gh;
    const Eigen::Vector2d centre(g.uniform(0.05, 0.95) * (W - 1), g.uniform(0.05, 0.95) * (H - 1));
    const size_t n = 3 + size_t(g.uniform() * 6);
    for (size_t j = 0; j < n; ++j) {
        const size_t type = std::min(n_types - 1, size_t(g.uniform() * double(n_types)));
        const double du = 25 * g.normal(), dv = 25 * g.normal();
        const Eigen::Vector2d px(std::clamp(centre.x() + du, 0.0, double(W - 1)),
                                 std::clamp(centre.y() + dv, 0.0, double(H - 1)));
        gh.kps.emplace_back(type, px);
        gh.conf.push_back(g.uniform(0.15, 0.6));
    }
    return gh;
}

// The robot detected as a person (REQ-SIM-008, REQ-SIM-010): with probability
// robot_person per frame, the rendered arm's shoulder, elbow and wrist reported
// as a right shoulder, elbow and wrist (2 px noise, confidence 0.15 to 0.6);
// a joint hidden behind something nearer is not reported (visible_robot_person),
// and none is when fewer than two are left.
std::optional<Ghost> robot_person_draw(const SimParams& p, size_t k, const std::vector<double>* robot_q,
                                       const Camera& cam, int W, int H) {
    Rng g = frame_stream(p, k, 3);
    if (!(g.uniform() < p.noise.errors.robot_person) || robot_q == nullptr || !p.render_robot || !robot_of(p).nao)
        return std::nullopt;
    const std::vector<V> kp = nao_left_arm_keypoints(*robot_q);
    const std::pair<size_t, V> joints[] = {{2, robots::nao_shoulder(true)}, {3, kp[2]}, {4, kp[1]}};  // COCO-18 r_*
    Ghost gh;
    for (const auto& [type, w] : joints) {
        const V pc = cam.pose.R.transpose() * (w - cam.pose.t);
        const auto px = perception::project(cam.in, pc);
        const double du = 2 * g.normal(), dv = 2 * g.normal(), conf = g.uniform(0.15, 0.6);
        if (!px || px->x() + du < 0 || px->y() + dv < 0 || px->x() + du > W - 1 || px->y() + dv > H - 1)
            continue;
        gh.kps.emplace_back(type, Eigen::Vector2d(px->x() + du, px->y() + dv));
        gh.conf.push_back(conf);
        gh.z.push_back(pc.z());
    }
    return gh.kps.size() >= 2 ? std::optional<Ghost>(gh) : std::nullopt;
}

// The pixels a windows-only render needs, sorted: the true pixel of every
// keypoint (occlusion test) and the window around the reported one (and a
// ghost's), widened by `ring` when depth edge effects need the neighbours.
std::vector<size_t> window_pixels(const std::vector<KpDraw>& kv, const std::optional<Ghost>& ghost,
                                  const std::optional<Ghost>& robot_ghost, int r, int ring, int W, int H) {
    std::vector<size_t> list;
    auto add = [&](const Eigen::Vector2d& c, int rr) {
        const int cu = int(std::lround(std::clamp(c.x(), -1e6, 1e6)));
        const int cv_ = int(std::lround(std::clamp(c.y(), -1e6, 1e6)));
        for (int v = std::max(0, cv_ - rr); v <= std::min(H - 1, cv_ + rr); ++v)
            for (int u = std::max(0, cu - rr); u <= std::min(W - 1, cu + rr); ++u)
                list.push_back(size_t(v) * W + u);
    };
    for (const KpDraw& q : kv) {
        if (!q.px)
            continue;
        add(*q.px, ring);
        add(Eigen::Vector2d(q.px->x() + q.nu, q.px->y() + q.nv), r + ring);
    }
    for (const std::optional<Ghost>* gp : {&ghost, &robot_ghost})
        if (*gp)
            for (const auto& gk : (*gp)->kps)
                add(gk.second, r + ring);
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    return list;
}

// Depth and occluder buffers: over the image (full render) or over the
// window pixels (slot of pixel i found by binary search).
struct Buffers {
    bool windows_only;
    std::vector<size_t> list;
    std::vector<double> zbuf;
    std::vector<uint8_t> by_occluder;
    std::vector<uint8_t> lum;  // luminance of the shaded colour (dark-surface holes only)
    size_t slot(size_t i) const {
        return windows_only ? size_t(std::lower_bound(list.begin(), list.end(), i) - list.begin()) : i;
    }
    // Camera z at (u, v); NaN outside the image or not rendered.
    double z_at(int u, int v, int W, int H) const {
        if (u < 0 || v < 0 || u >= W || v >= H)
            return std::numeric_limits<double>::quiet_NaN();
        const size_t i = size_t(v) * size_t(W) + size_t(u), at = slot(i);
        if (windows_only && (at >= list.size() || list[at] != i))
            return std::numeric_limits<double>::quiet_NaN();
        return zbuf[at];
    }
    template <class F>
    void each(size_t n_pixels, F f) const {
        if (windows_only)
            for (size_t i : list)
                f(i);
        else
            for (size_t i = 0; i < n_pixels; ++i)
                f(i);
    }
};

// The depth edge effects of REQ-SIM-008 at pixel i of camera z `z`: false when
// the pixel has no depth (IR shadow, dark surface); else z, mixed with its
// neighbour's across a depth edge (a flying pixel).
bool edge_effects(const Buffers& b, const SimParams& p, size_t k, size_t i, int W, int H, double& z) {
    const ErrorModels& e = p.noise.errors;
    const int u = int(i % size_t(W)), v = int(i / size_t(W));
    if (e.dark_holes > 0 && b.lum[b.slot(i)] < 60 && err_uniform(p, k, i, 2) < e.dark_holes)
        return false;
    for (int d = 1; d <= e.shadow_px; ++d)
        if (b.z_at(u + d, v, W, H) < z - 0.1)  // NaN compares false
            return false;
    if (e.edge > 0) {
        double far = z;
        for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
            const double zn = b.z_at(u + du, v + dv, W, H);
            if (std::isfinite(zn) && std::abs(zn - z) > std::abs(far - z))
                far = zn;
        }
        if (std::abs(far - z) > 0.1 && err_uniform(p, k, i, 0) < e.edge)
            z += (far - z) * err_uniform(p, k, i, 1);
    }
    return true;
}

// Depth: noise growing with z^2, holes, quantised to the depth scale; 0 = no data.
void write_depth(const Buffers& b, const SimParams& p, const Camera& cam, size_t k, perception::DepthImage& depth) {
    const int W = cam.in.width, H = cam.in.height;
    depth.width = W;
    depth.height = H;
    depth.raw.assign(size_t(W) * size_t(H), 0);
    const bool edges = p.noise.errors.edge > 0 || p.noise.errors.shadow_px > 0 || p.noise.errors.dark_holes > 0;
    b.each(size_t(W) * size_t(H), [&](size_t i) {
        double z = b.zbuf[b.slot(i)];
        if (!std::isfinite(z) || z > cam.max_range_m || z < cam.min_range_m ||
            pixel_uniform(p.seed, k, i, 0) < p.noise.depth_holes)
            return;
        if (edges && !edge_effects(b, p, k, i, W, H, z))
            return;
        const double u1 = std::max(pixel_uniform(p.seed, k, i, 1), 1e-300), u2 = pixel_uniform(p.seed, k, i, 2);
        const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
        const double raw = std::round((z + p.noise.depth_sigma_at_1m * z * z * g) / cam.in.depth_scale);
        if (raw >= 1 && raw <= 65535)
            depth.raw[i] = uint16_t(raw);
    });
}

// A left/right swap (REQ-SIM-008): with probability `swap` per frame, the
// arms' (or, as often, the legs') left and right keypoints trade places.
void swap_sides(perception::Person2D& person, const SimParams& p, size_t k) {
    Rng g = frame_stream(p, k, 1);
    if (!(g.uniform() < p.noise.errors.swap))
        return;
    const auto& names = coco18_names();
    static const char* const kArm[] = {"shoulder", "elbow", "wrist"};
    static const char* const kLeg[] = {"hip", "knee", "ankle"};
    const bool arms = g.uniform() < 0.5;
    for (const char* part : arms ? kArm : kLeg) {
        const auto r = std::find(names.begin(), names.end(), std::string("r_") + part);
        const auto l = std::find(names.begin(), names.end(), std::string("l_") + part);
        std::swap(person.kp.at(size_t(r - names.begin())), person.kp.at(size_t(l - names.begin())));
    }
}

perception::Person2D ghost_person(const Ghost& g, size_t n_types) {
    perception::Person2D person;
    person.person_id = -1;
    person.kp.resize(n_types);
    for (size_t j = 0; j < g.kps.size(); ++j) {
        perception::Keypoint2D& kp = person.kp[g.kps[j].first];
        kp.x = std::round(g.kps[j].second.x() * 1000) / 1000;
        kp.y = std::round(g.kps[j].second.y() * 1000) / 1000;
        kp.confidence = std::round(1e6 * g.conf[j]) / 1e6;
        kp.present = true;
    }
    return person;
}

// The robot as a person, only what of the arm is seen: a joint whose pixel shows a
// surface more than the arm's radius + 0.04 m nearer than it is hidden.
std::optional<Ghost> visible_robot_person(const std::optional<Ghost>& g, const Buffers& b, int W) {
    if (!g)
        return std::nullopt;
    Ghost seen;
    for (size_t j = 0; j < g->kps.size(); ++j) {
        const Eigen::Vector2d& px = g->kps[j].second;
        const size_t at = size_t(std::lround(px.y())) * size_t(W) + size_t(std::lround(px.x()));
        if (b.zbuf[b.slot(at)] < g->z[j] - 0.035 - 0.04)
            continue;
        seen.kps.push_back(g->kps[j]);
        seen.conf.push_back(g->conf[j]);
        seen.z.push_back(g->z[j]);
    }
    return seen.kps.size() >= 2 ? std::optional<Ghost>(seen) : std::nullopt;
}

// Keypoints as OpenPose would report them.
perception::Person2D reported_person(const std::vector<KpDraw>& kv, const Buffers& b, const SimParams& p, int W,
                                     int H) {
    perception::Person2D person;
    person.person_id = -1;
    for (const KpDraw& q : kv) {
        perception::Keypoint2D kp;
        if (q.px && q.px->x() >= 0 && q.px->y() >= 0 && q.px->x() <= W - 1 && q.px->y() <= H - 1) {
            // Occlusion is judged at the true pixel, or (REQ-SIM-008) at the reported one.
            const Eigen::Vector2d seen = p.noise.errors.visibility_at_reported
                                             ? Eigen::Vector2d(std::clamp(q.px->x() + q.nu, 0.0, double(W - 1)),
                                                               std::clamp(q.px->y() + q.nv, 0.0, double(H - 1)))
                                             : *q.px;
            const size_t at = size_t(std::lround(seen.y())) * W + size_t(std::lround(seen.x()));
            // Hidden when the surface seen at the pixel lies in front of the
            // keypoint by more than the thickness of its own body part. Behind
            // another part of the same body, OpenPose still infers the joint
            // (lower confidence); behind a foreign object it reports it with a
            // confidence below any sensible min_confidence.
            const bool hidden = b.zbuf[b.slot(at)] < q.z - q.own_r - 0.04;
            if (q.drop >= p.noise.dropout) {
                // Rounded as the JSON file holds them (1e-3 px, 1e-6), so that a
                // session read back from files is bit-identical to this frame.
                kp.x = std::round(std::clamp(q.px->x() + q.nu, 0.0, double(W - 1)) * 1000) / 1000;
                kp.y = std::round(std::clamp(q.px->y() + q.nv, 0.0, double(H - 1)) * 1000) / 1000;
                kp.confidence =
                    std::round(1e6 * (!hidden                     ? q.conf
                                      : b.by_occluder[b.slot(at)] ? p.noise.occluded_conf
                                                                  : q.conf * p.noise.self_occluded_factor)) /
                    1e6;
                kp.present = true;
            }
        }
        person.kp.push_back(kp);
    }
    return person;
}
}  // namespace

namespace {
// What the camera sees besides the room: the person, the occluders passing and
// (REQ-SIM-010) the robot's grey-white shell, in front of or behind the person.
std::vector<Obj> scene_objects(const Script& s, const SimParams& p, const Body& human, double t,
                               const std::vector<double>* robot_q) {
    std::vector<Obj> objs;
    for (const Part& part : human.parts)
        objs.push_back({part.c, part_colour(part.name), false});
    for (const Capsule& c : occluders_at(s, t))
        objs.push_back({c, cv::Vec3d(60, 90, 120), true});
    if (p.render_robot && robot_q != nullptr)
        for (const Part& part : robot_of(p).body(*robot_q).parts)
            objs.push_back({part.c, cv::Vec3d(205, 205, 210), true});
    return objs;
}
}  // namespace

void render_frame_into(const Script& s, const SimParams& p, const Camera& cam, size_t k, SimFrame& out,
                       const std::vector<double>* robot_q) {
    out.t = double(k) / p.fps;
    out.keypoints = perception::Frame2D{};
    out.color.release();
    out.truth = Truth{};
    const double t = out.t;
    const int W = cam.in.width, H = cam.in.height;
    Rng rng(p.seed * 0x9E3779B97F4A7C15ull + k * 0xD1B54A32D192ED03ull + 1);
    out.truth.t = t;
    out.truth.human = human_body(s.dims, pose_at(s, t), s.floor_z);
    std::vector<KpDraw> kv = keypoint_draws(out.truth.human, p, cam, rng);
    add_jitter(kv, p, t);
    const std::optional<Ghost> ghost = ghost_draw(p, k, kv.size(), W, H);
    const std::optional<Ghost> robot_ghost = robot_person_draw(p, k, robot_q, cam, W, H);
    // Which pixels to render: all, or (windows_only) those around every keypoint
    // and, for the depth edge effects, the neighbours they look at.
    const ErrorModels& e = p.noise.errors;
    const int ring = std::max(e.edge > 0 ? 1 : 0, e.shadow_px);
    Buffers b{
        p.windows_only,
        p.windows_only ? window_pixels(kv, ghost, robot_ghost, p.window_radius, ring, W, H) : std::vector<size_t>{},
        {},
        {},
        {}};
    const Renderer R(s, cam, scene_objects(s, p, out.truth.human, t, robot_q), !p.windows_only);
    const size_t slots = p.windows_only ? b.list.size() : size_t(W) * size_t(H);
    b.zbuf.assign(slots, std::numeric_limits<double>::infinity());
    b.by_occluder.assign(slots, 0);
    if (e.dark_holes > 0)
        b.lum.assign(slots, 0);
    cv::Mat colour;
    const bool draw = p.color && !p.windows_only;
    if (draw)
        colour = cv::Mat(H, W, CV_8UC3);
    b.each(size_t(W) * size_t(H), [&](size_t i) {
        const int u = int(i % size_t(W)), v = int(i / size_t(W));
        const PixelHit h = R.pixel(u, v);
        b.zbuf[b.slot(i)] = h.z;
        b.by_occluder[b.slot(i)] = h.occluder ? 1 : 0;
        if (!b.lum.empty())
            b.lum[b.slot(i)] =
                cv::saturate_cast<uchar>(0.114 * h.colour[0] + 0.587 * h.colour[1] + 0.299 * h.colour[2]);
        if (draw)
            colour.at<cv::Vec3b>(v, u) =
                cv::Vec3b(cv::saturate_cast<uchar>(h.colour[0]), cv::saturate_cast<uchar>(h.colour[1]),
                          cv::saturate_cast<uchar>(h.colour[2]));
    });
    write_depth(b, p, cam, k, out.depth);
    out.keypoints.version = 1.3;
    out.keypoints.people.push_back(reported_person(kv, b, p, W, H));
    swap_sides(out.keypoints.people.back(), p, k);
    if (ghost)
        out.keypoints.people.push_back(ghost_person(*ghost, kv.size()));
    if (const std::optional<Ghost> rg = visible_robot_person(robot_ghost, b, W))
        out.keypoints.people.push_back(ghost_person(*rg, kv.size()));
    if (draw)
        out.color = colour;
}

std::string openpose_json(const perception::Frame2D& f) {
    nlohmann::json j;
    j["version"] = 1.3;
    j["people"] = nlohmann::json::array();
    for (const auto& p : f.people) {
        nlohmann::json kp = nlohmann::json::array();
        for (const auto& k : p.kp) {
            if (k.present) {
                kp.push_back(k.x);
                kp.push_back(k.y);
                kp.push_back(k.confidence);
            } else {
                kp.push_back(0);
                kp.push_back(0);
                kp.push_back(0);
            }
        }
        nlohmann::json e = nlohmann::json::array();
        j["people"].push_back({{"person_id", {p.person_id}},
                               {"pose_keypoints_2d", kp},
                               {"face_keypoints_2d", e},
                               {"hand_left_keypoints_2d", e},
                               {"hand_right_keypoints_2d", e},
                               {"pose_keypoints_3d", e},
                               {"face_keypoints_3d", e},
                               {"hand_left_keypoints_3d", e},
                               {"hand_right_keypoints_3d", e}});
    }
    return j.dump();
}

nlohmann::json truth_json(const Truth& t, size_t frame) {
    nlohmann::json kp = nlohmann::json::array(), parts = nlohmann::json::array();
    for (const V& v : t.human.keypoints)
        kp.push_back({v.x(), v.y(), v.z()});
    for (const Part& p : t.human.parts)
        parts.push_back({{"name", p.name},
                         {"a", {p.c.a.x(), p.c.a.y(), p.c.a.z()}},
                         {"b", {p.c.b.x(), p.c.b.y(), p.c.b.z()}},
                         {"r", p.c.r},
                         {"kp", {p.kp_a, p.kp_b}}});
    return {{"frame", frame}, {"t", t.t},           {"keypoints", kp},
            {"parts", parts}, {"joints", t.joints}, {"min_distance_m", t.min_distance_m}};
}

Truth truth_from_json(const nlohmann::json& j) {
    auto need = [&](const char* k) -> const nlohmann::json& {
        if (!j.is_object() || !j.contains(k))
            throw std::runtime_error(std::string("/") + k + ": missing");
        return j[k];
    };
    auto vec = [](const nlohmann::json& a, const std::string& where) {
        if (!a.is_array() || a.size() != 3)
            throw std::runtime_error(where + ": must be [x, y, z]");
        for (const auto& x : a)
            if (!x.is_number())
                throw std::runtime_error(where + ": must be [x, y, z]");
        return V(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
    };
    Truth t;
    if (!need("t").is_number())
        throw std::runtime_error("/t: not a number");
    t.t = j["t"].get<double>();
    const auto& kp = need("keypoints");
    if (!kp.is_array())
        throw std::runtime_error("/keypoints: not a list");
    for (size_t i = 0; i < kp.size(); ++i)
        t.human.keypoints.push_back(vec(kp[i], "/keypoints/" + std::to_string(i)));
    const auto& parts = need("parts");
    if (!parts.is_array())
        throw std::runtime_error("/parts: not a list");
    for (size_t i = 0; i < parts.size(); ++i) {
        const std::string w = "/parts/" + std::to_string(i);
        const auto& p = parts[i];
        if (!p.is_object() || !p.contains("a") || !p.contains("b") || !p.contains("r") || !p["r"].is_number())
            throw std::runtime_error(w + ": needs a, b, r");
        Part part;
        part.c = Capsule{vec(p["a"], w + "/a"), vec(p["b"], w + "/b"), p["r"].get<double>()};
        if (p.contains("name") && p["name"].is_string())
            part.name = p["name"].get<std::string>();
        t.human.parts.push_back(part);
    }
    if (j.contains("joints") && j["joints"].is_array())
        for (const auto& q : j["joints"])
            t.joints.push_back(q.get<double>());
    if (j.contains("min_distance_m") && j["min_distance_m"].is_number())
        t.min_distance_m = j["min_distance_m"].get<double>();
    return t;
}

namespace {
using ssm::output::write_in_dir;

// Every frame's keypoints, depth (and colour) files and ground-truth line;
// returns the session's frame list.
nlohmann::json write_frames(const fs::path& tmp, const Script& s, const SimParams& p, const Camera& cam,
                            const std::vector<std::vector<double>>& q, size_t n,
                            const std::function<void(size_t, size_t)>& progress) {
    nlohmann::json frames = nlohmann::json::array();
    std::ofstream truth(tmp / "ground_truth.jsonl");
    if (!truth)
        throw std::runtime_error((tmp / "ground_truth.jsonl").string() + ": cannot write");
    for (size_t k = 0; k < n; ++k) {
        SimFrame f = render_frame(s, p, cam, k, &q[k]);
        f.truth.joints = q[k];
        f.truth.min_distance_m = body_distance(f.truth.human, robot_of(p).body(q[k]));
        char name[64];
        std::snprintf(name, sizeof name, "%06zu", k);
        const std::string kp = std::string("keypoints/") + name + "_keypoints.json",
                          dp = std::string("depth/") + name + ".png";
        write_in_dir(tmp / kp, openpose_json(f.keypoints) + "\n");
        cv::Mat depth(p.height, p.width, CV_16UC1, f.depth.raw.data());
        if (!perception::write_png((tmp / dp).string(), depth))
            throw std::runtime_error((tmp / dp).string() + ": cannot write PNG");
        nlohmann::json fr = {{"t", f.t}, {"keypoints", kp}, {"depth", dp}};
        if (p.color) {
            const std::string cp = std::string("color/") + name + ".png";
            if (!perception::write_png((tmp / cp).string(), f.color))
                throw std::runtime_error((tmp / cp).string() + ": cannot write PNG");
            fr["color"] = cp;
        }
        frames.push_back(fr);
        truth << truth_json(f.truth, k).dump() << "\n";
        if (progress)
            progress(k + 1, n);
    }
    truth.close();
    return frames;
}

// simulation.json: the script, seed, size and noise (and the camera and error
// models when not the defaults).
void write_simulation_record(const fs::path& tmp, const Script& s, const SimParams& p) {
    nlohmann::json sim = {{"generator", "ssm simulate"},
                          {"script", s.name},
                          {"description", s.description},
                          {"seed", p.seed},
                          {"fps", p.fps},
                          {"width", p.width},
                          {"height", p.height},
                          {"noise",
                           {{"pixel_sigma", p.noise.pixel_sigma},
                            {"dropout", p.noise.dropout},
                            {"conf_min", p.noise.conf_min},
                            {"conf_max", p.noise.conf_max},
                            {"occluded_conf", p.noise.occluded_conf},
                            {"depth_sigma_at_1m", p.noise.depth_sigma_at_1m},
                            {"depth_holes", p.noise.depth_holes}}}};
    if (p.camera != "d435")  // recorded only when not the default: sessions of the default are unchanged
        sim["camera"] = p.camera;
    sim["robot_rendered"] = p.render_robot;  // REQ-SIM-010
    if (!robot_of(p).nao)                    // REQ-SIM-011: recorded only when not the Nao arm
        sim["robot"] = robot_of(p).name;
    const ErrorModels& e = p.noise.errors;
    if (e.any())  // recorded only when switched on: sessions without them are unchanged
        sim["errors"] = {{"swap", e.swap},
                         {"ghost", e.ghost},
                         {"jitter_px", e.jitter_px},
                         {"jitter_s", e.jitter_s},
                         {"edge", e.edge},
                         {"shadow_px", e.shadow_px},
                         {"dark_holes", e.dark_holes},
                         {"visibility_at_reported", e.visibility_at_reported}};
    if (e.robot_person > 0)  // recorded only when on: sessions of the other models are unchanged
        sim["errors"]["robot_person"] = e.robot_person;
    write_in_dir(tmp / "simulation.json", sim.dump(1) + "\n");
}

// Intrinsics (rs2_intrinsics fields), calibration, joint log, session and simulation record.
void write_metadata(const fs::path& tmp, const Script& s, const SimParams& p, const Camera& cam,
                    const std::vector<std::vector<double>>& q, size_t n, const nlohmann::json& frames) {
    nlohmann::json in = {{"width", cam.in.width},
                         {"height", cam.in.height},
                         {"ppx", cam.in.ppx},
                         {"ppy", cam.in.ppy},
                         {"fx", cam.in.fx},
                         {"fy", cam.in.fy},
                         {"model", perception::distortion_name(cam.in.model)},
                         {"coeffs", {0, 0, 0, 0, 0}},  // written as they are below when not all 0
                         {"depth_scale", cam.in.depth_scale}};
    if (std::any_of(cam.in.coeffs.begin(), cam.in.coeffs.end(), [](double c) { return c != 0.0; }))
        in["coeffs"] = cam.in.coeffs;
    write_in_dir(tmp / "intrinsics.json", in.dump(1) + "\n");
    perception::save_calibration((tmp / "calibration.json").string(), cam.pose, 0.0, 0.0, 0);
    robots::JointLog log;
    log.joints = robot_of(p).motion.joints;
    for (size_t k = 0; k < n; ++k) {
        log.t.push_back(double(k) / p.fps);
        log.q.push_back(q[k]);
    }
    robots::write_joint_log((tmp / "joints.csv").string(), log);
    nlohmann::json sj = {{"format", "ssm-session/1"},
                         {"pose_model", "COCO18"},
                         {"intrinsics", "intrinsics.json"},
                         {"calibration", "calibration.json"},
                         {"joints", "joints.csv"},
                         {"ground_truth", "ground_truth.jsonl"},
                         {"depth_scale", cam.in.depth_scale},
                         {"lift",
                          {{"window", 2},
                           {"min_valid", 5},
                           {"min_depth", 0.2},
                           {"max_depth", std::min(6.0, cam.max_range_m)},
                           {"max_spread", 0.1}}},
                         {"frames", frames}};
    write_in_dir(tmp / "session.json", sj.dump(1) + "\n");
    write_simulation_record(tmp, s, p);
}
}  // namespace

void write_session(const std::string& dir, const Script& s, const SimParams& p, bool overwrite,
                   const std::function<void(size_t, size_t)>& progress) {
    ssm::output::AtomicDir out(dir, overwrite);  // REQ-OUT-002: whole or not at all, never over what it must not
    const fs::path tmp = out.tmp();
    fs::create_directories(tmp / "keypoints");
    fs::create_directories(tmp / "depth");
    if (p.color)
        fs::create_directories(tmp / "color");
    const Camera cam = camera_for(p);
    const size_t n = frame_count(s, p);
    const auto q = open_loop_joints(s, p);
    const nlohmann::json frames = write_frames(tmp, s, p, cam, q, n, progress);
    write_metadata(tmp, s, p, cam, q, n, frames);
    out.commit();
}

}  // namespace ssm::sim
