// Implements: REQ-PER-005, REQ-PER-006, REQ-PER-010
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/session.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cstdint>
#include <optional>
#include <tuple>
#include <nlohmann/json.hpp>

#include "ssm/json/strict.hpp"
#include "ssm/model/body.hpp"

namespace ssm::perception {
namespace fs = std::filesystem;

// The strict reader (REQ-INP-001, REQ-INP-002): every key of spec/session.md
// and nothing else; a misspelt lift option is refused, never ignored.
namespace {
// "lift": the lifting parameters, each optional.
void read_lift(ssm::json::Obj& o, const nlohmann::json& j, Session& s) {
    if (o.has("lift")) {
        ssm::json::Obj l = o.object("lift");
        s.lift.window = int(l.integer_or("window", 0, 32, s.lift.window));
        s.lift.min_valid = int(l.integer_or("min_valid", 1, 65 * 65, s.lift.min_valid));
        s.lift.min_depth_m = l.number_or("min_depth", s.lift.min_depth_m);
        s.lift.max_depth_m = l.number_or("max_depth", s.lift.max_depth_m);
        s.lift.max_spread_m = l.number_or("max_spread", s.lift.max_spread_m);
        s.lift.skeleton_slack_m = l.number_or("skeleton_slack", s.lift.skeleton_slack_m);
        s.lift.skeleton_min_confidence = l.number_or("skeleton_min_confidence", s.lift.skeleton_min_confidence);
        s.lift.robot_margin_m = l.number_or("robot_margin", s.lift.robot_margin_m);
        if (!(s.lift.robot_margin_m >= 0.0 && s.lift.robot_margin_m <= 0.5))
            l.fail("robot_margin", ssm::json::show(l.get("robot_margin")), "must be in [0, 0.5] m");
        l.finish();
        if (!(s.lift.min_depth_m < s.lift.max_depth_m))
            o.fail("lift", ssm::json::show(j["lift"]), "min_depth must be below max_depth");
    }
}

// A file of the session named by `key`: a relative path inside the folder
// (no root, no '..' component; Obj::string has refused control characters),
// joined to the folder; anything else is refused with its pointer (spec/session.md).
std::string in_folder(ssm::json::Obj& o, const std::string& key, const std::string& dir) {
    const std::string p = o.string(key);
    const fs::path rel(p);
    bool up = false;
    for (const fs::path& part : rel)
        up = up || part == "..";
    if (p.empty() || rel.has_root_name() || rel.has_root_directory() || up)
        o.fail(key, ssm::json::show(nlohmann::json(p)),
               "must be a relative path inside the session folder (no leading '/', no '..')");
    return (fs::path(dir) / rel).string();
}

// "frames": time-ordered, with their files resolved against the session folder.
void read_frames(ssm::json::Obj& o, const std::string& path, const std::string& dir, Session& s) {
    const nlohmann::json& frames = o.array("frames");
    if (frames.empty())
        o.fail("frames", "[]", "no frames");
    for (size_t k = 0; k < frames.size(); ++k) {
        const std::string where = "/frames/" + std::to_string(k);
        ssm::json::Obj f(path, frames[k], where);
        SessionFrame sf{f.number("t"), in_folder(f, "keypoints", dir), in_folder(f, "depth", dir), ""};
        if (f.has("color"))
            sf.color = in_folder(f, "color", dir);
        f.finish();
        if (!s.frames.empty() && sf.t < s.frames.back().t)
            f.fail("t", ssm::json::show(frames[k]["t"]), "time goes backwards");
        s.frames.push_back(sf);
    }
}
}  // namespace

namespace {
Session read_session(const std::string& dir, bool live) {
    const std::string path = (fs::path(dir) / "session.json").string();
    Session s;
    s.dir = dir;
    try {
        nlohmann::json j;
        try {
            j = ssm::json::parse_file(path);
        } catch (const ssm::json::InputError& e) {
            if (!fs::exists(path))
                throw CameraError(std::string(e.what()) + " (a session is a folder with session.json)");
            throw;
        }
        ssm::json::Obj o(path, j, "");
        if (o.string("format") != "ssm-session/1")
            o.fail("format", ssm::json::show(j["format"]), "must be \"ssm-session/1\"");
        const std::string model = o.string("pose_model");
        try {
            s.model = pose_model_from_name(model);
        } catch (const PoseError& e) {
            o.fail("pose_model", ssm::json::show(j["pose_model"]), e.what());
        }
        if (s.model == PoseModel::Coco17)
            o.fail("pose_model", "\"COCO17\"", "COCO17 files hold many images; convert to frames first");
        s.intrinsics = load_intrinsics(in_folder(o, "intrinsics", dir));
        if (o.has("depth_scale")) {
            const double ds = o.number("depth_scale");
            if (!(ds > 0))
                o.fail("depth_scale", ssm::json::show(j["depth_scale"]), "must be a number > 0");
            s.intrinsics.depth_scale = ds;
        }
        s.calibration = load_calibration(in_folder(o, "calibration", dir));
        read_lift(o, j, s);
        if (o.has("joints"))
            s.joints = in_folder(o, "joints", dir);
        if (o.has("ground_truth"))
            s.ground_truth = in_folder(o, "ground_truth", dir);  // read by ssm replay
        if (o.has("capture")) {                                  // the record of ssm capture
            ssm::json::Obj c = o.object("capture");
            (void)c.string("generator");
            (void)c.string("librealsense");
            (void)c.integer("skipped_incomplete", 0, INT64_MAX);
            (void)c.integer("skipped_out_of_order", 0, INT64_MAX);
            c.finish();
        }
        if (!live)
            read_frames(o, path, dir, s);
        else if (o.has("frames"))
            o.fail("frames", "[...]", "a live folder lists no frames: they are taken as they are written");
        o.finish();
    } catch (const ssm::json::InputError& e) {
        throw CameraError(e.what());
    }
    return s;
}
}  // namespace

Session load_session(const std::string& dir) { return read_session(dir, false); }
Session load_live_session(const std::string& dir) { return read_session(dir, true); }

std::vector<SkeletonLimb> skeleton_limbs(PoseModel model) {
    // The cell configuration's default limbs: one table (ssm/model/body.hpp, ASM-04).
    const auto& names = pose_model_names(model);
    auto idx = [&](const std::string& n) { return size_t(std::find(names.begin(), names.end(), n) - names.begin()); };
    std::vector<SkeletonLimb> out;
    for (const model::Limb& l : model::default_limbs(names))
        out.push_back({idx(l.a), idx(l.b), l.max_length_m});
    return out;
}

namespace {
// Union-find of the keypoints joined by agreeing limbs.
struct LimbSets {
    std::vector<size_t> comp;
    explicit LimbSets(size_t n) : comp(n) {
        for (size_t i = 0; i < n; ++i)
            comp[i] = i;
    }
    size_t root(size_t i) {
        while (comp[i] != i)
            i = comp[i] = comp[comp[i]];
        return i;
    }
};

bool joins(const Person3D& p, const SkeletonLimb& l) {
    return l.a < p.kp.size() && l.b < p.kp.size() && p.kp[l.a].present && p.kp[l.b].present;
}

// 1 when keypoint i is confident and agrees with the previous frame.
size_t agreeing(const Person3D& p, const Person3D* previous, double max_move, size_t i, double min_conf) {
    if (previous == nullptr || i >= previous->kp.size() || !previous->kp[i].present)
        return 0;
    return p.kp[i].confidence >= min_conf && (p.kp[i].p - previous->kp[i].p).norm() <= max_move ? 1 : 0;
}
}  // namespace

// Implements: REQ-PER-006
void skeleton_check(Person3D& p, const std::vector<SkeletonLimb>& limbs, double slack, double min_conf,
                    const Person3D* previous, double max_move_m, const std::vector<double>* limb_max) {
    const size_t n = p.kp.size();
    LimbSets sets(n);
    for (size_t k = 0; k < limbs.size(); ++k) {
        const SkeletonLimb& l = limbs[k];
        const double bound = limb_max && k < limb_max->size() ? std::min(l.max_m, (*limb_max)[k]) : l.max_m;
        if (joins(p, l) && (p.kp[l.a].p - p.kp[l.b].p).norm() <= bound + slack)
            sets.comp[sets.root(l.a)] = sets.root(l.b);
    }
    // Weight of each set: (confident keypoints, of them agreeing with the
    // previous frame, their summed confidence).
    std::vector<std::tuple<size_t, size_t, double>> weight(n, {0, 0, 0.0});
    for (size_t i = 0; i < n; ++i)
        if (p.kp[i].present && p.kp[i].confidence >= min_conf) {
            auto& w = weight[sets.root(i)];
            ++std::get<0>(w);
            std::get<1>(w) += agreeing(p, previous, max_move_m, i, min_conf);
            std::get<2>(w) += p.kp[i].confidence;
        }
    // A limb that joins two sets disagrees (else they would be one set): the
    // lighter set goes, and of two equally heavy sets both go. A set merely
    // disconnected from the others (e.g. behind a missing keypoint) stays.
    std::vector<char> drop(n, 0);
    for (const SkeletonLimb& l : limbs) {
        if (!joins(p, l))
            continue;
        const size_t ra = sets.root(l.a), rb = sets.root(l.b);
        if (ra == rb)
            continue;
        if (weight[ra] <= weight[rb])
            drop[ra] = 1;
        if (weight[rb] <= weight[ra])
            drop[rb] = 1;
    }
    for (size_t i = 0; i < n; ++i)
        if (p.kp[i].present && drop[sets.root(i)]) {
            p.kp[i].present = false;
            p.kp[i].why = Missing::skeleton;
        }
}

const char* missing_name(Missing m) {
    switch (m) {
        case Missing::none:
            return "lifted";
        case Missing::not_detected:
            return "not detected";
        case Missing::outside_image:
            return "outside the image";
        case Missing::no_depth:
            return "without trustworthy depth";
        case Missing::not_deprojected:
            return "not deprojectable";
        case Missing::skeleton:
            return "dropped by the skeleton check";
        case Missing::on_robot:
            return "on the robot";
    }
    return "?";
}

void LiftCounts::add(const std::vector<Person3D>& persons) {
    for (const Person3D& p : persons)
        for (const Keypoint3D& k : p.kp)
            ++by[static_cast<int>(k.present ? Missing::none : k.why)];
}

std::string LiftCounts::text() const {
    std::string t;
    for (int m = 0; m < 7; ++m)
        t += (m ? ", " : "") + std::to_string(by[m]) + " " + missing_name(static_cast<Missing>(m));
    return t;
}

namespace {
// One person's keypoints lifted, before the skeleton check; each missing one
// records why (REQ-PER-010).
Person3D lift_person(const Session& s, const Person2D& p, const DepthImage& depth, const RobotPixels* robot) {
    Person3D q;
    for (const Keypoint2D& k : p.kp) {
        Keypoint3D r;
        r.u = k.x;
        r.v = k.y;
        if (k.present) {
            bool on_robot = false;
            const auto z = keypoint_depth(depth, s.intrinsics.depth_scale, k.x, k.y, s.lift, robot, &on_robot);
            const auto pc = z ? deproject(s.intrinsics, k.x, k.y, *z) : std::nullopt;
            if (!in_image(depth, k.x, k.y))
                r.why = Missing::outside_image;
            else if (on_robot)
                r.why = Missing::on_robot;
            else if (!z)
                r.why = Missing::no_depth;
            else if (!pc)
                r.why = Missing::not_deprojected;
            else {
                r.p = s.calibration.apply(*pc);
                r.confidence = k.confidence;
                r.present = true;
                r.why = Missing::none;
            }
        }
        q.kp.push_back(r);
    }
    return q;
}

std::optional<Eigen::Vector3d> centre(const Person3D& p) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    size_t n = 0;
    for (const Keypoint3D& k : p.kp)
        if (k.present)
            c += k.p, ++n;
    if (n == 0)
        return std::nullopt;
    return Eigen::Vector3d(c / double(n));
}

// For each person, the index of its previous person (SIZE_MAX: none): pairs
// within the gate in order of centre distance (ties by index), each at most once.
std::vector<size_t> match_previous(const std::vector<Person3D>& now, const SkeletonHistory& h, double dt) {
    std::vector<size_t> match(now.size(), SIZE_MAX);
    std::vector<std::tuple<double, size_t, size_t>> pairs;
    for (size_t a = 0; a < now.size(); ++a)
        for (size_t b = 0; b < h.persons.size(); ++b) {
            const auto ca = centre(now[a]), cb = centre(h.persons[b]);
            if (!ca || !cb)
                continue;
            const double d = (*ca - *cb).norm();
            if (d <= h.gate_m + h.speed_m_s * dt)
                pairs.emplace_back(d, a, b);
        }
    std::sort(pairs.begin(), pairs.end());
    std::vector<char> used(h.persons.size(), 0);
    for (const auto& [d, a, b] : pairs) {
        (void)d;
        if (match[a] == SIZE_MAX && !used[b])
            match[a] = b, used[b] = 1;
    }
    return match;
}

// A person's own limb bounds from its remembered lengths (REQ-PER-006): the
// median plus the tolerance where a limb has enough samples, else the
// configured bound.
std::vector<double> own_bounds(const std::vector<SkeletonLimb>& limbs, const SkeletonHistory& h,
                               const std::vector<std::vector<double>>& lengths) {
    std::vector<double> out;
    for (size_t k = 0; k < limbs.size(); ++k) {
        double b = limbs[k].max_m;
        if (k < lengths.size() && lengths[k].size() >= h.min_samples) {
            std::vector<double> v = lengths[k];
            std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
            b = std::min(b, v[v.size() / 2] + h.length_tolerance_m);
        }
        out.push_back(b);
    }
    return out;
}

// The lengths remembered after this frame: the matched person's, plus every
// limb of `p` whose two ends were kept and confident, the last max_samples.
std::vector<std::vector<double>> remembered_lengths(const Person3D& p, const std::vector<SkeletonLimb>& limbs,
                                                    const SkeletonHistory& h,
                                                    const std::vector<std::vector<double>>* before, double min_conf) {
    std::vector<std::vector<double>> out = before ? *before : std::vector<std::vector<double>>{};
    out.resize(limbs.size());
    for (size_t k = 0; k < limbs.size(); ++k) {
        const SkeletonLimb& l = limbs[k];
        if (!joins(p, l) || p.kp[l.a].confidence < min_conf || p.kp[l.b].confidence < min_conf)
            continue;
        out[k].push_back((p.kp[l.a].p - p.kp[l.b].p).norm());
        if (out[k].size() > h.max_samples)
            out[k].erase(out[k].begin());
    }
    return out;
}
}  // namespace

std::vector<Person3D> lift_frame(const Session& s, const Frame2D& f2d, const DepthImage& depth,
                                 SkeletonHistory* history, double t, const std::vector<RobotCapsule>* robot) {
    if (depth.width != s.intrinsics.width || depth.height != s.intrinsics.height)
        throw CameraError(f2d.file + ": depth image " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height) + " does not match the intrinsics " +
                          std::to_string(s.intrinsics.width) + "x" + std::to_string(s.intrinsics.height) +
                          " (depth must be aligned to colour)");
    std::optional<RobotPixels> mask;
    if (robot != nullptr)
        mask.emplace(s.intrinsics, s.calibration, *robot, s.lift.robot_margin_m);
    std::vector<Person3D> out;
    for (const Person2D& p : f2d.people)
        out.push_back(lift_person(s, p, depth, mask ? &*mask : nullptr));
    if (s.lift.skeleton_slack_m < 0)
        return out;
    const std::vector<SkeletonLimb> limbs = skeleton_limbs(s.model);
    const bool remember =
        history != nullptr && history->have && t >= history->t && t - history->t <= history->max_gap_s;
    const double dt = remember ? t - history->t : 0.0;
    const std::vector<size_t> match =
        remember ? match_previous(out, *history, dt) : std::vector<size_t>(out.size(), SIZE_MAX);
    std::vector<std::vector<std::vector<double>>> lengths;
    for (size_t a = 0; a < out.size(); ++a) {
        const bool matched = match[a] != SIZE_MAX && match[a] < history->lengths.size();
        const Person3D* prev = match[a] == SIZE_MAX ? nullptr : &history->persons[match[a]];
        const std::vector<std::vector<double>>* before = matched ? &history->lengths[match[a]] : nullptr;
        const std::vector<double> own = before ? own_bounds(limbs, *history, *before) : std::vector<double>{};
        skeleton_check(out[a], limbs, s.lift.skeleton_slack_m, s.lift.skeleton_min_confidence, prev,
                       history ? history->speed_m_s * dt + s.lift.skeleton_slack_m : 0.0, before ? &own : nullptr);
        if (history != nullptr)
            lengths.push_back(remembered_lengths(out[a], limbs, *history, before, s.lift.skeleton_min_confidence));
    }
    if (history != nullptr) {
        history->have = true;
        history->t = t;
        history->persons = out;
        history->lengths = std::move(lengths);
    }
    return out;
}

}  // namespace ssm::perception
