// Implements: REQ-CLI-006, REQ-CMP-003
// SPDX-License-Identifier: Apache-2.0
#include "verify.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <ostream>
#include <random>
#include <sstream>

#include "ssm/reference/reference_model.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/scene.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace ssm::cli {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int64_t kNow = 1'000'000'000;

struct Scene {
    std::unique_ptr<ssm_human_input> h = std::make_unique<ssm_human_input>();
    std::unique_ptr<ssm_robot_input> r = std::make_unique<ssm_robot_input>();
    size_t valid = 0;
};

// Random persons: one or two keypoints of the scene near the threshold of a
// random pair (where a wrong comparison shows), the others clear of every
// threshold, a few missing or below the confidence threshold; robot keypoints
// from the chain at random joint values (or in a 1 m cube without a chain).
Scene make_scene(const config::CellConfig& cc, std::mt19937_64& g) {
    const ssm_config& c = *cc.kernel;
    Scene s;
    std::memset(s.h.get(), 0, sizeof(ssm_human_input));
    std::memset(s.r.get(), 0, sizeof(ssm_robot_input));
    s.h->struct_size = sizeof(ssm_human_input);
    s.r->struct_size = sizeof(ssm_robot_input);
    s.h->capture_ns = s.r->capture_ns = kNow;
    s.r->n_keypoints = c.n_robot;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (cc.chain) {
        std::vector<double> q(cc.chain->n_joints);
        for (uint32_t k = 0; k < cc.chain->n_joints; ++k)
            q[k] = cc.chain->joints[k].lower + u(g) * (cc.chain->joints[k].upper - cc.chain->joints[k].lower);
        if (ssm_chain_forward(cc.chain.get(), q.data(), q.size(), s.r->kp, SSM_MAX_ROBOT_KEYPOINTS) != SSM_OK)
            throw std::runtime_error("verify: the kernel refuses the configured chain");
    } else {
        for (uint32_t j = 0; j < c.n_robot; ++j) s.r->kp[j] = {u(g) - 0.5, u(g) - 0.5, u(g) - 0.5};
    }
    s.h->n_persons = uint32_t(1 + g() % 3);
    std::normal_distribution<double> n(0.0, 1.0);
    // Clear of everything: beyond the largest reduced-speed threshold (plus
    // the longest skeleton path, for keypoints that end up missing).
    double far = 0.0;
    for (uint32_t i = 0; i < c.n_human; ++i)
        for (uint32_t j = 0; j < c.n_robot; ++j) far = std::max(far, double(ref::s_d_red(c, i, j)));
    double path = 0.0;
    for (uint32_t k = 0; k < c.n_limbs; ++k) path += c.limbs[k].max_length_m;
    far += path + 0.2;
    Eigen::Vector3d centre(0, 0, 0);
    for (uint32_t j = 0; j < c.n_robot; ++j) centre += Eigen::Vector3d(s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m);
    centre /= double(c.n_robot);
    double reach = 0.0;
    for (uint32_t j = 0; j < c.n_robot; ++j)
        reach = std::max(reach, (Eigen::Vector3d(s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m) - centre).norm());
    auto unit = [&]() {
        Eigen::Vector3d d(n(g), n(g), n(g));
        return Eigen::Vector3d(d / (d.norm() + 1e-12));
    };
    for (uint32_t p = 0; p < s.h->n_persons; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) {
            ssm_human_keypoint& k = s.h->persons[p].kp[i];
            const Eigen::Vector3d at = centre + (far + reach + u(g)) * unit();
            k.p = {at.x(), at.y(), at.z()};
            k.valid = u(g) < 0.97 ? 1u : 0u;
            k.confidence = c.min_confidence + (1.0 - c.min_confidence) * u(g);
            if (u(g) < 0.02) k.confidence = c.min_confidence * u(g);  // below the threshold: missing
            s.valid += k.valid;
        }
    const int near = 1 + int(g() % 2);
    for (int q = 0; q < near; ++q) {
        const uint32_t p = uint32_t(g() % s.h->n_persons), i = uint32_t(g() % c.n_human), j = uint32_t(g() % c.n_robot);
        const bool red = (g() & 1u) != 0u;
        const double thr = double(red ? ref::s_d_red(c, i, j) : ref::s_d(c, i, j));
        const double d = std::max(0.0, thr + 0.03 * n(g));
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
            if (k.valid) kp[cc.human[i]] = {k.p.x_m, k.p.y_m, k.p.z_m, k.confidence};
        }
        f["persons"].push_back({{"keypoints", kp}});
    }
    nlohmann::json r = nlohmann::json::object();
    for (uint32_t j = 0; j < cc.kernel->n_robot; ++j) r[cc.robot[j]] = {s.r->kp[j].x_m, s.r->kp[j].y_m, s.r->kp[j].z_m};
    f["robot"] = {{"keypoints", r}};
    return f.dump();
}

void report(std::ostream& progress, const std::string& name, size_t k, size_t n) {
    if (n >= 10 && (k + 1) % (n / 10) == 0) progress << "ssm verify: " << name << " " << (k + 1) << "/" << n << "\n";
}

}  // namespace

Outcome kernel_decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    static thread_local std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    ssm_config fresh = c;
    fresh.hysteresis_m = 0.0;  // the data mode does not depend on the resume policy
    fresh.hold_s = 0.0;
    if (ssm_monitor_init(mon.get(), &fresh, nullptr) != SSM_OK) throw std::runtime_error("verify: kernel refused the configuration");
    ssm_decision d;
    d.struct_size = sizeof d;
    if (ssm_monitor_step(mon.get(), &h, &r, kNow, &d) != SSM_OK) throw std::runtime_error("verify: kernel step failed");
    return {d.raw_mode, d.faults};
}

std::vector<CheckResult> run_verify(const config::CellConfig& cc, size_t cases, uint64_t seed, const DecideFn& decide,
                                    std::ostream& progress) {
    std::vector<CheckResult> out;
    const ssm_config& c = *cc.kernel;
    // 1. The decision of this build against the independent reference model.
    {
        const auto t0 = Clock::now();
        CheckResult r{"kernel-reference", "PASS", cases, seed, "", "", 0};
        std::mt19937_64 g(seed);
        size_t failures = 0, best_size = SIZE_MAX;
        for (size_t k = 0; k < cases; ++k) {
            const Scene s = make_scene(cc, g);
            const ref::Result want = ref::decide(c, *s.h, *s.r);
            const Outcome got = decide(c, *s.h, *s.r);
            const bool less_severe = got.raw_mode > want.mode;
            const bool differs = got.raw_mode != want.mode && !want.near_boundary;
            const bool fault_differs = (got.faults != 0u) != want.fault;
            if (less_severe || differs || fault_differs) {
                ++failures;
                if (s.valid < best_size) {
                    best_size = s.valid;
                    r.counterexample = frame_line(cc, s);
                    r.message = std::string("case ") + std::to_string(k) + ": kernel " + ssm_mode_name(got.raw_mode) +
                                ", reference " + ssm_mode_name(want.mode) + (less_severe ? " (kernel LESS severe)" : "");
                }
            }
            report(progress, r.name, k, cases);
        }
        if (failures) {
            r.status = "FAIL";
            r.message = std::to_string(failures) + " of " + std::to_string(cases) + " cases differ; smallest: " + r.message;
        }
        r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        out.push_back(r);
    }
    // 2. Fail-safe: a non-finite number anywhere gives STOP with a fault.
    {
        const auto t0 = Clock::now();
        CheckResult r{"fail-safe-nonfinite", "PASS", cases, seed + 1, "", "", 0};
        std::mt19937_64 g(seed + 1);
        size_t failures = 0;
        for (size_t k = 0; k < cases; ++k) {
            Scene s = make_scene(cc, g);
            double* slots[4];
            ssm_human_keypoint& hk = s.h->persons[g() % s.h->n_persons].kp[g() % c.n_human];
            ssm_vec3& rk = s.r->kp[g() % c.n_robot];
            if (g() & 1u) {
                slots[0] = &hk.p.x_m; slots[1] = &hk.p.y_m; slots[2] = &hk.p.z_m; slots[3] = &hk.confidence;
            } else {
                slots[0] = &rk.x_m; slots[1] = &rk.y_m; slots[2] = &rk.z_m; slots[3] = &rk.x_m;
            }
            *slots[g() % 4] = (g() & 1u) ? std::numeric_limits<double>::quiet_NaN() : -std::numeric_limits<double>::infinity();
            const Outcome got = decide(c, *s.h, *s.r);
            if (got.raw_mode != SSM_MODE_STOP || (got.faults & SSM_FAULT_NONFINITE) == 0u) {
                ++failures;
                r.message = "case " + std::to_string(k) + ": a non-finite input gave " + ssm_mode_name(got.raw_mode);
            }
            report(progress, r.name, k, cases);
        }
        if (failures) r.status = "FAIL";
        r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        out.push_back(r);
    }
    // 3. The kernel's forward kinematics against the Eigen reference.
    {
        CheckResult r{"kernel-fk", "SKIP", 0, seed + 2, "no kinematic chain in the configuration", "", 0};
        if (cc.chain) {
            const auto t0 = Clock::now();
            r.status = "PASS";
            r.cases = cases;
            r.message.clear();
            std::mt19937_64 g(seed + 2);
            std::uniform_real_distribution<double> u(0.0, 1.0);
            double worst = 0;
            for (size_t k = 0; k < cases; ++k) {
                std::vector<double> q(cc.chain->n_joints);
                for (uint32_t j = 0; j < cc.chain->n_joints; ++j)
                    q[j] = cc.chain->joints[j].lower + u(g) * (cc.chain->joints[j].upper - cc.chain->joints[j].lower);
                std::vector<ssm_vec3> got(cc.chain->n_keypoints);
                if (ssm_chain_forward(cc.chain.get(), q.data(), q.size(), got.data(), got.size()) != SSM_OK) {
                    r.status = "FAIL";
                    break;
                }
                const auto want = robots::forward_eigen(*cc.chain, q);
                for (size_t j = 0; j < got.size(); ++j)
                    worst = std::max(worst, (Eigen::Vector3d(got[j].x_m, got[j].y_m, got[j].z_m) - want[j]).norm());
            }
            if (worst > 1e-9) r.status = "FAIL";
            char b[96];
            std::snprintf(b, sizeof b, "largest difference %.2e m (tolerance 1e-9 m)", worst);
            r.message = b;
            r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        }
        out.push_back(r);
    }
    // 4. ISO/TS 15066: the kernel's thresholds are those the parameters give.
    {
        CheckResult r{"iso15066-thresholds", "SKIP", 0, 0, "S_p and S_p_red are given directly", "", 0};
        if (cc.iso_params) {
            const config::IsoResult again = config::derive_iso15066(*cc.iso_params);
            r.cases = 1;
            r.status = again.s_p_m == c.s_p_m && again.s_p_red_m == c.s_p_red_m ? "PASS" : "FAIL";
            r.message = "S_p " + std::to_string(c.s_p_m) + " m, S_p_red " + std::to_string(c.s_p_red_m) + " m; from the parameters " +
                        std::to_string(again.s_p_m) + " m, " + std::to_string(again.s_p_red_m) + " m";
        }
        out.push_back(r);
    }
    // 5. Compensation coverage (paper Section III-D): at random poses every
    // sampled point of the human body model (COCO-18 cells) and of the robot
    // geometry (the built-in Nao chains, or a URDF cell's collision geometry) lies within its coefficient of some
    // keypoint. Coarse surface and volume samples plus random points inside.
    {
        const auto t0 = Clock::now();
        CheckResult r{"compensation-coverage", "SKIP", 0, seed + 3, "", "", 0};
        std::vector<std::string> checked, skipped;
        double worst = -1e300;
        std::string worst_text, unreadable;
        const sim::Density dens = sim::density_named("coarse");
        std::mt19937_64 g(seed + 3);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const size_t poses = std::max<size_t>(1, std::min<size_t>(cases, 300));
        // One body point: when it is the worst so far, remember it with the
        // nearest keypoint as the counterexample ("WHAT: point (x) m WHERE is ...").
        auto consider = [&](const Eigen::Vector3d& x, const std::vector<Eigen::Vector3d>& kps, const std::vector<double>& coef,
                            const std::vector<std::string>& kp_names, const std::function<std::string()>& what,
                            const std::string& where) {
            const double e = sim::coverage_excess(x, kps, coef);
            if (e <= worst) return;
            worst = e;
            size_t near = 0;
            for (size_t k = 1; k < kps.size(); ++k)
                if ((x - kps[k]).norm() < (x - kps[near]).norm()) near = k;
            char t[400];
            std::snprintf(t, sizeof t,
                          "point (%.4f, %.4f, %.4f) m %s is %.4f m from its nearest keypoint %s, whose coefficient is "
                          "%.4f m; no keypoint covers it (short by %.4f m)",
                          x.x(), x.y(), x.z(), where.c_str(), (x - kps[near]).norm(), kp_names[near].c_str(), coef[near], e);
            worst_text = what() + ": " + t;
        };
        auto check_body = [&](const sim::Body& b, const std::vector<double>& coef, const std::string& what,
                              const std::vector<std::string>& kp_names) {
            for (const sim::Part& part : b.parts) {
                double delta = 0;
                std::vector<Eigen::Vector3d> pts = sim::sample_capsule(part.c, dens, delta);
                for (int n = 0; n < 20; ++n) {  // random points inside
                    Eigen::Vector3d off(2 * u(g) - 1, 2 * u(g) - 1, 2 * u(g) - 1);
                    if (off.norm() <= 1) pts.push_back(part.c.a + u(g) * (part.c.b - part.c.a) + part.c.r * off);
                }
                for (const Eigen::Vector3d& x : pts) consider(x, b.keypoints, coef, kp_names, [&] { return what; }, "on " + part.name);
            }
        };
        // Human: the default capsule body at poses of the simulator's random approaches.
        if (cc.keypoint_set == "COCO18") {
            std::vector<double> coef;
            for (const std::string& n : sim::coco18_names()) coef.push_back(c.h_compen_m[cc.human_index(n)]);
            for (size_t k = 0; k < poses; ++k) {
                const uint64_t sd = g() % 1000000;
                const sim::Script sc = sim::random_script(sd);
                const double t = u(g) * sc.duration;
                char what[96];
                std::snprintf(what, sizeof what, "human body model at pose random:%llu t=%.3f s", (unsigned long long)sd, t);
                check_body(sim::human_body(sim::HumanDims{}, sim::pose_at(sc, t), sc.floor_z), coef, what, sim::coco18_names());
                report(progress, "compensation-coverage (human)", k, poses);
            }
            checked.push_back("human body model (" + std::to_string(poses) + " poses)");
        } else {
            skipped.push_back("the human body model is COCO-18 only (this cell: " + cc.keypoint_set + ")");
        }
        // Robot: the repository's geometry of the built-in Nao arms.
        sim::Body probe;
        if (cc.chain && !cc.urdf &&
            sim::nao_chain_body(cc.chain_name, std::vector<Eigen::Vector3d>(cc.robot.size(), Eigen::Vector3d::Zero()), probe)) {
            std::vector<double> coef(c.r_compen_m, c.r_compen_m + c.n_robot);
            for (size_t k = 0; k < poses; ++k) {
                std::vector<double> q(cc.chain->n_joints);
                std::string qs;
                for (uint32_t j = 0; j < cc.chain->n_joints; ++j) {
                    q[j] = cc.chain->joints[j].lower + u(g) * (cc.chain->joints[j].upper - cc.chain->joints[j].lower);
                    char b[48];
                    std::snprintf(b, sizeof b, "%s%s=%.4f", j ? ", " : "", cc.joint_names[j].c_str(), q[j]);
                    qs += b;
                }
                sim::Body body;
                sim::nao_chain_body(cc.chain_name, robots::forward_eigen(*cc.chain, q), body);
                check_body(body, coef, cc.chain_name + " at " + qs, cc.robot);
                report(progress, "compensation-coverage (robot)", k, poses);
            }
            checked.push_back(cc.chain_name + " geometry (" + std::to_string(poses) + " joint configurations)");
        } else if (cc.urdf) {
            // URDF: the collision geometry of every moving link (REQ-CMP-004),
            // coarse samples of the surfaces and insides, in the base frame.
            sim::RobotGeometry geo;
            try {
                geo = sim::load_robot_geometry(cc.urdf->file, cc.urdf->base_link, dens);
            } catch (const std::exception& e) {
                // Geometry that cannot be read cannot be vouched for: a failure, not a skip.
                unreadable = std::string("the robot's collision geometry cannot be read: ") + e.what();
            }
            std::vector<double> coef(c.r_compen_m, c.r_compen_m + c.n_robot);
            uint64_t st = seed + 5;
            for (size_t k = 0; unreadable.empty() && k < poses; ++k) {
                const std::vector<double> q = sim::draw_joints(geo, st, k == 0);
                const auto T = geo.link_poses(q);
                const std::vector<Eigen::Vector3d> kp = sim::keypoint_positions(T, cc.urdf->specs);
                auto at_q = [&] {
                    std::string qs = "URDF robot at ";
                    for (size_t j = 0; j < q.size(); ++j) {
                        char b[64];
                        std::snprintf(b, sizeof b, "%s%s=%.4f", j ? ", " : "", geo.joints[j].c_str(), q[j]);
                        qs += b;
                    }
                    return qs;
                };
                for (const sim::LinkGeometry& lg : geo.links) {
                    const Eigen::Isometry3d& L = T.at(lg.link);
                    const std::string where = "(base frame) of link " + lg.link;
                    for (const Eigen::Vector3d& x0 : lg.samples) consider(L * x0, kp, coef, cc.robot, at_q, where);
                }
                report(progress, "compensation-coverage (robot)", k, poses);
            }
            checked.push_back("URDF collision geometry of " + std::to_string(geo.links.size()) + " moving links (" + std::to_string(poses) +
                              " joint configurations)");
            if (!geo.static_links.empty()) {
                std::string sl;
                for (const auto& l : geo.static_links) sl += (sl.empty() ? "" : ", ") + l;
                skipped.push_back("static links " + sl + " (fixed to the base)");
            }
        } else {
            skipped.push_back("no geometry for this robot in the repository");
        }
        if (!unreadable.empty()) {
            r.status = "FAIL";
            r.message = unreadable;
            r.counterexample = unreadable;
        } else if (!checked.empty()) {
            r.status = worst > 1e-9 ? "FAIL" : "PASS";
            r.cases = poses * checked.size();
            std::string m;
            for (const auto& x : checked) m += (m.empty() ? "" : "; ") + x;
            char b[96];
            std::snprintf(b, sizeof b, "; worst point %.4f m %s its cover", std::abs(worst), worst > 0 ? "outside" : "inside");
            r.message = "checked " + m + b;
            for (const auto& x : skipped) r.message += "; not checked: " + x;
            if (worst > 1e-9) r.counterexample = worst_text;
        } else {
            for (const auto& x : skipped) r.message += (r.message.empty() ? "" : "; ") + x;
        }
        r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        out.push_back(r);
    }
    return out;
}

std::string junit_xml(const std::vector<CheckResult>& results, const std::string& config, const std::string& config_hash) {
    auto esc = [](const std::string& s) {
        std::string o;
        for (char ch : s) {
            if (ch == '<') o += "&lt;";
            else if (ch == '>') o += "&gt;";
            else if (ch == '&') o += "&amp;";
            else if (ch == '"') o += "&quot;";
            else o += ch;
        }
        return o;
    };
    size_t fail = 0, skip = 0;
    for (const auto& r : results) {
        fail += r.status == "FAIL";
        skip += r.status == "SKIP";
    }
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"ssm verify\" tests=\"" << results.size()
      << "\" failures=\"" << fail << "\" skipped=\"" << skip << "\">\n";
    if (!config_hash.empty())
        x << "  <properties><property name=\"config\" value=\"" << esc(config) << "\"/><property name=\"config_hash\" value=\""
          << esc(config_hash) << "\"/></properties>\n";
    for (const auto& r : results) {
        x << "  <testcase classname=\"ssm.verify\" name=\"" << esc(r.name) << "\" time=\"" << r.seconds << "\">\n";
        x << "    <properties><property name=\"cases\" value=\"" << r.cases << "\"/><property name=\"seed\" value=\"" << r.seed
          << "\"/></properties>\n";
        if (r.status == "FAIL")
            x << "    <failure message=\"" << esc(r.message) << "\">" << esc(r.counterexample) << "</failure>\n";
        else if (r.status == "SKIP")
            x << "    <skipped message=\"" << esc(r.message) << "\"/>\n";
        x << "  </testcase>\n";
    }
    x << "</testsuite>\n";
    return x.str();
}

}  // namespace ssm::cli
