// SPDX-License-Identifier: Apache-2.0
#include "ssm/reference/reference_model.hpp"

#include <cmath>

namespace ref {
namespace {
long double extra(const ssm_config& c, uint32_t i, uint32_t j) {
    long double e = 0;
    for (uint32_t k = 0; k < c.n_pair_offsets; ++k)
        if (c.pair_offsets[k].human == i && c.pair_offsets[k].robot == j) e += c.pair_offsets[k].extra_m;
    return e;
}
bool finite(double v) { return std::isfinite(v); }
}  // namespace

long double s_d(const ssm_config& c, uint32_t i, uint32_t j) {
    return (long double)c.h_compen_m[i] + c.h_s_m[i] + c.s_p_m + c.r_s_m[j] + c.r_compen_m[j] +
           extra(c, i, j);
}
long double s_d_red(const ssm_config& c, uint32_t i, uint32_t j) {
    return (long double)c.h_compen_m[i] + c.h_s_m[i] + c.s_p_red_m + c.r_s_m[j] + c.r_compen_m[j] +
           extra(c, i, j);
}

std::vector<long double> skeleton_paths(const ssm_config& c, uint32_t from) {
    std::vector<long double> dist(c.n_human, -1.0L);
    std::vector<bool> done(c.n_human, false);
    dist[from] = 0;
    for (;;) {
        int u = -1;
        for (uint32_t v = 0; v < c.n_human; ++v)
            if (!done[v] && dist[v] >= 0 && (u < 0 || dist[v] < dist[u])) u = int(v);
        if (u < 0) break;
        done[u] = true;
        for (uint32_t k = 0; k < c.n_limbs; ++k) {
            const ssm_limb& l = c.limbs[k];
            int w = -1;
            if (l.a == uint32_t(u)) w = int(l.b);
            if (l.b == uint32_t(u)) w = int(l.a);
            if (w < 0) continue;
            const long double nd = dist[u] + (long double)l.max_length_m;
            if (dist[w] < 0 || nd < dist[w]) dist[w] = nd;
        }
    }
    return dist;
}

namespace {
// Anything the kernel cannot vouch for: counts, non-finite or out-of-range values, bad flags.
bool has_fault(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    bool fault = false;
    if (h.n_persons > SSM_MAX_PERSONS || r.n_keypoints != c.n_robot) fault = true;
    const uint32_t np = h.n_persons > SSM_MAX_PERSONS ? SSM_MAX_PERSONS : h.n_persons;
    for (uint32_t p = 0; p < np; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) {
            const ssm_human_keypoint& k = h.persons[p].kp[i];
            if (!finite(k.p.x_m) || !finite(k.p.y_m) || !finite(k.p.z_m) || !finite(k.confidence)) {
                fault = true;
                continue;
            }
            if (k.valid > 1) fault = true;
            if (k.valid == 1) {
                if (std::fabs(k.p.x_m) > 100 || std::fabs(k.p.y_m) > 100 || std::fabs(k.p.z_m) > 100)
                    fault = true;
                if (k.confidence < 0 || k.confidence > 1) fault = true;
            }
        }
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        const ssm_vec3& v = r.kp[j];
        if (!finite(v.x_m) || !finite(v.y_m) || !finite(v.z_m) || std::fabs(v.x_m) > 100 ||
            std::fabs(v.y_m) > 100 || std::fabs(v.z_m) > 100)
            fault = true;
    }
    return fault;
}

// Human type i (measured at `hp`, or bounded through the skeleton by L) against every robot keypoint.
void compare_pairs(const ssm_config& c, const ssm_robot_input& r, uint32_t i, const ssm_vec3& hp, long double L,
                   Result& res) {
    const long double band = 2.0L * SSM_SQUARED_MARGIN_M2;
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        const long double dx = (long double)hp.x_m - r.kp[j].x_m;
        const long double dy = (long double)hp.y_m - r.kp[j].y_m;
        const long double dz = (long double)hp.z_m - r.kp[j].z_m;
        const long double d2 = dx * dx + dy * dy + dz * dz;
        const long double d = std::sqrt(d2);
        const long double td = s_d(c, i, j) + L, tr = s_d_red(c, i, j) + L;
        if (std::fabs(d2 - td * td) <= band || std::fabs(d2 - tr * tr) <= band)
            res.near_boundary = true;
        uint32_t level = SSM_MODE_NORMAL;
        if (d <= td) level = SSM_MODE_STOP;
        else if (d <= tr) level = SSM_MODE_REDUCED;
        if (level < res.mode) res.mode = level;
        res.any_pair = true;
        if (d - td < res.min_margin_stop) res.min_margin_stop = d - td;
        if (d - tr < res.min_margin_red) res.min_margin_red = d - tr;
    }
}
}  // namespace

Result decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    Result res{SSM_MODE_NORMAL, false, false, 1e9L, 1e9L, false};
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
            uint32_t src = i;
            long double L = 0;
            if (!is_present(i)) {
                bool found = false;
                if (c.missing_policy == SSM_MISSING_SKELETON) {
                    const auto paths = skeleton_paths(c, i);
                    for (uint32_t n = 0; n < c.n_human; ++n)
                        if (n != i && paths[n] > 0 && is_present(n) && (!found || paths[n] < L)) {
                            found = true;
                            src = n;
                            L = paths[n];
                        }
                }
                if (!found) {
                    res.mode = SSM_MODE_STOP;
                    continue;
                }
            }
            compare_pairs(c, r, i, person.kp[src].p, L, res);
        }
    }
    return res;
}

// Implements: REQ-KER-071 (reference)
IsoLevel decide_iso(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
    IsoLevel out{0u, false, false};
    const uint32_t top = c.n_speed_levels - 1u;
    for (uint32_t k = top; k >= 1u; --k) {
        ssm_config ck = c;
        ck.speed_policy = SSM_SPEED_PAPER;
        ck.n_speed_levels = 0u;
        ck.min_speed_fraction = 0.0;
        ck.s_p_m = ck.s_p_red_m = c.speed_s_p_m[k];
        const Result at = decide(ck, h, r);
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
    if (double(out.level) / double(top) < c.min_speed_fraction) out.level = 0u;
    return out;
}

}  // namespace ref
