// Implements: REQ-CMP-001, REQ-CMP-002
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/compensate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ssm/robots/robots.hpp"
#include "ssm/sim/scene.hpp"
#include "ssm/sim/splitmix.hpp"

namespace ssm::sim {
using V = Eigen::Vector3d;
namespace {
constexpr double kPi = 3.14159265358979323846;
uint64_t next(uint64_t& s) { return splitmix_next(s); }
double uni(uint64_t& s) { return splitmix_uniform(s); }
}  // namespace

Density density_named(const std::string& n) {
    Density d;
    if (n == "coarse")
        return Density{3, 6, 1, 2, 3, 0.02, 0.04};
    if (n == "default")
        return d;
    if (n == "fine")
        return Density{24, 48, 6, 12, 24, 0.004, 0.008};
    throw std::invalid_argument("unknown density '" + n + "' (coarse, default, fine)");
}

std::vector<V> sample_capsule(const Capsule& c, const Density& d, double& delta) {
    if (d.axial < 1 || d.around < 3 || d.radial < 1 || d.polar < 1)
        throw std::invalid_argument("density too small");
    std::vector<V> out;
    V axis = c.b - c.a;
    const double L = axis.norm();
    axis = L > 1e-12 ? V(axis / L) : V::UnitZ();
    const V u = axis.unitOrthogonal(), w = axis.cross(u);
    // Cylinder body: axial x around x radial grid (the axis itself once per station).
    if (L > 1e-12) {
        for (int i = 0; i <= d.axial; ++i) {
            const V o = c.a + axis * (L * i / d.axial);
            out.push_back(o);
            for (int m = 1; m <= d.radial; ++m)
                for (int j = 0; j < d.around; ++j) {
                    const double th = 2 * kPi * j / d.around, rho = c.r * m / d.radial;
                    out.push_back(o + rho * (std::cos(th) * u + std::sin(th) * w));
                }
        }
    }
    // Hemispherical ends (both together: a sphere when a = b).
    for (int end = 0; end < 2; ++end) {
        const V o = end == 0 ? c.a : c.b;
        const V out_dir = end == 0 ? V(-axis) : axis;
        out.push_back(o);
        for (int m = 1; m <= d.radial; ++m)
            for (int p = 0; p <= d.polar; ++p) {
                const double ph = (kPi / 2) * p / d.polar, rho = c.r * m / d.radial;
                const int n_th = p == 0 ? 1 : d.around;
                for (int j = 0; j < n_th; ++j) {
                    const double th = 2 * kPi * j / d.around;
                    out.push_back(
                        o + rho * (std::cos(ph) * out_dir + std::sin(ph) * (std::cos(th) * u + std::sin(th) * w)));
                }
            }
    }
    // Covering radius: within a cell a point is at most half an interval away
    // along the axis (orthogonal to the rest), and at most half a radial step
    // plus an arc of pi/around (around the axis) or pi/4/polar (polar) times r
    // away in the cross-section (triangle inequality; chords are below arcs).
    const double radial = c.r / (2.0 * d.radial), arc = c.r * kPi / d.around;
    const double cyl = std::hypot(L / (2.0 * d.axial), radial + arc);
    const double cap = radial + arc + c.r * kPi / (4.0 * d.polar);
    delta = std::max(L > 1e-12 ? cyl : 0.0, cap);
    return out;
}

std::vector<V> sample_cylinder(double r, double length, const Density& d, double& delta) {
    if (d.axial < 1 || d.around < 3 || d.radial < 1)
        throw std::invalid_argument("density too small");
    std::vector<V> out;
    for (int i = 0; i <= d.axial; ++i) {
        const V o(0, 0, length * (double(i) / d.axial - 0.5));
        out.push_back(o);
        for (int m = 1; m <= d.radial; ++m)
            for (int j = 0; j < d.around; ++j) {
                const double th = 2 * kPi * j / d.around, rho = r * m / d.radial;
                out.push_back(o + V(rho * std::cos(th), rho * std::sin(th), 0));
            }
    }
    // As the capsule's cylinder part (sample_capsule).
    delta = std::hypot(length / (2.0 * d.axial), r / (2.0 * d.radial) + r * kPi / d.around);
    return out;
}

std::vector<V> sample_box(const V& centre, const V& half, const Density& d, double& delta) {
    if (d.box < 1)
        throw std::invalid_argument("density too small");
    std::vector<V> out;
    const int n = d.box;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k)
                out.push_back(centre + V(half.x() * (2.0 * i / n - 1), half.y() * (2.0 * j / n - 1),
                                         half.z() * (2.0 * k / n - 1)));
    delta = 0.5 * (2.0 * half / n).norm();  // half the diagonal of a grid cell
    return out;
}

std::vector<double> Coverage::coefficient() const {
    std::vector<double> c = sampled;
    for (double& x : c)
        x += delta;
    return c;
}

void accumulate(const std::vector<V>& points, const std::vector<V>& kps, double delta, double label, Coverage& c) {
    if (c.sampled.size() != kps.size()) {
        c.sampled.assign(kps.size(), 0.0);
        c.worst_t.assign(kps.size(), 0.0);
    }
    c.delta = std::max(c.delta, delta);
    for (const V& p : points) {
        size_t best = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < kps.size(); ++k) {
            const double dk = (p - kps[k]).squaredNorm();
            if (dk < bd)
                bd = dk, best = k;
        }
        const double dist = std::sqrt(bd);
        if (dist > c.sampled[best])
            c.sampled[best] = dist, c.worst_t[best] = label;
    }
    c.samples += points.size();
}

void accumulate_body(const Body& b, const Density& d, double label, Coverage& c) {
    std::vector<V> pts;
    double delta = 0;
    for (const Part& part : b.parts) {
        double dp = 0;
        const auto s = sample_capsule(part.c, d, dp);
        pts.insert(pts.end(), s.begin(), s.end());
        delta = std::max(delta, dp);
    }
    accumulate(pts, b.keypoints, delta, label, c);
    ++c.poses;
}

Coverage human_coverage(int poses, const Density& d, uint64_t seed) {
    if (poses < 1)
        throw std::invalid_argument("poses must be >= 1");
    Coverage c;
    c.names = coco18_names();
    uint64_t s = seed * 0x2545F4914F6CDD1Dull + 3;
    const HumanDims dims;
    for (int k = 0; k < poses; ++k) {
        // A random approach script at a random moment: walking, reaching with
        // one or both arms, leaning and crouching, turned towards the robot.
        const Script sc = random_script(next(s) % 1000000);
        const double t = uni(s) * sc.duration;
        accumulate_body(human_body(dims, pose_at(sc, t), sc.floor_z), d, double(k), c);
    }
    return c;
}

Coverage nao_arm_coverage(int poses, const Density& d, uint64_t seed) {
    if (poses < 1)
        throw std::invalid_argument("poses must be >= 1");
    Coverage c;
    const robots::BuiltinChain chain = robots::builtin_chain("nao_left_arm");
    c.names = chain.keypoint_names;
    uint64_t s = seed * 0x2545F4914F6CDD1Dull + 5;
    for (int k = 0; k < poses; ++k) {
        std::vector<double> q;
        for (uint32_t j = 0; j < chain.chain.n_joints; ++j) {
            const ssm_joint& jt = chain.chain.joints[j];
            q.push_back(k == 0 ? 0.0 : jt.lower + (jt.upper - jt.lower) * uni(s));
        }
        if (k == 0)
            for (uint32_t j = 0; j < chain.chain.n_joints; ++j)
                q[j] = std::clamp(0.0, chain.chain.joints[j].lower, chain.chain.joints[j].upper);
        accumulate_body(nao_left_arm_body(nao_left_arm_keypoints(q)), d, double(k), c);
    }
    return c;
}

double coverage_excess(const V& p, const std::vector<V>& kps, const std::vector<double>& coef) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < kps.size() && k < coef.size(); ++k)
        best = std::min(best, (p - kps[k]).norm() - coef[k]);
    return best;
}

}  // namespace ssm::sim
