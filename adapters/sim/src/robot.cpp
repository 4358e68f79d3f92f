// Implements: REQ-SIM-011
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "ssm/sim/scene.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace ssm::sim {
namespace {
using V = Eigen::Vector3d;
constexpr double kTwoPi = 6.283185307179586;

// The capsule about the principal axis of `xs` that holds every point, its
// radius widened by `delta` (the points' covering radius of the shape).
Capsule enclosing_capsule(const std::vector<V>& xs, double delta) {
    V m = V::Zero();
    for (const V& x : xs)
        m += x;
    m /= double(xs.size());
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const V& x : xs)
        c += (x - m) * (x - m).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
    const V u = es.eigenvectors().col(2);  // the largest eigenvalue's
    double lo = 0, hi = 0, r = 0;
    for (const V& x : xs) {
        const double s = (x - m).dot(u);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
        r = std::max(r, (x - m - s * u).norm());
    }
    return {m + lo * u, m + hi * u, r + delta};
}
}  // namespace

std::shared_ptr<const SimRobot> nao_robot() {
    static const auto r = [] {
        auto s = std::make_shared<SimRobot>();
        s->name = "Nao left arm";
        s->motion = robots::nao_motion();
        s->keypoints = {"end_effector", "wrist", "elbow"};
        s->body = [](const std::vector<double>& q) { return nao_left_arm_body(nao_left_arm_keypoints(q)); };
        s->nao = true;
        return std::shared_ptr<const SimRobot>(s);
    }();
    return r;
}

robots::ArmMotion urdf_motion(const std::vector<std::string>& joints, const std::vector<double>& lower,
                              const std::vector<double>& upper, const std::vector<double>& velocity, double period_s) {
    if (joints.empty() || lower.size() != joints.size() || upper.size() != joints.size() ||
        velocity.size() != joints.size() || !(period_s > 0))
        throw std::invalid_argument("urdf_motion: no joints, or limits not one per joint, or period <= 0");
    std::vector<double> centre, amp, freq;
    double per_phase = 0;
    for (size_t j = 0; j < joints.size(); ++j) {
        const double f = j == 0 ? 1.0 : 2.0;  // cycles per unit of phase
        double a = std::min(j == 0 ? 0.6 : 0.25, 0.45 * (upper[j] - lower[j]));
        if (velocity[j] > 0)  // peak rate a 2 pi f / period_s <= 0.8 v
            a = std::min(a, 0.8 * velocity[j] * period_s / (kTwoPi * f));
        a = std::max(a, 0.0);
        centre.push_back(std::clamp(0.0, lower[j] + a, std::max(lower[j] + a, upper[j] - a)));
        amp.push_back(j % 2 == 1 ? -a : a);
        freq.push_back(f);
        per_phase = std::max(per_phase, a * kTwoPi * f);
    }
    auto at = [centre, amp, freq](double phase) {
        std::vector<double> q(centre.size());
        for (size_t j = 0; j < q.size(); ++j)
            q[j] = centre[j] + amp[j] * (j == 0 ? std::sin(kTwoPi * phase) : std::cos(kTwoPi * freq[j] * phase));
        return q;
    };
    return {joints, at, per_phase};
}

std::shared_ptr<const SimRobot> urdf_robot(const std::string& urdf, const std::string& base,
                                           const std::vector<robots::UrdfKeypoint>& keypoints, double period_s) {
    auto g = std::make_shared<RobotGeometry>(load_robot_geometry(urdf, base, density_named("coarse")));
    std::vector<std::pair<std::string, Capsule>> caps;  // in the link frames
    for (const LinkGeometry& l : g->links)
        if (!l.samples.empty())
            caps.emplace_back(l.link, enclosing_capsule(l.samples, l.delta));
    auto s = std::make_shared<SimRobot>();
    s->name = "URDF arm " + urdf;
    s->motion = urdf_motion(g->joints, g->lower, g->upper, g->velocity, period_s);
    for (const auto& k : keypoints)
        s->keypoints.push_back(k.name);
    s->body = [g, caps, keypoints](const std::vector<double>& q) {
        const auto poses = g->link_poses(q);
        Body b;
        b.keypoints = keypoint_positions(poses, keypoints);
        for (const auto& [link, c] : caps) {
            const Eigen::Isometry3d& T = poses.at(link);
            Part p;
            p.c = {T * c.a, T * c.b, c.r};
            p.name = link;
            b.parts.push_back(p);
        }
        return b;
    };
    return s;
}

}  // namespace ssm::sim
