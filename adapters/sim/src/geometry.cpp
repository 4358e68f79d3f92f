// Implements: REQ-SIM-001
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace ssm::sim {

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    return (a + s * ab - p).norm();
}

double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
    // Closest points of two segments (Ericson, Real-Time Collision Detection 5.1.9),
    // then the four endpoint-to-segment distances as a guard for near-parallel cases.
    const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
    const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
    double s = 0, t = 0;
    if (a <= 1e-300 && e <= 1e-300)
        return r.norm();
    if (a <= 1e-300) {
        t = std::clamp(f / e, 0.0, 1.0);
    } else {
        const double c = d1.dot(r);
        if (e <= 1e-300) {
            s = std::clamp(-c / a, 0.0, 1.0);
        } else {
            const double b = d1.dot(d2), den = a * e - b * b;
            s = den > 1e-300 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = std::clamp(-c / a, 0.0, 1.0);
            } else if (t > 1) {
                t = 1;
                s = std::clamp((b - c) / a, 0.0, 1.0);
            }
        }
    }
    double best = (p0 + s * d1 - (q0 + t * d2)).norm();
    best = std::min({best, point_segment_distance(p0, q0, q1), point_segment_distance(p1, q0, q1),
                     point_segment_distance(q0, p0, p1), point_segment_distance(q1, p0, p1)});
    return best;
}

double capsule_distance(const Capsule& x, const Capsule& y) { return segment_distance(x.a, x.b, y.a, y.b) - x.r - y.r; }

namespace {
// Ray against a sphere: smallest s > 0.
std::optional<double> ray_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                                 double r) {
    const Eigen::Vector3d oc = o - c;
    const double b = oc.dot(d), cc = oc.squaredNorm() - r * r, h = b * b - cc;
    if (h < 0)
        return std::nullopt;
    const double s = -b - std::sqrt(h);
    if (s > 0)
        return s;
    return std::nullopt;
}
}  // namespace

std::optional<Hit> ray_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& cap) {
    // A ray that misses the bounding sphere misses the capsule.
    const Eigen::Vector3d mid = 0.5 * (cap.a + cap.b), om = mid - o;
    const double bound = 0.5 * (cap.b - cap.a).norm() + cap.r, along = om.dot(d);
    if (om.squaredNorm() - along * along > bound * bound)
        return std::nullopt;
    // Cylinder body (Quilez's capsule intersection), then the end spheres.
    const Eigen::Vector3d ba = cap.b - cap.a, oa = o - cap.a;
    const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
    std::optional<Hit> best;
    if (baba > 1e-300) {
        const double a = baba - bard * bard, b = baba * rdoa - baoa * bard,
                     c = baba * oaoa - baoa * baoa - cap.r * cap.r * baba;
        const double h = b * b - a * c;
        if (a > 1e-300 && h >= 0) {
            const double s = (-b - std::sqrt(h)) / a;
            const double y = baoa + s * bard;
            if (s > 0 && y > 0 && y < baba)
                best = Hit{s, cap.a + ba * (y / baba)};
        }
    }
    for (const Eigen::Vector3d* e : {&cap.a, &cap.b}) {
        if (auto s = ray_sphere(o, d, *e, cap.r)) {
            if (!best || *s < best->s)
                best = Hit{*s, *e};
        }
    }
    return best;
}

}  // namespace ssm::sim
