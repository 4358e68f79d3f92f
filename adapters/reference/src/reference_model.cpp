// SPDX-License-Identifier: Apache-2.0
#include "ssm/reference/reference_model.hpp"

#include <algorithm>
#include <cmath>

namespace ref {
namespace {
long double extra(const ssm_config& c, uint32_t i, uint32_t j) {
    long double e = 0;
    for (uint32_t k = 0; k < c.n_pair_offsets; ++k)
        if (c.pair_offsets[k].human == i && c.pair_offsets[k].robot == j)
            e += c.pair_offsets[k].extra_m;
    return e;
}
bool finite(double v) { return std::isfinite(v); }
}  // namespace

long double s_d(const ssm_config& c, uint32_t i, uint32_t j) {
    return (long double)c.h_compen_m[i] + c.h_s_m[i] + c.s_p_m + c.r_s_m[j] + c.r_compen_m[j] + extra(c, i, j);
}
long double s_d_red(const ssm_config& c, uint32_t i, uint32_t j) {
    return (long double)c.h_compen_m[i] + c.h_s_m[i] + c.s_p_red_m + c.r_s_m[j] + c.r_compen_m[j] + extra(c, i, j);
}

std::vector<long double> skeleton_paths(const ssm_config& c, uint32_t from) {
    std::vector<long double> dist(c.n_human, -1.0L);
    std::vector<bool> done(c.n_human, false);
    dist[from] = 0;
    for (;;) {
        int u = -1;
        for (uint32_t v = 0; v < c.n_human; ++v)
            if (!done[v] && dist[v] >= 0 && (u < 0 || dist[v] < dist[u]))
                u = int(v);
        if (u < 0)
            break;
        done[u] = true;
        for (uint32_t k = 0; k < c.n_limbs; ++k) {
            const ssm_limb& l = c.limbs[k];
            int w = -1;
            if (l.a == uint32_t(u))
                w = int(l.b);
            if (l.b == uint32_t(u))
                w = int(l.a);
            if (w < 0)
                continue;
            const long double nd = dist[u] + (long double)l.max_length_m;
            if (dist[w] < 0 || nd < dist[w])
                dist[w] = nd;
        }
    }
    return dist;
}

namespace {
// Anything the kernel cannot vouch for: counts, non-finite or out-of-range values, bad flags.
bool has_fault(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    bool fault = false;
    if (h.n_persons > SSM_MAX_PERSONS || r.n_keypoints != c.n_robot)
        fault = true;
    const uint32_t np = h.n_persons > SSM_MAX_PERSONS ? SSM_MAX_PERSONS : h.n_persons;
    for (uint32_t p = 0; p < np; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) {
            const ssm_human_keypoint& k = h.persons[p].kp[i];
            if (!finite(k.p.x_m) || !finite(k.p.y_m) || !finite(k.p.z_m) || !finite(k.confidence)) {
                fault = true;
                continue;
            }
            if (k.valid > 1)
                fault = true;
            if (k.valid == 1) {
                if (std::fabs(k.p.x_m) > 100 || std::fabs(k.p.y_m) > 100 || std::fabs(k.p.z_m) > 100)
                    fault = true;
                if (k.confidence < 0 || k.confidence > 1)
                    fault = true;
            }
        }
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        const ssm_vec3& v = r.kp[j];
        if (!finite(v.x_m) || !finite(v.y_m) || !finite(v.z_m) || std::fabs(v.x_m) > 100 || std::fabs(v.y_m) > 100 ||
            std::fabs(v.z_m) > 100)
            fault = true;
    }
    // Robot velocities (REQ-KER-073): a bad flag, a non-finite or too large
    // component, or (directed cells) a speed above v_r.
    if (r.has_velocity > 1)
        fault = true;
    for (uint32_t j = 0; r.has_velocity == 1 && j < c.n_robot; ++j) {
        const ssm_vec3& v = r.v[j];
        if (!finite(v.x_m) || !finite(v.y_m) || !finite(v.z_m) || std::fabs(v.x_m) > 100 || std::fabs(v.y_m) > 100 ||
            std::fabs(v.z_m) > 100) {
            fault = true;
            continue;
        }
        const long double v2 = (long double)v.x_m * v.x_m + (long double)v.y_m * v.y_m + (long double)v.z_m * v.z_m;
        if (c.directed_speed == 1 && v2 > (long double)c.speed_v_r_m_s * c.speed_v_r_m_s)
            fault = true;
    }
    for (uint32_t p = 0; p < np; ++p)  // one tracked id, two persons
        for (uint32_t q = p + 1; q < np; ++q)
            if (h.persons[p].id != 0 && h.persons[p].id == h.persons[q].id)
                fault = true;
    return fault;
}

// One bound of a human keypoint: a position and the radius around it.
struct Bound {
    ssm_vec3 at;
    long double radius;
    bool measured;  // the keypoint itself, present
};

// The pair's level and margins for one bound.
struct PairEval {
    uint32_t level;
    long double margin_stop, margin_red;
    bool near;
};
// sp >= 0: the pair's S_p replaces c.s_p_m and c.s_p_red_m (a directed column).
PairEval eval_pair(const ssm_config& c, const ssm_vec3& rk, uint32_t i, uint32_t j, const Bound& b, long double sp) {
    const long double band = 2.0L * SSM_SQUARED_MARGIN_M2;
    const long double dx = (long double)b.at.x_m - rk.x_m;
    const long double dy = (long double)b.at.y_m - rk.y_m;
    const long double dz = (long double)b.at.z_m - rk.z_m;
    const long double d2 = dx * dx + dy * dy + dz * dz;
    const long double d = std::sqrt(d2);
    long double td = s_d(c, i, j) + b.radius, tr = s_d_red(c, i, j) + b.radius;
    if (sp >= 0)
        td = tr = s_d(c, i, j) - c.s_p_m + sp + b.radius;
    PairEval e{SSM_MODE_NORMAL, d - td, d - tr, std::fabs(d2 - td * td) <= band || std::fabs(d2 - tr * tr) <= band};
    if (d <= td)
        e.level = SSM_MODE_STOP;
    else if (d <= tr)
        e.level = SSM_MODE_REDUCED;
    return e;
}

// Human type i, within each of its bounds (measured: one of radius 0), against
// every robot keypoint: every bound holds, so each pair takes the least severe
// level and the largest margins over them.
// The directed column's S_p at level k for a measured keypoint b and robot
// keypoint j (REQ-KER-073): the smallest q with phi <= q/8, phi the robot's
// speed toward b over v_r, exactly (long double); -1 (the undirected table)
// without velocities or with phi above 7/8. near: phi within 1e-6 of a
// column boundary, where the kernel's slack may take the next column.
long double directed_sp(const ssm_config& c, const ssm_robot_input& r, uint32_t j, const Bound& b, int level,
                        bool& near) {
    if (level < 0 || !b.measured || r.has_velocity != 1 || c.directed_speed != 1)
        return -1;
    const long double dx = (long double)b.at.x_m - r.kp[j].x_m, dy = (long double)b.at.y_m - r.kp[j].y_m,
                      dz = (long double)b.at.z_m - r.kp[j].z_m;
    const long double n = std::sqrt(dx * dx + dy * dy + dz * dz);
    const long double a = dx * r.v[j].x_m + dy * r.v[j].y_m + dz * r.v[j].z_m;
    if (!(n > 0))
        return -1;
    const long double phi8 = 8 * std::max(0.0L, a) / (n * c.speed_v_r_m_s);
    near = near || std::fabs(phi8 - std::round(phi8)) < 1e-5L;
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q)
        if (phi8 <= q)
            return c.speed_s_p_dir_m[q][level];
    return -1;
}

void compare_pairs(const ssm_config& c, const ssm_robot_input& r, uint32_t i, const std::vector<Bound>& bounds,
                   Result& res, int level) {
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        PairEval best{SSM_MODE_STOP, -1e9L, -1e9L, false};
        long double lo_stop = 1e9L, lo_red = 1e9L;
        for (const Bound& b : bounds) {
            const long double sp = directed_sp(c, r, j, b, level, res.near_boundary);
            const PairEval e = eval_pair(c, r.kp[j], i, j, b, sp);
            best.level = std::max(best.level, e.level);
            best.margin_stop = std::max(best.margin_stop, e.margin_stop);
            best.margin_red = std::max(best.margin_red, e.margin_red);
            best.near = best.near || e.near;
            lo_stop = std::min(lo_stop, e.margin_stop);
            lo_red = std::min(lo_red, e.margin_red);
        }
        res.near_boundary = res.near_boundary || best.near;
        res.mode = std::min(res.mode, best.level);
        res.any_pair = true;
        res.min_margin_stop = std::min(res.min_margin_stop, best.margin_stop);
        res.min_margin_red = std::min(res.min_margin_red, best.margin_red);
        res.min_margin_stop_lo = std::min(res.min_margin_stop_lo, lo_stop);
        res.min_margin_red_lo = std::min(res.min_margin_red_lo, lo_red);
    }
}

// The reach bound of type i of the person with `id` at capture time now, if any.
bool reach_bound(const ssm_config& c, const Tracks* tracks, uint32_t id, uint32_t i, int64_t now, Bound& out) {
    const Track* t = tracks != nullptr && c.reach_speed_m_s > 0 ? tracks->find(id) : nullptr;
    if (t == nullptr || !t->seen[i])
        return false;
    // Times in whole nanoseconds, the gap as the configuration's seconds times 1e9, truncated.
    const int64_t age_ns = now - t->t_ns[i];
    if (age_ns > int64_t(c.reach_gap_s * 1e9))
        return false;
    out = Bound{t->p[i], (long double)c.reach_speed_m_s * ((long double)age_ns / 1e9L), false};
    return true;
}
}  // namespace

const Track* Tracks::find(uint32_t id) const {
    for (const Track& t : list)
        if (id != 0 && t.id == id)
            return &t;
    return nullptr;
}

void Tracks::accept(const ssm_config& c, const ssm_human_input& h) {
    std::vector<Track> next;
    for (uint32_t p = 0; p < h.n_persons && p < SSM_MAX_PERSONS; ++p) {
        const ssm_person& person = h.persons[p];
        if (person.id == 0)
            continue;
        const Track* old = find(person.id);
        Track t = old != nullptr ? *old
                                 : Track{person.id, std::vector<bool>(c.n_human, false),
                                         std::vector<ssm_vec3>(c.n_human), std::vector<int64_t>(c.n_human, 0)};
        for (uint32_t i = 0; i < c.n_human; ++i)
            if (person.kp[i].valid == 1 && person.kp[i].confidence >= c.min_confidence) {
                t.seen[i] = true;
                t.p[i] = person.kp[i].p;
                t.t_ns[i] = h.capture_ns;
            }
        next.push_back(t);
    }
    list = next;
}

Result decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r, const Tracks* tracks,
              int directed_level) {
    Result res{SSM_MODE_NORMAL, false, false, 1e9L, 1e9L, false, false, 1e9L, 1e9L};
    // Faults first: anything the kernel cannot vouch for.
    res.fault = has_fault(c, h, r);
    const uint32_t np = h.n_persons > SSM_MAX_PERSONS ? SSM_MAX_PERSONS : h.n_persons;
    if (res.fault) {
        res.mode = SSM_MODE_STOP;
        return res;
    }
    for (uint32_t p = 0; p < np; ++p) {
        const ssm_person& person = h.persons[p];
        auto is_present = [&](uint32_t i) {
            return person.kp[i].valid == 1 && person.kp[i].confidence >= c.min_confidence;
        };
        for (uint32_t i = 0; i < c.n_human; ++i) {
            std::vector<Bound> bounds;
            if (is_present(i)) {
                bounds.push_back(Bound{person.kp[i].p, 0, true});
            } else if (c.missing_policy == SSM_MISSING_SKELETON) {
                const auto paths = skeleton_paths(c, i);
                int src = -1;
                for (uint32_t n = 0; n < c.n_human; ++n)
                    if (n != i && paths[n] > 0 && is_present(n) && (src < 0 || paths[n] < paths[uint32_t(src)]))
                        src = int(n);
                // Neighbours whose paths tie (within rounding) are each a sound
                // bound and the kernel takes one (REQ-KER-024: the lowest type
                // index): take them all, and say so (near_boundary, tied).
                for (uint32_t n = 0; src >= 0 && n < c.n_human; ++n)
                    if (n != i && paths[n] > 0 && is_present(n) && paths[n] - paths[uint32_t(src)] <= 1e-9L) {
                        if (int(n) != src)
                            res.near_boundary = res.tied = true;
                        bounds.push_back(Bound{person.kp[n].p, paths[n], false});
                    }
                Bound reach{};
                if (reach_bound(c, tracks, person.id, i, h.capture_ns, reach))
                    bounds.push_back(reach);
            }
            if (bounds.empty()) {
                res.mode = SSM_MODE_STOP;
                continue;
            }
            compare_pairs(c, r, i, bounds, res, directed_level);
        }
    }
    return res;
}

// Implements: REQ-KER-071 (reference)
IsoLevel decide_iso(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r, const Tracks* tracks) {
    IsoLevel out{0u, false, false};
    const uint32_t top = c.n_speed_levels - 1u;
    for (uint32_t k = top; k >= 1u; --k) {
        ssm_config ck = c;
        ck.speed_policy = SSM_SPEED_PAPER;
        ck.n_speed_levels = 0u;
        ck.min_speed_fraction = 0.0;
        ck.s_p_m = ck.s_p_red_m = c.speed_s_p_m[k];
        const Result at = decide(ck, h, r, tracks, int(k));
        out.near_boundary = out.near_boundary || at.near_boundary;
        if (at.fault) {
            out.fault = true;
            return out;
        }
        if (at.mode != SSM_MODE_STOP) {
            out.level = k;
            break;
        }
    }
    if (double(out.level) / double(top) < c.min_speed_fraction)
        out.level = 0u;
    return out;
}

}  // namespace ref
