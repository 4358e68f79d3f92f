// Implements: REQ-SIM-005
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "ssm/sim/compensate.hpp"

namespace ssm::pipeline {
namespace {
using V = Eigen::Vector3d;
using nlohmann::json;

// Assignment sets are found on the compensation tool's coarse grid.
sim::Density assignment_density() { return sim::density_named("coarse"); }

// The keypoints of `b` that some point of `part` may have as its nearest: for
// every sample x (covering radius delta), every keypoint k with
// |x - k| <= min_k' |x - k'| + 2 delta. A true point y within delta of x has
// its nearest keypoint k* in that set, since |x - k*| <= |y - k*| + delta
// <= min_k' |y - k'| + delta <= min_k' |x - k'| + 2 delta.
std::vector<int> assignable(const sim::Part& part, const sim::Body& b) {
    double delta = 0;
    const std::vector<V> xs = sim::sample_capsule(part.c, assignment_density(), delta);
    std::vector<bool> in(b.keypoints.size(), false);
    std::vector<double> d(b.keypoints.size());
    for (const V& x : xs) {
        double best = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < b.keypoints.size(); ++k)
            best = std::min(best, d[k] = (x - b.keypoints[k]).norm());
        for (size_t k = 0; k < b.keypoints.size(); ++k)
            in[k] = in[k] || d[k] <= best + 2 * delta;
    }
    std::vector<int> out;
    for (size_t k = 0; k < in.size(); ++k)
        if (in[k])
            out.push_back(int(k));
    return out;
}
json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
}  // namespace

double truth_sampling_delta() {
    double delta = 0;
    sim::Capsule c;
    c.b = V(0.3, 0, 0);
    c.r = 0.11;  // the widest part of the body model
    sim::sample_capsule(c, assignment_density(), delta);
    return delta;
}

InstantTruth instant_truth(const sim::Body& human, const sim::Body& robot, const PairThresholds& t) {
    InstantTruth out;
    out.margin = std::numeric_limits<double>::infinity();
    std::vector<std::vector<int>> hk(human.parts.size()), rk(robot.parts.size());
    for (size_t a = 0; a < human.parts.size(); ++a)
        for (size_t b = 0; b < robot.parts.size(); ++b) {
            const double d = sim::capsule_distance(human.parts[a].c, robot.parts[b].c);  // exact
            out.near = out.near || d < t.max_s_g;
            if (d - t.max_s_g >= out.margin)
                continue;  // cannot give a smaller margin
            if (hk[a].empty())
                hk[a] = assignable(human.parts[a], human);
            if (rk[b].empty())
                rk[b] = assignable(robot.parts[b], robot);
            // Conservative: the part pair is charged the largest S_g of any
            // keypoints its points may be assigned to.
            for (int i : hk[a])
                for (int j : rk[b]) {
                    const double m = d - t.s_g[size_t(i)][size_t(j)];
                    if (m < out.margin)
                        out.margin = m, out.human = i, out.robot = j, out.distance = d;
                }
        }
    return out;
}

namespace {
std::string name_of(int i, const std::vector<std::string>& n) {
    return i >= 0 && size_t(i) < n.size() ? n[size_t(i)] : std::string("-");
}

// Lift errors per keypoint: how many were lifted, how many above the tolerance,
// the median, the 95th percentile (nearest rank) and the largest.
json lift_errors_per_keypoint(const std::vector<LiftErrors>& lift, const std::vector<std::string>& hn,
                              double tolerance) {
    std::map<std::string, std::vector<double>> errors;
    for (const auto& f : lift)
        for (const auto& [k, e] : f.all)
            errors[name_of(k, hn)].push_back(e);
    json per_kp = json::object();
    for (auto& entry : errors) {
        const std::string& k = entry.first;
        std::vector<double>& v = entry.second;  // a named reference: C++17 lambdas cannot capture a structured binding
        std::sort(v.begin(), v.end());
        const auto rank = [&v](double q) { return v[size_t(std::ceil(q * double(v.size()))) - 1]; };
        const size_t over = size_t(v.end() - std::upper_bound(v.begin(), v.end(), tolerance));
        per_kp[k] = {{"lifted", v.size()},
                     {"over_tolerance", over},
                     {"p50_error_m", rank(0.5)},
                     {"p95_error_m", rank(0.95)},
                     {"max_error_m", v.back()}};
    }
    return per_kp;
}

// The counts over the instants while the robot moves.
struct Tally {
    size_t moving = 0, moving_frames = 0, relevant = 0, premise_frames = 0;
    json violations = json::array();  // the first 50
    size_t n_violations = 0, n_violations0 = 0;
    std::optional<double> worst_margin, worst_t, min_body_moving;
    json premise = json::array();  // the first 20

    void add(const TruthSample& s, const std::vector<LiftErrors>& lift, const std::vector<std::string>& hn,
             const std::vector<std::string>& rn, double tolerance) {
        ++moving;
        if (s.at_frame)
            ++moving_frames;
        if (!min_body_moving || s.body_distance < *min_body_moving)
            min_body_moving = s.body_distance;
        if (!worst_margin || s.truth.margin < *worst_margin)
            worst_margin = s.truth.margin, worst_t = s.t;
        const json v = {{"t", s.t},
                        {"frame", s.frame},
                        {"between_frames", !s.at_frame},
                        {"human", name_of(s.truth.human, hn)},
                        {"robot", name_of(s.truth.robot, rn)},
                        {"true_distance_lower_bound", s.truth.distance},
                        {"margin_to_s_g", s.truth.margin}};
        if (s.truth.margin < -tolerance) {
            ++n_violations;
            if (violations.size() < 50)
                violations.push_back(v);
        }
        if (s.truth.margin < 0)
            ++n_violations0;
        // The premise matters only where a pair could be below its S_g: the
        // bodies closer than max S_g (elsewhere no pair can violate).
        if (s.at_frame && s.truth.near) {
            ++relevant;
            if (s.frame < lift.size() && !lift[s.frame].over.empty()) {
                ++premise_frames;
                json kps = json::array();
                for (const auto& [k, e] : lift[s.frame].over)
                    kps.push_back({{"keypoint", name_of(k, hn)}, {"error_m", e}});
                if (premise.size() < 20)
                    premise.push_back({{"t", s.t}, {"frame", s.frame}, {"keypoints", kps}});
            }
        }
    }
    std::string verdict(bool between_frames_checked) const {
        if (moving == 0)
            return "no verdict: the robot never moved";
        if (n_violations > 0)
            return "FAIL";
        if (premise_frames > 0)
            return "premise violated";
        if (!between_frames_checked)
            return "incomplete: not checked between frames";
        return "PASS";
    }
};
}  // namespace

json ground_truth_summary(const std::vector<TruthSample>& samples, const std::vector<LiftErrors>& lift,
                          const std::vector<std::string>& hn, const std::vector<std::string>& rn, double tolerance,
                          bool between_frames_checked) {
    Tally c;
    for (const TruthSample& s : samples)
        if (s.moving)
            c.add(s, lift, hn, rn, tolerance);
    const std::string verdict = c.verdict(between_frames_checked);
    return {{"verdict", verdict},
            {"pass", verdict == "PASS"},
            {"claim",
             "while the robot moves, every pair's true distance (body points assigned to their nearest keypoint) "
             ">= its S_g - tolerance, given lift errors <= tolerance"},
            {"tolerance_m", tolerance},
            {"assignment_grid_delta_m", truth_sampling_delta()},
            {"between_frames_checked", between_frames_checked},
            {"instants_moving", c.moving},
            {"frames_moving", c.moving_frames},
            {"frames_bodies_within_max_s_g", c.relevant},
            {"worst_margin_to_s_g_m", opt(c.worst_margin)},
            {"t_worst_margin", opt(c.worst_t)},
            {"min_true_distance_moving_m", opt(c.min_body_moving)},
            {"violations", c.violations},
            {"violation_count", c.n_violations},
            {"violations_at_zero_tolerance", c.n_violations0},
            {"pass_at_zero_tolerance", c.moving > 0 && c.n_violations0 == 0},
            {"premise_frames_violated", c.premise_frames},
            {"premise_violations", c.premise},
            {"lift_errors_per_keypoint", lift_errors_per_keypoint(lift, hn, tolerance)}};
}

}  // namespace ssm::pipeline
