// Implements: REQ-CLI-006, REQ-CMP-003
// SPDX-License-Identifier: Apache-2.0
#include "ssm/verify/verify.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <ostream>
#include <sstream>

#include "ssm/json/strict.hpp"
#include "ssm/reference/reference_model.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/scene.hpp"
#include "ssm/sim/splitmix.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace ssm::verify {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int64_t kNow = 1'000'000'000;

struct Scene {
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_robot_input> r = std::make_unique<ssm_robot_input>();
    size_t valid = 0;
};

// Robot keypoints from the chain at random joint values within the limits
// (or in a 1 m cube without a chain).
void robot_keypoints(const config::CellConfig& cc, sim::SplitMix64& g, ssm_robot_input& r) {
    if (cc.chain) {
        std::vector<double> q(cc.chain->n_joints);
        for (uint32_t k = 0; k < cc.chain->n_joints; ++k)
            q[k] = cc.chain->joints[k].lower + g.uniform() * (cc.chain->joints[k].upper - cc.chain->joints[k].lower);
        if (ssm_chain_forward(cc.chain.get(), q.data(), q.size(), r.kp, SSM_MAX_ROBOT_KEYPOINTS) != SSM_OK)
            throw std::runtime_error("verify: the kernel refuses the configured chain");
    } else {
        for (uint32_t j = 0; j < cc.kernel->n_robot; ++j)
            r.kp[j] = {g.uniform() - 0.5, g.uniform() - 0.5, g.uniform() - 0.5};
    }
}

// Beyond the largest reduced-speed threshold plus the longest skeleton path.
double clear_distance(const ssm_config& c) {
    double far = 0.0;
    for (uint32_t i = 0; i < c.n_human; ++i)
        for (uint32_t j = 0; j < c.n_robot; ++j)
            far = std::max(far, double(ref::s_d_red(c, i, j)));
    double path = 0.0;
    for (uint32_t k = 0; k < c.n_limbs; ++k)
        path += c.limbs[k].max_length_m;
    return far + (path + 0.2);  // as far += path + 0.2
}

// Random persons: one or two keypoints of the scene near the threshold of a
// random pair (where a wrong comparison shows), the others clear of every
// threshold, a few missing or below the confidence threshold; robot keypoints
// from the chain at random joint values (or in a 1 m cube without a chain).
Scene make_scene(const config::CellConfig& cc, sim::SplitMix64& g) {
    const ssm_config& c = *cc.kernel;
    Scene s;
    std::memset(s.h.get(), 0, sizeof(ssm_human_input));
    std::memset(s.r.get(), 0, sizeof(ssm_robot_input));
    s.h->struct_size = sizeof(ssm_human_input);
    s.r->struct_size = sizeof(ssm_robot_input);
    s.h->capture_ns = s.r->capture_ns = kNow;
    s.r->n_keypoints = c.n_robot;
    robot_keypoints(cc, g, *s.r);
    s.h->n_persons = uint32_t(1 + g.next() % 3);
    // Clear of everything: beyond the largest reduced-speed threshold (plus
    // the longest skeleton path, for keypoints that end up missing).
    const double far = clear_distance(c);
    Eigen::Vector3d centre(0, 0, 0);
    for (uint32_t j = 0; j < c.n_robot; ++j)
        centre += Eigen::Vector3d(s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m);
    centre /= double(c.n_robot);
    double reach = 0.0;
    for (uint32_t j = 0; j < c.n_robot; ++j)
        reach = std::max(reach, (Eigen::Vector3d(s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m) - centre).norm());
    auto unit = [&]() {
        // One declaration per draw: the order of function arguments is unspecified.
        const double x = g.normal(), y = g.normal(), z = g.normal();
        const Eigen::Vector3d d(x, y, z);
        return Eigen::Vector3d(d / (d.norm() + 1e-12));
    };
    for (uint32_t p = 0; p < s.h->n_persons; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) {
            ssm_human_keypoint& k = s.h->persons[p].kp[i];
            const double dist = far + reach + g.uniform();
            const Eigen::Vector3d at = centre + dist * unit();
            k.p = {at.x(), at.y(), at.z()};
            k.valid = g.uniform() < 0.97 ? 1u : 0u;
            k.confidence = c.min_confidence + (1.0 - c.min_confidence) * g.uniform();
            if (g.uniform() < 0.02)
                k.confidence = c.min_confidence * g.uniform();  // below the threshold: missing
            s.valid += k.valid;
        }
    const int near = 1 + int(g.next() % 2);
    for (int q = 0; q < near; ++q) {
        const uint32_t p = uint32_t(g.next() % s.h->n_persons), i = uint32_t(g.next() % c.n_human),
                       j = uint32_t(g.next() % c.n_robot);
        const bool red = (g.next() & 1u) != 0u;
        const double thr = double(red ? ref::s_d_red(c, i, j) : ref::s_d(c, i, j));
        const double d = std::max(0.0, thr + 0.03 * g.normal());
        const Eigen::Vector3d at = Eigen::Vector3d(s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m) + d * unit();
        ssm_human_keypoint& k = s.h->persons[p].kp[i];
        k.p = {at.x(), at.y(), at.z()};
        s.valid += k.valid == 0u;
        k.valid = 1u;
        k.confidence = 1.0;
    }
    return s;
}

std::string frame_line(const config::CellConfig& cc, const Scene& s) {
    nlohmann::json f = {{"t", 1.0}, {"persons", nlohmann::json::array()}};
    for (uint32_t p = 0; p < s.h->n_persons; ++p) {
        nlohmann::json kp = nlohmann::json::object();
        for (uint32_t i = 0; i < cc.kernel->n_human; ++i) {
            const ssm_human_keypoint& k = s.h->persons[p].kp[i];
            if (k.valid)
                kp[cc.human[i]] = {k.p.x_m, k.p.y_m, k.p.z_m, k.confidence};
        }
        f["persons"].push_back({{"keypoints", kp}});
    }
    nlohmann::json r = nlohmann::json::object();
    for (uint32_t j = 0; j < cc.kernel->n_robot; ++j)
        r[cc.robot[j]] = {s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m};
    f["robot"] = {{"keypoints", r}};
    return f.dump();
}

void report(std::ostream& progress, const std::string& name, size_t k, size_t n) {
    if (n >= 10 && (k + 1) % (n / 10) == 0)
        progress << "ssm verify: " << name << " " << (k + 1) << "/" << n << "\n";
}

}  // namespace

Outcome kernel_decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    static thread_local std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    ssm_config fresh = c;
    fresh.hysteresis_m = 0.0;  // the data mode does not depend on the resume policy
    fresh.hold_s = 0.0;
    if (ssm_monitor_init(mon.get(), &fresh, nullptr) != SSM_OK)
        throw std::runtime_error("verify: kernel refused the configuration");
    ssm_decision d;
    d.struct_size = sizeof d;
    if (ssm_monitor_step(mon.get(), &h, &r, kNow, &d) != SSM_OK)
        throw std::runtime_error("verify: kernel step failed");
    return {d.raw_mode, d.faults, d.speed_fraction};
}

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One case of check 1: the kernel's data decision against the reference's.
struct Compared {
    bool less_severe, differs, fault_differs;
    std::string text;
};
Compared compare_paper(const ssm_config& c, const Scene& s, const Outcome& got) {
    const ref::Result want = ref::decide(c, *s.h, *s.r);
    return {got.raw_mode > want.mode, got.raw_mode != want.mode && !want.near_boundary,
            (got.faults != 0u) != want.fault,
            std::string("kernel ") + ssm_mode_name(got.raw_mode) + ", reference " + ssm_mode_name(want.mode)};
}
// Under the iso15066 policy: the speed level (REQ-KER-071).
Compared compare_iso(const ssm_config& c, const Scene& s, const Outcome& got) {
    const ref::IsoLevel want = ref::decide_iso(c, *s.h, *s.r);
    const double top = double(c.n_speed_levels - 1u);
    const auto level = uint32_t(std::lround(got.speed_fraction * top));
    return {level > want.level, level != want.level && !want.near_boundary, (got.faults != 0u) != want.fault,
            "kernel speed level " + std::to_string(level) + ", reference " + std::to_string(want.level) + " of " +
                std::to_string(c.n_speed_levels - 1u)};
}

// 1. The decision of this build against the independent reference model.
CheckResult check_kernel_reference(const config::CellConfig& cc, size_t cases, uint64_t seed, const DecideFn& decide,
                                   std::ostream& progress) {
    const ssm_config& c = *cc.kernel;
    const auto t0 = Clock::now();
    CheckResult r{"kernel-reference", "PASS", cases, seed, "", "", 0};
    sim::SplitMix64 g(seed);
    size_t failures = 0, best_size = SIZE_MAX;
    for (size_t k = 0; k < cases; ++k) {
        const Scene s = make_scene(cc, g);
        const Outcome got = decide(c, *s.h, *s.r);
        const Compared cmp = c.speed_policy == SSM_SPEED_ISO15066 ? compare_iso(c, s, got) : compare_paper(c, s, got);
        if (cmp.less_severe || cmp.differs || cmp.fault_differs) {
            ++failures;
            if (s.valid < best_size) {
                best_size = s.valid;
                r.counterexample = frame_line(cc, s);
                r.message = std::string("case ") + std::to_string(k) + ": " + cmp.text +
                            (cmp.less_severe ? " (kernel LESS severe)" : "");
            }
        }
        report(progress, r.name, k, cases);
    }
    if (failures) {
        r.status = "FAIL";
        r.message = std::to_string(failures) + " of " + std::to_string(cases) + " cases differ; smallest: " + r.message;
    }
    r.seconds = since(t0);
    return r;
}

// 2. Fail-safe: a non-finite number anywhere gives STOP with a fault.
CheckResult check_fail_safe(const config::CellConfig& cc, size_t cases, uint64_t seed, const DecideFn& decide,
                            std::ostream& progress) {
    const ssm_config& c = *cc.kernel;
    const auto t0 = Clock::now();
    CheckResult r{"fail-safe-nonfinite", "PASS", cases, seed + 1, "", "", 0};
    sim::SplitMix64 g(seed + 1);
    size_t failures = 0;
    for (size_t k = 0; k < cases; ++k) {
        Scene s = make_scene(cc, g);
        double* slots[4];
        ssm_human_keypoint& hk = s.h->persons[g.next() % s.h->n_persons].kp[g.next() % c.n_human];
        ssm_vec3& rk = s.r->kp[g.next() % c.n_robot];
        if (g.next() & 1u) {
            slots[0] = &hk.p.x_m;
            slots[1] = &hk.p.y_m;
            slots[2] = &hk.p.z_m;
            slots[3] = &hk.confidence;
        } else {
            slots[0] = &rk.x_m;
            slots[1] = &rk.y_m;
            slots[2] = &rk.z_m;
            slots[3] = &rk.x_m;
        }
        *slots[g.next() % 4] =
            (g.next() & 1u) ? std::numeric_limits<double>::quiet_NaN() : -std::numeric_limits<double>::infinity();
        const Outcome got = decide(c, *s.h, *s.r);
        if (got.raw_mode != SSM_MODE_STOP || (got.faults & SSM_FAULT_NONFINITE) == 0u) {
            ++failures;
            r.message = "case " + std::to_string(k) + ": a non-finite input gave " + ssm_mode_name(got.raw_mode);
        }
        report(progress, r.name, k, cases);
    }
    if (failures)
        r.status = "FAIL";
    r.seconds = since(t0);
    return r;
}

// Joint values drawn uniformly within the chain's limits.
std::vector<double> random_joints(const ssm_chain& chain, sim::SplitMix64& g) {
    std::vector<double> q(chain.n_joints);
    for (uint32_t j = 0; j < chain.n_joints; ++j)
        q[j] = chain.joints[j].lower + g.uniform() * (chain.joints[j].upper - chain.joints[j].lower);
    return q;
}

// 3. The kernel's forward kinematics against the Eigen reference.
CheckResult check_fk(const config::CellConfig& cc, size_t cases, uint64_t seed) {
    CheckResult r{"kernel-fk", "SKIP", 0, seed + 2, "no kinematic chain in the configuration", "", 0};
    if (!cc.chain)
        return r;
    const auto t0 = Clock::now();
    r.status = "PASS";
    r.cases = cases;
    r.message.clear();
    sim::SplitMix64 g(seed + 2);
    double worst = 0;
    for (size_t k = 0; k < cases; ++k) {
        const std::vector<double> q = random_joints(*cc.chain, g);
        std::vector<ssm_vec3> got(cc.chain->n_keypoints);
        if (ssm_chain_forward(cc.chain.get(), q.data(), q.size(), got.data(), got.size()) != SSM_OK) {
            r.status = "FAIL";
            break;
        }
        const auto want = robots::forward_eigen(*cc.chain, q);
        for (size_t j = 0; j < got.size(); ++j)
            worst = std::max(worst, (Eigen::Vector3d(got[j].x_m, got[j].y_m, got[j].z_m) - want[j]).norm());
    }
    if (worst > 1e-9)
        r.status = "FAIL";
    char b[96];
    std::snprintf(b, sizeof b, "largest difference %.2e m (tolerance 1e-9 m)", worst);
    r.message = b;
    r.seconds = since(t0);
    return r;
}

// 4. ISO/TS 15066: the kernel's thresholds are those the parameters give.
CheckResult check_iso(const config::CellConfig& cc) {
    const ssm_config& c = *cc.kernel;
    CheckResult r{"iso15066-thresholds", "SKIP", 0, 0, "S_p and S_p_red are given directly", "", 0};
    if (!cc.iso_params)
        return r;
    const config::IsoResult again = config::derive_iso15066(*cc.iso_params);
    r.cases = 1;
    r.status = again.s_p_m == c.s_p_m && again.s_p_red_m == c.s_p_red_m ? "PASS" : "FAIL";
    r.message = "S_p " + std::to_string(c.s_p_m) + " m, S_p_red " + std::to_string(c.s_p_red_m) +
                " m; from the parameters " + std::to_string(again.s_p_m) + " m, " + std::to_string(again.s_p_red_m) +
                " m";
    return r;
}

// "NAME=VALUE, ..." of a joint configuration, for a counterexample.
std::string joint_text(const std::vector<std::string>& names, const std::vector<double>& q) {
    std::string qs;
    for (size_t j = 0; j < q.size(); ++j) {
        char b[64];
        std::snprintf(b, sizeof b, "%s%s=%.4f", j ? ", " : "", names[j].c_str(), q[j]);
        qs += b;
    }
    return qs;
}

// 5. Compensation coverage (paper Section III-D): at random poses every
// sampled point of the human body model (COCO-18 cells) and of the robot
// geometry (the built-in Nao chains, or a URDF cell's collision geometry)
// lies within its coefficient of some keypoint. Coarse surface and volume
// samples plus random points inside.
class CoverageCheck {
public:
    CoverageCheck(const config::CellConfig& cc, size_t cases, uint64_t seed, std::ostream& progress)
        : cc_(cc),
          c_(*cc.kernel),
          seed_(seed),
          progress_(progress),
          g_(seed + 3),
          poses_(std::max<size_t>(1, std::min<size_t>(cases, 300))) {}

    CheckResult run() {
        const auto t0 = Clock::now();
        human();
        sim::Body probe;
        if (cc_.chain && !cc_.urdf &&
            sim::nao_chain_body(cc_.chain_name, std::vector<Eigen::Vector3d>(cc_.robot.size(), Eigen::Vector3d::Zero()),
                                probe)) {
            nao_robot();
        } else if (cc_.urdf) {
            urdf_robot();
        } else {
            skipped_.push_back("no geometry for this robot in the repository");
        }
        CheckResult r = result();
        r.seconds = since(t0);
        return r;
    }

private:
    // One body point: when it is the worst so far, remember it with the
    // nearest keypoint as the counterexample ("WHAT: point (x) m WHERE is ...").
    void consider(const Eigen::Vector3d& x, const std::vector<Eigen::Vector3d>& kps, const std::vector<double>& coef,
                  const std::vector<std::string>& kp_names, const std::function<std::string()>& what,
                  const std::string& where) {
        const double e = sim::coverage_excess(x, kps, coef);
        if (e <= worst_)
            return;
        worst_ = e;
        size_t near = 0;
        for (size_t k = 1; k < kps.size(); ++k)
            if ((x - kps[k]).norm() < (x - kps[near]).norm())
                near = k;
        char t[400];
        std::snprintf(t, sizeof t,
                      "point (%.4f, %.4f, %.4f) m %s is %.4f m from its nearest keypoint %s, whose coefficient is "
                      "%.4f m; no keypoint covers it (short by %.4f m)",
                      x.x(), x.y(), x.z(), where.c_str(), (x - kps[near]).norm(), kp_names[near].c_str(), coef[near],
                      e);
        worst_text_ = what() + ": " + t;
    }

    // Every capsule of a body: its surface samples and 20 random tries inside.
    void check_body(const sim::Body& b, const std::vector<double>& coef, const std::string& what,
                    const std::vector<std::string>& kp_names) {
        for (const sim::Part& part : b.parts) {
            double delta = 0;
            std::vector<Eigen::Vector3d> pts = sim::sample_capsule(part.c, dens_, delta);
            for (int n = 0; n < 20; ++n) {  // random points inside
                const double x = 2 * g_.uniform() - 1, y = 2 * g_.uniform() - 1, z = 2 * g_.uniform() - 1;
                const Eigen::Vector3d off(x, y, z);
                if (off.norm() <= 1) {
                    const double w = g_.uniform();
                    pts.push_back(part.c.a + w * (part.c.b - part.c.a) + part.c.r * off);
                }
            }
            for (const Eigen::Vector3d& x : pts)
                consider(
                    x, b.keypoints, coef, kp_names, [&] { return what; }, "on " + part.name);
        }
    }

    // Human: the default capsule body at poses of the simulator's random approaches.
    void human() {
        if (cc_.keypoint_set != "COCO18") {
            skipped_.push_back("the human body model is COCO-18 only (this cell: " + cc_.keypoint_set + ")");
            return;
        }
        std::vector<double> coef;
        for (const std::string& n : sim::coco18_names())
            coef.push_back(c_.h_compen_m[cc_.human_index(n)]);
        for (size_t k = 0; k < poses_; ++k) {
            const uint64_t sd = g_.next() % 1000000;
            const sim::Script sc = sim::random_script(sd);
            const double t = g_.uniform() * sc.duration;
            char what[96];
            std::snprintf(what, sizeof what, "human body model at pose random:%llu t=%.3f s", (unsigned long long)sd,
                          t);
            check_body(sim::human_body(sim::HumanDims{}, sim::pose_at(sc, t), sc.floor_z), coef, what,
                       sim::coco18_names());
            report(progress_, "compensation-coverage (human)", k, poses_);
        }
        checked_.push_back("human body model (" + std::to_string(poses_) + " poses)");
    }

    // Robot: the repository's geometry of the built-in Nao arms.
    void nao_robot() {
        const std::vector<double> coef(c_.r_compen_m, c_.r_compen_m + c_.n_robot);
        for (size_t k = 0; k < poses_; ++k) {
            const std::vector<double> q = random_joints(*cc_.chain, g_);
            sim::Body body;
            sim::nao_chain_body(cc_.chain_name, robots::forward_eigen(*cc_.chain, q), body);
            check_body(body, coef, cc_.chain_name + " at " + joint_text(cc_.joint_names, q), cc_.robot);
            report(progress_, "compensation-coverage (robot)", k, poses_);
        }
        checked_.push_back(cc_.chain_name + " geometry (" + std::to_string(poses_) + " joint configurations)");
    }

    // URDF: the collision geometry of every moving link (REQ-CMP-004),
    // coarse samples of the surfaces and insides, in the base frame.
    void urdf_robot() {
        sim::RobotGeometry geo;
        try {
            geo = sim::load_robot_geometry(cc_.urdf->file, cc_.urdf->base_link, dens_);
        } catch (const std::exception& e) {
            // Geometry that cannot be read cannot be vouched for: a failure, not a skip.
            unreadable_ = std::string("the robot's collision geometry cannot be read: ") + e.what();
        }
        const std::vector<double> coef(c_.r_compen_m, c_.r_compen_m + c_.n_robot);
        uint64_t st = seed_ + 5;
        for (size_t k = 0; unreadable_.empty() && k < poses_; ++k) {
            const std::vector<double> q = sim::draw_joints(geo, st, k == 0);
            const auto T = geo.link_poses(q);
            const std::vector<Eigen::Vector3d> kp = sim::keypoint_positions(T, cc_.urdf->specs);
            auto at_q = [&] { return "URDF robot at " + joint_text(geo.joints, q); };
            for (const sim::LinkGeometry& lg : geo.links) {
                const Eigen::Isometry3d& L = T.at(lg.link);
                const std::string where = "(base frame) of link " + lg.link;
                for (const Eigen::Vector3d& x0 : lg.samples)
                    consider(L * x0, kp, coef, cc_.robot, at_q, where);
            }
            report(progress_, "compensation-coverage (robot)", k, poses_);
        }
        checked_.push_back("URDF collision geometry of " + std::to_string(geo.links.size()) + " moving links (" +
                           std::to_string(poses_) + " joint configurations)");
        if (!geo.static_links.empty()) {
            std::string sl;
            for (const auto& l : geo.static_links)
                sl += (sl.empty() ? "" : ", ") + l;
            skipped_.push_back("static links " + sl + " (fixed to the base)");
        }
    }

    CheckResult result() const {
        CheckResult r{"compensation-coverage", "SKIP", 0, seed_ + 3, "", "", 0};
        if (!unreadable_.empty()) {
            r.status = "FAIL";
            r.message = unreadable_;
            r.counterexample = unreadable_;
        } else if (!checked_.empty()) {
            r.status = worst_ > 1e-9 ? "FAIL" : "PASS";
            r.cases = poses_ * checked_.size();
            std::string m;
            for (const auto& x : checked_)
                m += (m.empty() ? "" : "; ") + x;
            char b[96];
            std::snprintf(b, sizeof b, "; worst point %.4f m %s its cover", std::abs(worst_),
                          worst_ > 0 ? "outside" : "inside");
            r.message = "checked " + m + b;
            for (const auto& x : skipped_)
                r.message += "; not checked: " + x;
            if (worst_ > 1e-9)
                r.counterexample = worst_text_;
        } else {
            for (const auto& x : skipped_)
                r.message += (r.message.empty() ? "" : "; ") + x;
        }
        return r;
    }

    const config::CellConfig& cc_;
    const ssm_config& c_;
    const uint64_t seed_;
    std::ostream& progress_;
    sim::SplitMix64 g_;
    const size_t poses_;
    const sim::Density dens_ = sim::density_named("coarse");
    std::vector<std::string> checked_, skipped_;
    double worst_ = -1e300;
    std::string worst_text_, unreadable_;
};

}  // namespace

std::vector<CheckResult> run_verify(const config::CellConfig& cc, size_t cases, uint64_t seed, const DecideFn& decide,
                                    std::ostream& progress) {
    return {check_kernel_reference(cc, cases, seed, decide, progress),
            check_fail_safe(cc, cases, seed, decide, progress), check_fk(cc, cases, seed), check_iso(cc),
            CoverageCheck(cc, cases, seed, progress).run()};
}

std::string junit_xml(const std::vector<CheckResult>& results, const std::string& config,
                      const std::string& config_hash) {
    using ssm::json::xml_text;
    size_t fail = 0, skip = 0;
    for (const auto& r : results) {
        fail += r.status == "FAIL";
        skip += r.status == "SKIP";
    }
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"ssm verify\" tests=\"" << results.size()
      << "\" failures=\"" << fail << "\" skipped=\"" << skip << "\">\n";
    if (!config_hash.empty())
        x << "  <properties><property name=\"config\" value=\"" << xml_text(config)
          << "\"/><property name=\"config_hash\" value=\"" << xml_text(config_hash) << "\"/></properties>\n";
    for (const auto& r : results) {
        x << "  <testcase classname=\"ssm.verify\" name=\"" << xml_text(r.name) << "\" time=\"" << r.seconds << "\">\n";
        x << "    <properties><property name=\"cases\" value=\"" << r.cases << "\"/><property name=\"seed\" value=\""
          << r.seed << "\"/></properties>\n";
        if (r.status == "FAIL")
            x << "    <failure message=\"" << xml_text(r.message) << "\">" << xml_text(r.counterexample)
              << "</failure>\n";
        else if (r.status == "SKIP")
            x << "    <skipped message=\"" << xml_text(r.message) << "\"/>\n";
        x << "  </testcase>\n";
    }
    x << "</testsuite>\n";
    return x.str();
}

}  // namespace ssm::verify
