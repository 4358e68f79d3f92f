// Monitor: init, reset, step. No heap, no clock, no I/O, bounded loops.
// SPDX-License-Identifier: Apache-2.0
#include "internal.hpp"

namespace ssm {
namespace detail {
namespace {

constexpr double kFar = 1.0e6;  // larger than any distance in range (m)

// The exact passes' filter (REQ-KER-008, proofs/coq/Filter.v): a pair of
// threshold S <= Sx and path ext is skipped only when
// bb = fl(fl(fl(Sx + ext) + t) + kSlack) >= kLeast and fl(bb * bb) <= d2;
// then its margin fl(fl(fl(sqrt(d2)) - ext) - S) >= t (filter_sound), so it
// cannot replace a tracker whose margin is t. Every other pair is admitted
// (its square root is taken and it is considered).
constexpr double kSlack = 0x1p-20;
constexpr double kLeast = 0x1p-19;
inline bool may_beat(double d2, double bb) { return bb < kLeast || d2 < bb * bb; }

inline uint32_t mode_min(uint32_t a, uint32_t b) { return a < b ? a : b; }
inline uint32_t level_of(bool stop, bool red) {
    return stop ? SSM_MODE_STOP : (red ? SSM_MODE_REDUCED : SSM_MODE_NORMAL);
}

// The pair with the smallest margin d - S_d. Because S_d_red - S_d equals
// S_p_red - S_p for every pair (REQ-KER-002), the same pair also has the
// smallest margin to S_d_red (up to rounding ties).
// Implements: REQ-KER-008
struct Tracker {
    double margin;    // (d - ext) - S_d
    double distance;  // d - ext: a lower bound for a bounded keypoint
    uint32_t person, human, robot;
    uint32_t set;
    bool reach;  // the distance is the reachability bound's (REQ-KER-072)
};

struct Eval {
    uint32_t raw;      // ssm_mode from the thresholds
    uint32_t relaxed;  // ssm_mode from thresholds + hysteresis
    uint32_t flags;
    uint32_t unbounded_person, unbounded_human;
    Tracker best;
};

struct RobotSoA {
    double x[SSM_MAX_ROBOT_KEYPOINTS];
    double y[SSM_MAX_ROBOT_KEYPOINTS];
    double z[SSM_MAX_ROBOT_KEYPOINTS];
    // REQ-KER-073: velocities at full commanded speed, when has_v is 1
    // (given, checked, and used by a directed-speed cell).
    uint32_t has_v;
    double vx[SSM_MAX_ROBOT_KEYPOINTS];
    double vy[SSM_MAX_ROBOT_KEYPOINTS];
    double vz[SSM_MAX_ROBOT_KEYPOINTS];
};

// One person's rows: the position used for each human type (its own, or its
// nearest present skeleton neighbour's) and the path length added (ext). A
// missing keypoint of a tracked person may have a second bound (alt): where
// it was last seen, widened by its reach (REQ-KER-072). Both bound the same
// true position, so a pair is violated only when it violates both.
struct HumanSoA {
    double x[SSM_MAX_HUMAN_TYPES];
    double y[SSM_MAX_HUMAN_TYPES];
    double z[SSM_MAX_HUMAN_TYPES];
    double ext[SSM_MAX_HUMAN_TYPES];
    uint32_t active[SSM_MAX_HUMAN_TYPES];  // 0: unbounded, excluded (person gives STOP)
    uint32_t alt[SSM_MAX_HUMAN_TYPES];     // 1: the reach bound below applies too
    uint32_t own[SSM_MAX_HUMAN_TYPES];     // 1: the keypoint itself is present (REQ-KER-073)
    double ax[SSM_MAX_HUMAN_TYPES];
    double ay[SSM_MAX_HUMAN_TYPES];
    double az[SSM_MAX_HUMAN_TYPES];
    double aext[SSM_MAX_HUMAN_TYPES];
};

inline bool present(const ssm_human_keypoint& k, double min_conf) {
    return k.valid == 1u && k.confidence >= min_conf;
}

inline double dist2_of(double hx, double hy, double hz, double rx, double ry, double rz) {
    const double dx = hx - rx;
    const double dy = hy - ry;
    const double dz = hz - rz;
    return dx * dx + dy * dy + dz * dz;  // left to right, no contraction (REQ-KER-032)
}
inline double dist2(const HumanSoA& h, uint32_t i, double rx, double ry, double rz) {
    return dist2_of(h.x[i], h.y[i], h.z[i], rx, ry, rz);
}
inline double dist2_alt(const HumanSoA& h, uint32_t i, double rx, double ry, double rz) {
    return dist2_of(h.ax[i], h.ay[i], h.az[i], rx, ry, rz);
}

// A pair's margin against the smallest so far: strictly smaller replaces it,
// so of bit-identical margins the first in pass order stays (REQ-KER-008).
inline void consider(Tracker& t, double margin, double d, uint32_t p, uint32_t i, uint32_t j,
                     bool reach) {
    if (margin < t.margin) {
        t.margin = margin;
        t.distance = d;
        t.person = p;
        t.human = i;
        t.robot = j;
        t.set = 1u;
        t.reach = reach;
    }
}

// Exact pass over one robot keypoint's column with square roots, on the
// column's squared distances d2c (as dist2()); a pair's square root is taken
// only when the filter (may_beat) admits it. With a second bound the pair's
// distance is the larger of the two lower bounds (both hold), so a pair the
// filter skips for either bound has a margin >= t.margin (filter_sound, and
// the margin of the larger distance is never smaller).
void track_column(const ssm_monitor& m, const HumanSoA& h, const double* d2c, double rx, double ry,
                  double rz, uint32_t p, uint32_t j, Tracker& t) {
    for (uint32_t i = 0; i < m.cfg.n_human; ++i) {
        if (h.active[i] == 0u) {
            continue;
        }
        const double d2 = d2c[i];
        const double bb = ((m.s_d_m[j][i] + h.ext[i]) + t.margin) + kSlack;
        if (!may_beat(d2, bb)) {  // cannot beat the current smallest margin
            continue;
        }
        double d = __builtin_sqrt(d2) - h.ext[i];
        bool reach = false;
        if (h.alt[i] != 0u) {
            const double a2 = dist2_alt(h, i, rx, ry, rz);
            const double ab = ((m.s_d_m[j][i] + h.aext[i]) + t.margin) + kSlack;
            if (!may_beat(a2, ab)) {
                continue;
            }
            const double da = __builtin_sqrt(a2) - h.aext[i];
            if (da >= d) {  // a tie names the reach bound
                d = da;
                reach = true;
            }
        }
        consider(t, d - m.s_d_m[j][i], d, p, i, j, reach);
    }
}

// Vectors of kLanes doubles (internal.hpp, REQ-KER-074) and the matching
// comparison masks (GCC/Clang vector extensions, no header). Lane-wise IEEE
// arithmetic, identical to the scalar expressions (no contraction:
// -ffp-contract=off), so the lane count changes no result.
typedef double vd __attribute__((vector_size(8 * kLanes)));
typedef int64_t vl __attribute__((vector_size(8 * kLanes)));
inline vd loadv(const double* p) {
    vd v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
// The lanes of a comparison mask as bits, lane k in bit k (one movemask on
// x86), and whether some lane is set.
inline uint32_t lane_bits(vl m) {
#if defined(__AVX__)
    return static_cast<uint32_t>(__builtin_ia32_movmskpd256(reinterpret_cast<vd>(m)));
#elif defined(__SSE2__)
    return static_cast<uint32_t>(__builtin_ia32_movmskpd(reinterpret_cast<vd>(m)));
#else
    uint32_t a = 0u;
    for (uint32_t k = 0; k < kLanes; ++k) {
        a |= static_cast<uint32_t>(m[k] != 0) << k;
    }
    return a;
#endif
}
inline bool anyv(vl m) { return lane_bits(m) != 0u; }
constexpr uint32_t kAllLanes = (1u << kLanes) - 1u;
// Lane-wise square root: correctly rounded (IEEE), as __builtin_sqrt.
inline vd sqrtv(vd v) {
#if defined(__AVX__)
    return __builtin_ia32_sqrtpd256(v);
#elif defined(__SSE2__)
    return __builtin_ia32_sqrtpd(v);
#else
    vd r = v;
    for (uint32_t k = 0; k < kLanes; ++k) {
        r[k] = __builtin_sqrt(v[k]);
    }
    return r;
#endif
}
static_assert(SSM_MAX_HUMAN_TYPES % kLanes == 0u, "human capacity must be a multiple of the lanes");

// track_column for a person with every keypoint present (ext 0, no second
// bound), on the mode pass's squared distances (recomputed here, the same
// expression), a lane group at a time: the filter (may_beat, lane-wise, with
// the margin t0 at the group's start; filter_sound_present) admits the
// lanes whose margin may be below t0; when it admits some, the group's
// square roots and margins are computed lane-wise (the same IEEE operations
// as track_column's, so the same bits) and each admitted lane is considered
// in order. A lane it skips has a margin >= t0 >= the margin by then, so it
// could not replace the tracker: the result is the smallest margin of the
// column, the first of bit-identical ones (REQ-KER-008).
void track_present(const ssm_monitor& m, const HumanSoA& h, double rx, double ry, double rz,
                   uint32_t nh, uint32_t p, uint32_t j, Tracker& t) {
    const double* td = m.s_d_m[j];
    const uint32_t n = m.cfg.n_human;
    for (uint32_t i = 0; i < nh; i += kLanes) {
        const vd dx = loadv(h.x + i) - rx;
        const vd dy = loadv(h.y + i) - ry;
        const vd dz = loadv(h.z + i) - rz;
        const vd d2 = dx * dx + dy * dy + dz * dz;  // the mode pass's squared distances
        const vd s = loadv(td + i);
        const vd bb = (s + t.margin) + kSlack;
        // Every lane's bb >= kLeast when fl(t0 + kSlack) >= kLeast (S_d >= 0,
        // monotone rounding), so may_beat is d2 < bb * bb; otherwise every
        // lane is admitted.
        const bool small = !(t.margin + kSlack >= kLeast);
        const uint32_t bits = small ? kAllLanes : lane_bits(d2 < bb * bb);  // may_beat
        if (bits == 0u) {
            continue;
        }
        const vd d = sqrtv(d2);
        const vd margin = d - s;
        for (uint32_t k = 0; k < kLanes && i + k < n; ++k) {
            if (((bits >> k) & 1u) != 0u) {
                consider(t, margin[k], d[k], p, i + k, j, false);
            }
        }
    }
}

// The lane-wise smallest squared distance of column (rx, ry, rz), as
// eval_column computes it (lanes past n_human repeat the last type).
inline vd column_min(const HumanSoA& h, double rx, double ry, double rz, uint32_t nh) {
    vd lo = vd{} + kFar;  // above every squared distance in range
    for (uint32_t i = 0; i < nh; i += kLanes) {
        const vd dx = loadv(h.x + i) - rx;
        const vd dy = loadv(h.y + i) - ry;
        const vd dz = loadv(h.z + i) - rz;
        const vd d2 = dx * dx + dy * dy + dz * dz;  // as dist2(), for the minimum
        lo = d2 < lo ? d2 : lo;
    }
    return lo;
}

// The modes of one column (REQ-KER-005: equality counts as a violation),
// OR-reduced into the person's masks, and its exact pass when the bound
// below admits it.
struct Masks {
    vl stop, red, stop_h, red_h;
};
template <bool kRelaxed>
void eval_column(const ssm_monitor& m, const HumanSoA& h, double rx, double ry, double rz,
                 uint32_t nh, uint32_t p, uint32_t j, double b2, Masks& k, Tracker& t) {
    const double* td2 = m.s_d2[j];
    const double* tr2 = m.s_d_red2[j];
    const double* tdh2 = m.s_d_hys2[j];
    const double* trh2 = m.s_d_red_hys2[j];
    vd lo = vd{} + kFar;  // above every squared distance in range
    for (uint32_t i = 0; i < nh; i += kLanes) {
        const vd dx = loadv(h.x + i) - rx;
        const vd dy = loadv(h.y + i) - ry;
        const vd dz = loadv(h.z + i) - rz;
        const vd d2 = dx * dx + dy * dy + dz * dz;  // as dist2()
        k.stop |= d2 <= loadv(td2 + i);
        k.red |= d2 <= loadv(tr2 + i);
        if (kRelaxed) {
            k.stop_h |= d2 <= loadv(tdh2 + i);
            k.red_h |= d2 <= loadv(trh2 + i);
        }
        lo = d2 < lo ? d2 : lo;
    }
    if (anyv(lo < b2)) {
        track_present(m, h, rx, ry, rz, nh, p, j, t);
    }
}

// Every pair of one person: REQ-KER-004..006. Fast form for a person with
// every keypoint present: precomputed squared thresholds, kLanes lanes. Lanes
// past n_human repeat the last type (init pads the tables the same way), so
// they change nothing. The modes are OR-reduced over the whole person. The
// hysteresis level is computed only when it can matter (kRelaxed): the
// caller passes false when the mode is NORMAL or the hysteresis margin is 0
// (then relaxed equals raw).
//
// The exact pass (track_present) runs for a column only when the filter
// admits its nearest keypoint with the column's largest S_d (s_d_max_m) in
// place of each pair's: B = fl(fl(S_max + mb) + kSlack) (mb: the smallest
// margin so far), b2 = fl(B * B), or b2 = kFar * kFar (above every squared
// distance, so every column runs) when B < kLeast. A column whose smallest
// squared distance lo >= b2 has no pair whose margin may be below mb
// (filter_sound_present with Sx = S_max, every S_d of the column <= S_max),
// so skipping it changes nothing. (Lanes past n_human repeat the last type,
// so lo is a real keypoint's.)
//
// Most columns need less than eval_column (the same results, less work):
// when b2 exceeds the column's largest
// squared table value (s_cmp_max2, s_cmp_max_hys2 with kRelaxed), the
// column's smallest squared distance lo decides first. If lo >= b2,
// every squared distance lies above every threshold it would be compared
// with (no violation) and eval_column's own bound test fails: nothing to
// do. If the largest table value < lo < b2, there is no violation
// either and only the exact pass runs, as eval_column would run it. The
// common column (a person clear of it) so costs one comparison per lane
// group instead of two or four.
template <bool kRelaxed>
void eval_present(const ssm_monitor& m, const RobotSoA& r, const HumanSoA& h, uint32_t p, Eval& e) {
    const uint32_t nh = (m.cfg.n_human + kLanes - 1u) / kLanes * kLanes;
    Masks k{};
    const double* cmax = kRelaxed ? m.s_cmp_max_hys2 : m.s_cmp_max2;
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        const double rx = r.x[j], ry = r.y[j], rz = r.z[j];
        const double bound = (m.s_d_max_m[j] + e.best.margin) + kSlack;
        const double b2 = bound < kLeast ? kFar * kFar : bound * bound;
        // See above: with b2 > cmax[j], lo decides first.
        if (b2 > cmax[j]) {
            const vd lo = column_min(h, rx, ry, rz, nh);
            if (!anyv(lo < b2)) {
                continue;
            }
            if (!anyv(lo <= cmax[j])) {
                track_present(m, h, rx, ry, rz, nh, p, j, e.best);
                continue;
            }
        }
        eval_column<kRelaxed>(m, h, rx, ry, rz, nh, p, j, b2, k, e.best);
    }
    const uint32_t raw = level_of(anyv(k.stop), anyv(k.red));
    e.raw = mode_min(e.raw, raw);
    e.relaxed = mode_min(e.relaxed, kRelaxed ? level_of(anyv(k.stop_h), anyv(k.red_h)) : raw);
}

// General form: bounded missing keypoints (ext > 0) and unbounded ones
// (inactive). Thresholds are widened by ext and squared here, with the same
// functions as at init (REQ-KER-024, REQ-KER-032).
void eval_general(const ssm_monitor& m, const RobotSoA& r, const HumanSoA& h, uint32_t p, Eval& e) {
    const uint32_t nh = m.cfg.n_human;
    const double hys = m.cfg.hysteresis_m;
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        const double rx = r.x[j], ry = r.y[j], rz = r.z[j];
        bool stop = false, red = false, stop_h = false, red_h = false;
        double d2c[SSM_MAX_HUMAN_TYPES];
        for (uint32_t i = 0; i < nh; ++i) {
            if (h.active[i] == 0u) {
                continue;
            }
            const double d2 = dist2(h, i, rx, ry, rz);
            d2c[i] = d2;
            const double td = m.s_d_m[j][i] + h.ext[i];
            const double tr = m.s_d_red_m[j][i] + h.ext[i];
            bool s = d2 <= inflate_sq(td);
            bool rd = d2 <= inflate_sq(tr);
            bool sh = d2 <= inflate_sq(td + hys);
            bool rh = d2 <= inflate_sq(tr + hys);
            if (h.alt[i] != 0u) {  // violated only when both bounds are (REQ-KER-072)
                const double a2 = dist2_alt(h, i, rx, ry, rz);
                const double ta = m.s_d_m[j][i] + h.aext[i];
                const double tra = m.s_d_red_m[j][i] + h.aext[i];
                s = s && a2 <= inflate_sq(ta);
                rd = rd && a2 <= inflate_sq(tra);
                sh = sh && a2 <= inflate_sq(ta + hys);
                rh = rh && a2 <= inflate_sq(tra + hys);
            }
            stop = stop || s;
            red = red || rd;
            stop_h = stop_h || sh;
            red_h = red_h || rh;
        }
        e.raw = mode_min(e.raw, level_of(stop, red));
        e.relaxed = mode_min(e.relaxed, level_of(stop_h, red_h));
        track_column(m, h, d2c, rx, ry, rz, p, j, e.best);
    }
}

// The nearest present skeleton neighbour of missing type i under the
// skeleton policy (REQ-KER-024), its path length in len; SSM_NO_INDEX if none.
uint32_t nearest_present(const ssm_monitor& m, const ssm_person& person, uint32_t i, double& len) {
    const ssm_config& c = m.cfg;
    uint32_t best = SSM_NO_INDEX;
    if (c.missing_policy == SSM_MISSING_SKELETON) {
        for (uint32_t n = 0; n < c.n_human; ++n) {
            const double l = m.path_m[i][n];
            if (n != i && l > 0.0 && present(person.kp[n], c.min_confidence) &&
                (best == SSM_NO_INDEX || l < len)) {
                best = n;
                len = l;
            }
        }
    }
    return best;
}

// The track slot of a tracked person (REQ-KER-072), or SSM_NO_INDEX for an
// untracked one (id 0) or an id the last accepted step did not have.
uint32_t find_track(const ssm_monitor& m, uint32_t id) {
    for (uint32_t s = 0; s < SSM_MAX_PERSONS; ++s) {
        if (id != 0u && m.track_id[s] == id) {
            return s;
        }
    }
    return SSM_NO_INDEX;
}

// The reachability bound of keypoint type i of track `slot` at capture time
// `now`: true with its widening v_h (now - t_last) in `ext` when it was seen
// within the gap. now >= t_last: the time check accepted this step's capture
// time, which is never before an accepted one (REQ-KER-021).
// Implements: REQ-KER-072
bool reach_of(const ssm_monitor& m, uint32_t slot, uint32_t i, int64_t now, double& ext) {
    if (slot == SSM_NO_INDEX || m.track_seen[slot][i] == 0u) {
        return false;
    }
    const uint64_t age = static_cast<uint64_t>(now) - static_cast<uint64_t>(m.track_t_ns[slot][i]);
    if (age > static_cast<uint64_t>(m.reach_gap_ns)) {
        return false;
    }
    ext = m.cfg.reach_speed_m_s * (static_cast<double>(age) * 1e-9);
    return true;
}

// One person's rows (REQ-KER-024): each missing keypoint takes its nearest
// present skeleton neighbour's position and the path length as ext, or is
// unbounded (inactive: the person gives STOP).
void build_human(const ssm_monitor& m, const ssm_person& person, uint32_t p, int64_t capture_ns,
                 HumanSoA& h, Eval& e) {
    const ssm_config& c = m.cfg;
    const uint32_t slot = find_track(m, person.id);
    for (uint32_t i = 0; i < c.n_human; ++i) {
        const ssm_human_keypoint& k = person.kp[i];
        h.active[i] = 1u;
        h.alt[i] = 0u;
        h.ext[i] = 0.0;
        h.own[i] = 1u;
        uint32_t src = i;
        if (!present(k, c.min_confidence)) {
            h.own[i] = 0u;
            // Missing: nearest present neighbour along the limbs (REQ-KER-024).
            double best_len = 0.0;
            const uint32_t best = nearest_present(m, person, i, best_len);
            double reach = 0.0;
            if (c.missing_policy == SSM_MISSING_SKELETON &&
                reach_of(m, slot, i, capture_ns, reach)) {
                // Seen within the gap: where it was last seen, widened by the
                // human's reach (REQ-KER-072), as a second bound beside the
                // skeleton's; alone (as both rows) when there is no skeleton
                // bound. A larger v_h only widens it, so it never relaxes.
                e.flags |= SSM_FLAG_MISSING_REACH;
                h.alt[i] = 1u;
                h.aext[i] = reach;
                h.ax[i] = m.track_p[slot][i].x_m;
                h.ay[i] = m.track_p[slot][i].y_m;
                h.az[i] = m.track_p[slot][i].z_m;
                if (best == SSM_NO_INDEX) {
                    h.ext[i] = reach;
                    h.x[i] = h.ax[i];
                    h.y[i] = h.ay[i];
                    h.z[i] = h.az[i];
                    continue;
                }
            }
            if (best == SSM_NO_INDEX) {
                h.active[i] = 0u;
                e.raw = SSM_MODE_STOP;
                e.relaxed = SSM_MODE_STOP;
                if ((e.flags & SSM_FLAG_MISSING_UNBOUNDED) == 0u) {
                    e.unbounded_person = p;
                    e.unbounded_human = i;
                }
                e.flags |= SSM_FLAG_MISSING_UNBOUNDED;
            } else {
                e.flags |= SSM_FLAG_MISSING_BOUNDED;
                src = best;
                h.ext[i] = best_len;
            }
        }
        h.x[i] = person.kp[src].p.x_m;
        h.y[i] = person.kp[src].p.y_m;
        h.z[i] = person.kp[src].p.z_m;
    }
}

// One person's pairs, on its positions as read_person left them in h; the
// general form rebuilds every row when a keypoint is missing.
// Implements: REQ-KER-024
void eval_person(const ssm_monitor& m, const RobotSoA& r, const ssm_person& person, uint32_t p,
                 int64_t capture_ns, bool all_present, HumanSoA& h, Eval& e) {
    const ssm_config& c = m.cfg;
    if (all_present) {
        if (m.mode != SSM_MODE_NORMAL && c.hysteresis_m > 0.0) {
            eval_present<true>(m, r, h, p, e);
        } else {
            eval_present<false>(m, r, h, p, e);
        }
    } else {
        build_human(m, person, p, capture_ns, h, e);
        eval_general(m, r, h, p, e);
    }
}

// Implements: REQ-KER-073
// The column of the directed speed table for a present human keypoint at
// (hx, hy, hz) and robot keypoint j: the first q whose test holds, which
// proves the robot's speed toward the keypoint at most (q/8) v_r
// (proofs/coq/Directed.v direction_sound, for the expressions exactly as
// written here); SSM_SPEED_DIRECTIONS (the undirected table) otherwise, and
// when the two are closer than 2^-20 m.
uint32_t direction_of(const ssm_monitor& m, const RobotSoA& r, uint32_t j, double hx, double hy,
                      double hz) {
    const double dx = hx - r.x[j];
    const double dy = hy - r.y[j];
    const double dz = hz - r.z[j];
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (!(d2 >= 0x1p-40)) {
        return SSM_SPEED_DIRECTIONS;
    }
    const double a = r.vx[j] * dx + r.vy[j] * dy + r.vz[j] * dz;
    const double l = __builtin_sqrt(d2);
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
        if (a <= m.dir_w[q] * l) {
            return q;
        }
    }
    return SSM_SPEED_DIRECTIONS;
}

// The protective separation distance of level k for the pair (i, j): the
// directed column when the robot's velocities are used and the keypoint is
// present; the undirected table otherwise (a bounded keypoint's direction
// is unknown).
double level_sp(const ssm_monitor& m, const RobotSoA& r, const HumanSoA& h, uint32_t i, uint32_t j,
                uint32_t k) {
    if (r.has_v == 0u || h.own[i] == 0u) {
        return m.cfg.speed_s_p_m[k];
    }
    const uint32_t q = direction_of(m, r, j, h.x[i], h.y[i], h.z[i]);
    return q < SSM_SPEED_DIRECTIONS ? m.cfg.speed_s_p_dir_m[q][k] : m.cfg.speed_s_p_m[k];
}

// The iso15066 policy (REQ-KER-071). True when every pair of every person
// clears the thresholds of level k plus hys, by the comparison proved in
// proofs/gappa/decision.g. Runs only when no keypoint is unbounded
// (decide_iso gives level 0 then), so every row is active.
bool all_clear(const ssm_monitor& m, const RobotSoA& r, const ssm_human_input& human, uint32_t k,
               double hys) {
    const ssm_config& c = m.cfg;
    for (uint32_t p = 0; p < human.n_persons; ++p) {
        HumanSoA h;
        Eval scratch;
        scratch.flags = 0u;
        build_human(m, human.persons[p], p, human.capture_ns, h, scratch);
        for (uint32_t j = 0; j < c.n_robot; ++j) {
            for (uint32_t i = 0; i < c.n_human; ++i) {
                const double d2 = dist2(h, i, r.x[j], r.y[j], r.z[j]);
                const double sp = level_sp(m, r, h, i, j, k);
                const double td = sep_level(c, i, j, m.pair_extra_m[j][i], sp) + h.ext[i];
                bool in = d2 <= inflate_sq(td + hys);
                if (h.alt[i] != 0u) {  // clear when either bound clears (REQ-KER-072)
                    const double a2 = dist2_alt(h, i, r.x[j], r.y[j], r.z[j]);
                    const double ta = sep_level(c, i, j, m.pair_extra_m[j][i], sp) + h.aext[i];
                    in = in && a2 <= inflate_sq(ta + hys);
                }
                if (in) {
                    return false;
                }
            }
        }
    }
    return true;
}

// Implements: REQ-KER-071
// The largest level in [0, top] whose distance every pair clears (level 0
// needs nothing: the robot stands). Clearing is monotone in the level (the
// table never decreases and rounding is monotone), so a bisection finds it.
// The first probe is `hint` (the estimate from the smallest-margin pair) and
// the second its neighbour, so an exact estimate costs two passes (one at the
// top level); then plain bisection: at most 9 passes for 65 levels (bounded).
uint32_t clear_level(const ssm_monitor& m, const RobotSoA& r, const ssm_human_input& human,
                     uint32_t top, double hys, uint32_t hint) {
    uint32_t lo = 0u, hi = top;  // lo clears; every level above hi fails
    uint32_t probe = hint;
    for (uint32_t pass = 0u; lo < hi; ++pass) {
        uint32_t mid = lo + (hi - lo + 1u) / 2u;
        if (pass < 2u && probe > lo) {
            mid = probe;
        }
        if (all_clear(m, r, human, mid, hys)) {
            lo = mid;
            probe = mid + 1u;
        } else {
            hi = mid - 1u;
            probe = hi;
        }
    }
    return lo;
}

// The estimate: the highest level whose distance is below the smallest-margin
// pair's budget d - (S_d - S_p) (its distance less its offsets), less hys.
// Only a starting point for clear_level, which decides by the proved
// comparison; `top` when nobody is near.
uint32_t level_hint(const ssm_monitor& m, const Tracker& t, uint32_t top, double hys) {
    if (t.set == 0u) {
        return top;
    }
    const double budget = (t.margin + m.cfg.s_p_m) - hys;
    for (uint32_t k = top; k > 0u; --k) {
        if (m.cfg.speed_s_p_m[k] < budget) {
            return k;
        }
    }
    return 0u;
}

// Level k commands the fraction k / (n_speed_levels - 1); below the minimum
// useful fraction, 0.
double level_fraction(const ssm_config& c, uint32_t k) {
    return static_cast<double>(k) / static_cast<double>(c.n_speed_levels - 1u);
}
uint32_t useful(const ssm_config& c, uint32_t k) {
    return level_fraction(c, k) < c.min_speed_fraction ? 0u : k;
}
uint32_t mode_of_level(const ssm_config& c, uint32_t k) {
    return k == 0u ? SSM_MODE_STOP
                   : (k + 1u == c.n_speed_levels ? SSM_MODE_NORMAL : SSM_MODE_REDUCED);
}

inline bool coord_ok(double v) { return abs_of(v) <= SSM_MAX_COORD_M; }

// Fast gate on bit patterns, immune to floating-point flags: for |v|, the
// unsigned order of the magnitude bits is the numeric order, and NaN and
// infinity lie above every finite value. True when v is finite and |v| <= lim.
constexpr int64_t kMagBits = 0x7FFFFFFFFFFFFFFF;
inline uint64_t mag_bits(double v) { return bits_of(v) & static_cast<uint64_t>(kMagBits); }
static_assert(offsetof(ssm_human_keypoint, p) == 0u && sizeof(ssm_vec3) == 3u * sizeof(double) &&
                  offsetof(ssm_human_keypoint, confidence) == 3u * sizeof(double),
              "read_person reads x, y, z and confidence as four consecutive doubles");
inline int64_t over(double v, uint64_t lim_bits) {
    return static_cast<int64_t>(mag_bits(v) > lim_bits);
}

// Detailed classification (REQ-KER-020); runs only when the fast gate fails.
uint32_t classify_inputs(const ssm_monitor& m, const ssm_human_input& h, const ssm_robot_input& r,
                         uint32_t np) {
    uint32_t f = 0u;
    for (uint32_t p = 0; p < np; ++p) {
        for (uint32_t i = 0; i < m.cfg.n_human; ++i) {
            const ssm_human_keypoint& k = h.persons[p].kp[i];
            const bool fin = is_finite(k.p.x_m) && is_finite(k.p.y_m) && is_finite(k.p.z_m) &&
                             is_finite(k.confidence);
            if (!fin) {
                f |= SSM_FAULT_NONFINITE;
            } else if (k.valid == 1u) {
                if (!coord_ok(k.p.x_m) || !coord_ok(k.p.y_m) || !coord_ok(k.p.z_m)) {
                    f |= SSM_FAULT_RANGE;
                }
                if (k.confidence < 0.0 || k.confidence > 1.0) {
                    f |= SSM_FAULT_INPUT;
                }
            }
            if (k.valid > 1u) {
                f |= SSM_FAULT_INPUT;
            }
        }
    }
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        const ssm_vec3& v = r.kp[j];
        if (!is_finite(v.x_m) || !is_finite(v.y_m) || !is_finite(v.z_m)) {
            f |= SSM_FAULT_NONFINITE;
        } else if (!coord_ok(v.x_m) || !coord_ok(v.y_m) || !coord_ok(v.z_m)) {
            f |= SSM_FAULT_RANGE;
        }
    }
    return f;
}

// The gate's accumulators over one person (read_person).
struct Gate {
    vl bad;          // sign bit set: some value failed
    vl conf_ok;      // lane-wise: every confidence >= min_confidence so far
    uint32_t v_or;   // the valid flags ORed (above 1: some flag above 1)
    uint32_t v_and;  // the valid flags ANDed
};

// kLanes keypoints k[0..kLanes) into lane group i of h, through the gate g.
// On bit patterns, immune to floating-point flags: for a magnitude (sign
// cleared; NaN and infinity above every finite value) and a limit, both
// below 2^63, lim - mag is negative exactly when mag > lim, so the gate is
// the sign bit of an OR of such differences: the coordinates against
// 100 m, the confidence against 1 and its own sign (a negative confidence,
// -0 included), as over() and the unsigned test bits_of(c) > bits_of(1.0).
inline void read_group(const ssm_human_keypoint* const* k, uint32_t i, int64_t slim, vd mc,
                       HumanSoA& h, Gate& g) {
    const int64_t sone = static_cast<int64_t>(bits_of(1.0));
    const vl mag = vl{} + kMagBits;
    for (uint32_t q = 0; q < kLanes; ++q) {
        g.v_or |= k[q]->valid;
        g.v_and &= k[q]->valid;
    }
#if defined(__AVX__)
    // x, y, z and confidence of four keypoints, transposed.
    vl w0, w1, w2, w3;
    __builtin_memcpy(&w0, k[0], sizeof w0);
    __builtin_memcpy(&w1, k[1], sizeof w1);
    __builtin_memcpy(&w2, k[2], sizeof w2);
    __builtin_memcpy(&w3, k[3], sizeof w3);
    const vl t0 = __builtin_shufflevector(w0, w1, 0, 4, 2, 6);  // x0 x1 z0 z1
    const vl t1 = __builtin_shufflevector(w0, w1, 1, 5, 3, 7);  // y0 y1 c0 c1
    const vl t2 = __builtin_shufflevector(w2, w3, 0, 4, 2, 6);
    const vl t3 = __builtin_shufflevector(w2, w3, 1, 5, 3, 7);
    const vl x = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    const vl z = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    const vl y = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    const vl cf = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
#else
    // x and y, z and confidence of two keypoints, transposed.
    vl a0, b0, a1, b1;
    __builtin_memcpy(&a0, &k[0]->p.x_m, sizeof a0);
    __builtin_memcpy(&b0, &k[0]->p.z_m, sizeof b0);
    __builtin_memcpy(&a1, &k[1]->p.x_m, sizeof a1);
    __builtin_memcpy(&b1, &k[1]->p.z_m, sizeof b1);
    const vl x = __builtin_shufflevector(a0, a1, 0, 2);
    const vl y = __builtin_shufflevector(a0, a1, 1, 3);
    const vl z = __builtin_shufflevector(b0, b1, 0, 2);
    const vl cf = __builtin_shufflevector(b0, b1, 1, 3);
#endif
    g.bad |=
        ((slim - (x & mag)) | (slim - (y & mag)) | (slim - (z & mag)) | (sone - (cf & mag)) | cf);
    __builtin_memcpy(h.x + i, &x, sizeof x);
    __builtin_memcpy(h.y + i, &y, sizeof y);
    __builtin_memcpy(h.z + i, &z, sizeof z);
    vd cd;
    __builtin_memcpy(&cd, &cf, sizeof cd);
    g.conf_ok &= cd >= mc;
}

// One person's keypoints, read once: the fast gate (REQ-KER-020), nonzero
// when some coordinate may be out of range or non-finite, some confidence
// may lie outside [0, 1], or some valid flag is above 1 (conservative: also
// flags out-of-range coordinates of invalid slots, which the detailed pass
// then accepts); the positions into h, the last lane group padded with
// copies of the last type (see eval_present); and in all_present whether
// every keypoint is present (REQ-KER-024).
int64_t read_person(const ssm_monitor& m, const ssm_person& person, uint64_t lim, HumanSoA& h,
                    bool& all_present) {
    const uint32_t n = m.cfg.n_human;
    const int64_t slim = static_cast<int64_t>(lim);
    const vd mc = vd{} + m.cfg.min_confidence;
    Gate g{vl{}, vl{} - 1, 0u, 1u};
    const ssm_human_keypoint* k[kLanes];
    uint32_t i = 0;
    for (; i + kLanes <= n; i += kLanes) {  // whole lane groups
        for (uint32_t q = 0; q < kLanes; ++q) {
            k[q] = &person.kp[i + q];
        }
        read_group(k, i, slim, mc, h, g);
    }
    if (i < n) {  // the last group, padded with the last type
        for (uint32_t q = 0; q < kLanes; ++q) {
            k[q] = &person.kp[i + q < n ? i + q : n - 1u];
        }
        read_group(k, i, slim, mc, h, g);
    }
    // A valid flag above 1 is a fault (the gate flags it); with every flag 0
    // or 1, v_and is 1 exactly when all are 1.
    all_present = g.v_and == 1u && !anyv(~g.conf_ok);
    return static_cast<int64_t>(g.v_or > 1u) | static_cast<int64_t>(anyv(g.bad < 0));
}

// Input checks: returns SSM_FAULT_* bits.
// Implements: REQ-KER-020, REQ-KER-031
uint32_t check_inputs(const ssm_monitor& m, const ssm_human_input& h, const ssm_robot_input& r) {
    uint32_t f = 0u;
    const uint32_t np = h.n_persons <= SSM_MAX_PERSONS ? h.n_persons : SSM_MAX_PERSONS;
    if (h.n_persons > SSM_MAX_PERSONS) {
        f |= SSM_FAULT_INPUT;
    }
    if (r.n_keypoints != m.cfg.n_robot) {
        f |= SSM_FAULT_INPUT;
    }
    const uint64_t lim = bits_of(SSM_MAX_COORD_M);
    int64_t bad = 0;
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        bad |= over(r.kp[j].x_m, lim) | over(r.kp[j].y_m, lim) | over(r.kp[j].z_m, lim);
    }
    if (bad != 0) {
        f |= classify_inputs(m, h, r, np);
    }
    return f;
}

// Every person's keypoints through the gate (read_person), and with
// `evaluate` (the other checks passed: at most SSM_MAX_PERSONS persons, a
// checked robot) every person's pairs, each person evaluated only after its
// own gate. The first gate that flags runs the detailed classification of
// the whole input (REQ-KER-020), so the fault bits are those of checking
// everything first; a fault ends the evaluation and is returned.
// Implements: REQ-KER-020
uint32_t eval_persons(const ssm_monitor& m, const RobotSoA& r, const ssm_human_input& human,
                      const ssm_robot_input& robot, bool evaluate, Eval& e) {
    const uint64_t lim = bits_of(SSM_MAX_COORD_M);
    const uint32_t np = human.n_persons <= SSM_MAX_PERSONS ? human.n_persons : SSM_MAX_PERSONS;
    bool classified = false;
    for (uint32_t p = 0; p < np; ++p) {
        HumanSoA h;
        bool all_present = false;
        if (read_person(m, human.persons[p], lim, h, all_present) != 0 && !classified) {
            classified = true;
            const uint32_t f = classify_inputs(m, human, robot, np);
            if (f != 0u) {
                return f;
            }
        }
        if (evaluate) {
            eval_person(m, r, human.persons[p], p, human.capture_ns, all_present, h, e);
        }
    }
    return 0u;
}

// Implements: REQ-KER-073
// Robot keypoint velocities, when given: finite, each component within
// SSM_MAX_VELOCITY_M_S, and for a directed-speed cell no faster than its v_r:
// fl(|v|^2) <= dir_v2 proves |v| <= v_r (proofs/coq/Directed.v
// velocity_check_sound, for the expression exactly as written here).
uint32_t check_velocity(const ssm_monitor& m, const ssm_robot_input& r) {
    if (r.has_velocity == 0u) {
        return 0u;
    }
    if (r.has_velocity != 1u) {
        return SSM_FAULT_INPUT;
    }
    uint32_t f = 0u;
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        const double vx = r.v[j].x_m;
        const double vy = r.v[j].y_m;
        const double vz = r.v[j].z_m;
        if (!is_finite(vx) || !is_finite(vy) || !is_finite(vz)) {
            f |= SSM_FAULT_NONFINITE;
        } else if (!(abs_of(vx) <= SSM_MAX_VELOCITY_M_S) || !(abs_of(vy) <= SSM_MAX_VELOCITY_M_S) ||
                   !(abs_of(vz) <= SSM_MAX_VELOCITY_M_S)) {
            f |= SSM_FAULT_RANGE;
        } else {
            const double v2 = vx * vx + vy * vy + vz * vz;
            if (m.cfg.directed_speed == 1u && !(v2 <= m.dir_v2)) {
                f |= SSM_FAULT_RANGE;
            }
        }
    }
    return f;
}

// Two persons of one step with the same tracking id: the tracks would mix
// them, so the input is refused (REQ-KER-072).
uint32_t check_ids(const ssm_human_input& h) {
    const uint32_t np = h.n_persons <= SSM_MAX_PERSONS ? h.n_persons : SSM_MAX_PERSONS;
    for (uint32_t p = 0; p < np; ++p) {
        for (uint32_t q = 0; q < p; ++q) {
            if (h.persons[p].id != 0u && h.persons[p].id == h.persons[q].id) {
                return SSM_FAULT_INPUT;
            }
        }
    }
    return 0u;
}

// After an accepted step (REQ-KER-072): the tracks become this step's tracked
// persons; a present keypoint is recorded where and when it was seen, a
// missing one keeps its last sighting; tracks of absent ids are dropped.
void update_tracks(ssm_monitor& m, const ssm_human_input& h) {
    const ssm_config& c = m.cfg;
    uint32_t keep[SSM_MAX_PERSONS];  // the old slot of each person, or SSM_NO_INDEX
    for (uint32_t p = 0; p < SSM_MAX_PERSONS; ++p) {
        keep[p] = p < h.n_persons ? find_track(m, h.persons[p].id) : SSM_NO_INDEX;
    }
    for (uint32_t s = 0; s < SSM_MAX_PERSONS; ++s) {
        bool used = false;
        for (uint32_t p = 0; p < h.n_persons; ++p) {
            used = used || keep[p] == s;
        }
        if (!used) {
            m.track_id[s] = 0u;
        }
    }
    for (uint32_t p = 0; p < h.n_persons; ++p) {
        const ssm_person& person = h.persons[p];
        uint32_t s = keep[p];
        // A new id takes the first free slot (there is one: at most
        // SSM_MAX_PERSONS distinct ids, and the absent ones were freed).
        for (uint32_t f = 0; f < SSM_MAX_PERSONS; ++f) {
            if (s == SSM_NO_INDEX && person.id != 0u && m.track_id[f] == 0u) {
                s = f;
                m.track_id[s] = person.id;
                for (uint32_t i = 0; i < c.n_human; ++i) {
                    m.track_seen[s][i] = 0u;
                }
            }
        }
        if (s == SSM_NO_INDEX) {
            continue;  // untracked
        }
        for (uint32_t i = 0; i < c.n_human; ++i) {
            if (present(person.kp[i], c.min_confidence)) {
                m.track_seen[s][i] = 1u;
                m.track_t_ns[s][i] = h.capture_ns;
                m.track_p[s][i] = person.kp[i].p;
            }
        }
    }
}

// Time checks (REQ-KER-021): backwards clock, out-of-order or future data, age.
uint32_t check_time(const ssm_monitor& m, int64_t hc, int64_t rc, int64_t now) {
    uint32_t f = 0u;
    if ((m.have_last & 1u) != 0u && now < m.last_now_ns) {
        f |= SSM_FAULT_TIME;
    }
    if (hc > now || ((m.have_last & 2u) != 0u && hc < m.last_human_ns)) {
        f |= SSM_FAULT_TIME;
    } else if (static_cast<uint64_t>(now) - static_cast<uint64_t>(hc) >
               static_cast<uint64_t>(m.max_human_age_ns)) {
        f |= SSM_FAULT_STALE_HUMAN;
    }
    if (rc > now || ((m.have_last & 4u) != 0u && rc < m.last_robot_ns)) {
        f |= SSM_FAULT_TIME;
    } else if (static_cast<uint64_t>(now) - static_cast<uint64_t>(rc) >
               static_cast<uint64_t>(m.max_robot_age_ns)) {
        f |= SSM_FAULT_STALE_ROBOT;
    }
    return f;
}

double speed_of(uint32_t mode) {
    return mode == SSM_MODE_NORMAL ? 1.0
                                   : (mode == SSM_MODE_REDUCED ? SSM_REDUCED_SPEED_FRACTION : 0.0);
}

// Each robot keypoint's row maxima over the tables (lanes past n_human
// included: they repeat the last type): the largest S_d (s_d_max_m), and the
// largest squared value the mode pass compares with, without and with the
// hysteresis forms (s_cmp_max2, s_cmp_max_hys2; eval_present).
void row_maxima(ssm_monitor& m) {
    for (uint32_t j = 0; j < SSM_MAX_ROBOT_KEYPOINTS; ++j) {
        double mx = m.s_d_m[j][0];
        double c2 = 0.0, ch2 = 0.0;
        for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i) {
            mx = max_of(mx, m.s_d_m[j][i]);
            c2 = max_of(c2, max_of(m.s_d2[j][i], m.s_d_red2[j][i]));
            ch2 = max_of(ch2, max_of(m.s_d_hys2[j][i], m.s_d_red_hys2[j][i]));
        }
        m.s_d_max_m[j] = mx;
        m.s_cmp_max2[j] = c2;
        m.s_cmp_max_hys2[j] = max_of(c2, ch2);
    }
}

// Shortest skeleton paths (Floyd-Warshall, 32^3 bounded). -1 = unconnected.
void skeleton_paths(ssm_monitor& m) {
    for (uint32_t a = 0; a < SSM_MAX_HUMAN_TYPES; ++a) {
        for (uint32_t b = 0; b < SSM_MAX_HUMAN_TYPES; ++b) {
            m.path_m[a][b] = a == b ? 0.0 : -1.0;
        }
    }
    for (uint32_t k = 0; k < m.cfg.n_limbs; ++k) {
        const ssm_limb& l = m.cfg.limbs[k];
        m.path_m[l.a][l.b] = l.max_length_m;
        m.path_m[l.b][l.a] = l.max_length_m;
    }
    for (uint32_t k = 0; k < SSM_MAX_HUMAN_TYPES; ++k) {
        for (uint32_t a = 0; a < SSM_MAX_HUMAN_TYPES; ++a) {
            for (uint32_t b = 0; b < SSM_MAX_HUMAN_TYPES; ++b) {
                const double ak = m.path_m[a][k], kb = m.path_m[k][b];
                if (ak < 0.0 || kb < 0.0) {
                    continue;
                }
                const double via = ak + kb;
                if (m.path_m[a][b] < 0.0 || via < m.path_m[a][b]) {
                    m.path_m[a][b] = via;
                }
            }
        }
    }
}

}  // namespace

void write_stop(ssm_decision* out) {
    if (out != nullptr && out->struct_size == sizeof(ssm_decision)) {
        ssm_decision_init(out);
    }
}

// Implements: REQ-KER-011, REQ-KER-012, REQ-KER-013, REQ-KER-022
ModeState mode_transition(ModeState s, uint32_t raw, uint32_t relaxed, bool fault, int64_t now_ns,
                          int64_t hold_ns) {
    if (fault) {
        s.mode = SSM_MODE_STOP;
        s.pending = 0u;
        return s;
    }
    if (raw < s.mode) {  // more severe: at once, in the same step
        s.mode = raw;
        s.pending = 0u;
        return s;
    }
    if (relaxed <= s.mode) {  // not clear by the hysteresis margin
        s.pending = 0u;
        return s;
    }
    if (s.pending == 0u) {
        s.pending = 1u;
        s.pending_since_ns = now_ns;
        s.pending_mode = relaxed;
    } else {
        s.pending_mode = mode_min(s.pending_mode, relaxed);
    }
    const uint64_t held = static_cast<uint64_t>(now_ns) - static_cast<uint64_t>(s.pending_since_ns);
    if (held >= static_cast<uint64_t>(hold_ns)) {
        s.mode = s.pending_mode;
        s.pending = 0u;
    }
    return s;
}

}  // namespace detail
}  // namespace ssm

using namespace ssm::detail;

extern "C" {

// Implements: REQ-KER-003, REQ-KER-026
ssm_status ssm_monitor_init(ssm_monitor* mon, const ssm_config* cfg, ssm_config_error* err) {
    if (mon == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    mon->magic = 0u;  // not initialised until everything below succeeded
    mon->struct_size = sizeof(ssm_monitor);
    const ssm_status st = validate(cfg, err);
    if (st != SSM_OK) {
        return st;
    }
    mon->cfg = *cfg;
    const ssm_config& c = mon->cfg;
    const double hys = c.hysteresis_m;
    for (uint32_t i = 0; i < SSM_MAX_HUMAN_TYPES; ++i) {
        for (uint32_t j = 0; j < SSM_MAX_ROBOT_KEYPOINTS; ++j) {
            // Types past n_human repeat the last type (lane padding).
            const uint32_t ti = i < c.n_human ? i : c.n_human - 1u;
            double td = 0.0, tr = 0.0;
            if (j < c.n_robot) {
                const double extra = pair_extra(c, ti, j);
                td = sep_d(c, ti, j, extra);
                tr = sep_d_red(c, ti, j, extra);
            }
            mon->s_d_m[j][i] = td;
            mon->s_d_red_m[j][i] = tr;
            mon->s_d2[j][i] = inflate_sq(td);
            mon->s_d_red2[j][i] = inflate_sq(tr);
            mon->s_d_hys2[j][i] = inflate_sq(td + hys);
            mon->s_d_red_hys2[j][i] = inflate_sq(tr + hys);
            mon->pair_extra_m[j][i] = j < c.n_robot ? pair_extra(c, ti, j) : 0.0;
        }
    }
    row_maxima(*mon);
    skeleton_paths(*mon);
    mon->max_human_age_ns = seconds_to_ns(c.max_human_age_s);
    mon->max_robot_age_ns = seconds_to_ns(c.max_robot_age_s);
    mon->hold_ns = seconds_to_ns(c.hold_s);
    mon->reach_gap_ns = seconds_to_ns(c.reach_gap_s);
    // REQ-KER-073 (proofs/coq/Directed.v): q/8 - 2^-20 is exact in binary64
    // (20 significant bits), so dir_w[q] = fl(v_r (q/8 - 2^-20)).
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
        const double phi_k = static_cast<double>(q) * 0.125 - 0x1p-20;
        mon->dir_w[q] = c.speed_v_r_m_s * phi_k;
    }
    const double vr = c.speed_v_r_m_s;
    mon->dir_v2 = (vr * vr) * (1.0 - 0x1p-20);
    mon->latched_faults = 0u;
    mon->has_chain = 0u;
    mon->magic = kMonitorMagic;
    return ssm_monitor_reset(mon);
}

// Implements: REQ-KER-023
ssm_status ssm_monitor_reset(ssm_monitor* mon) {
    if (mon == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (mon->struct_size != sizeof(ssm_monitor)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (mon->magic != kMonitorMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    mon->mode = SSM_MODE_STOP;
    mon->pending = 0u;
    mon->pending_mode = SSM_MODE_STOP;
    mon->pending_since_ns = 0;
    mon->level = 0u;
    mon->level_pending = 0u;
    mon->level_pending_to = 0u;
    mon->reserved = 0u;
    mon->level_pending_since_ns = 0;
    for (uint32_t s = 0; s < SSM_MAX_PERSONS; ++s) {
        mon->track_id[s] = 0u;
    }
    mon->latched_faults = 0u;
    mon->have_last = 0u;
    mon->last_now_ns = mon->last_human_ns = mon->last_robot_ns = 0;
    return SSM_OK;
}

// Implements: REQ-KER-004, REQ-KER-005, REQ-KER-006, REQ-KER-007, REQ-KER-010, REQ-KER-020,
// REQ-KER-009, REQ-KER-021, REQ-KER-025, REQ-KER-026
ssm_status ssm_monitor_step(ssm_monitor* mon, const ssm_human_input* human,
                            const ssm_robot_input* robot, int64_t now_ns, ssm_decision* out) {
    write_stop(out);
    if (mon == nullptr || human == nullptr || robot == nullptr || out == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (mon->struct_size != sizeof(ssm_monitor) || human->struct_size != sizeof(ssm_human_input) ||
        robot->struct_size != sizeof(ssm_robot_input) || out->struct_size != sizeof(ssm_decision)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (mon->magic != kMonitorMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    step_impl(*mon, *human, *robot, now_ns, 0u, *out);
    return SSM_OK;
}

}  // extern "C"

namespace ssm {
namespace detail {

namespace {

// The paper's policy: the mode machine on this step's modes (REQ-KER-011..013).
void decide_paper(ssm_monitor& m, const Eval& e, bool fault, int64_t now_ns) {
    ModeState s{m.mode, m.pending, m.pending_mode, m.pending_since_ns};
    s = mode_transition(s, e.raw, e.relaxed, fault, now_ns, m.hold_ns);
    m.mode = s.mode;
    m.pending = s.pending;
    m.pending_mode = s.pending_mode;
    m.pending_since_ns = s.pending_since_ns;
}

// Implements: REQ-KER-071
// The iso15066 policy: the same machine on speed levels. The
// relaxed level (clear by the hysteresis too) matters only when the raw level
// is above the commanded one, and never exceeds the raw level. Returns the
// raw level.
uint32_t decide_iso(ssm_monitor& m, const RobotSoA& r, const ssm_human_input& human, const Eval& e,
                    bool fault, int64_t now_ns) {
    const ssm_config& c = m.cfg;
    uint32_t raw = 0u, relaxed = 0u;
    if (!fault && (e.flags & SSM_FLAG_MISSING_UNBOUNDED) == 0u) {
        const uint32_t top = c.n_speed_levels - 1u;
        raw = useful(c, clear_level(m, r, human, top, 0.0, level_hint(m, e.best, top, 0.0)));
        relaxed = raw;
        if (raw > m.level && c.hysteresis_m > 0.0) {
            const double hys = c.hysteresis_m;
            relaxed =
                useful(c, clear_level(m, r, human, raw, hys, level_hint(m, e.best, raw, hys)));
        }
    }
    ModeState s{m.level, m.level_pending, m.level_pending_to, m.level_pending_since_ns};
    s = mode_transition(s, raw, relaxed, fault, now_ns, m.hold_ns);
    m.level = s.mode;
    m.level_pending = s.pending;
    m.level_pending_to = s.pending_mode;
    m.level_pending_since_ns = s.pending_since_ns;
    m.mode = mode_of_level(c, m.level);
    m.pending = m.level_pending;
    return raw;
}

// The deciding pair and its threshold: under the paper's policy S_d in STOP,
// S_d_red otherwise; under iso15066 the threshold at the commanded level.
void write_pair(const ssm_monitor& m, const Eval& e, const RobotSoA& r,
                const ssm_human_input& human, ssm_decision& out) {
    if ((e.flags & SSM_FLAG_MISSING_UNBOUNDED) != 0u) {  // implies raw and commanded STOP
        out.has_pair = 1u;
        out.pair.person = e.unbounded_person;
        out.pair.human = e.unbounded_human;
        out.pair.robot = SSM_NO_INDEX;
        return;
    }
    const Tracker& t = e.best;
    if (t.set == 0u) {
        return;
    }
    double thr =
        m.mode == SSM_MODE_STOP ? m.s_d_m[t.robot][t.human] : m.s_d_red_m[t.robot][t.human];
    if (m.cfg.speed_policy == SSM_SPEED_ISO15066) {
        // The pair's own column when its keypoint is present (REQ-KER-073).
        double sp = m.cfg.speed_s_p_m[m.level];
        const ssm_human_keypoint& k = human.persons[t.person].kp[t.human];
        if (r.has_v != 0u && present(k, m.cfg.min_confidence)) {
            const uint32_t q = direction_of(m, r, t.robot, k.p.x_m, k.p.y_m, k.p.z_m);
            sp = q < SSM_SPEED_DIRECTIONS ? m.cfg.speed_s_p_dir_m[q][m.level] : sp;
        }
        thr = sep_level(m.cfg, t.human, t.robot, m.pair_extra_m[t.robot][t.human], sp);
    }
    out.has_pair = 1u;
    out.flags |= t.reach ? SSM_FLAG_PAIR_REACH : 0u;
    out.pair.person = t.person;
    out.pair.human = t.human;
    out.pair.robot = t.robot;
    out.distance_m = t.distance;
    out.threshold_m = thr;
    out.margin_m = t.distance - thr;
}

// An evaluation before any pair: every person's modes start at `mode`.
Eval fresh_eval(uint32_t mode) {
    Eval e;
    e.raw = mode;
    e.relaxed = mode;
    e.flags = 0u;
    e.unbounded_person = e.unbounded_human = SSM_NO_INDEX;
    e.best = Tracker{kFar, 0.0, SSM_NO_INDEX, SSM_NO_INDEX, SSM_NO_INDEX, 0u, false};
    return e;
}

// The robot's keypoints, and their velocities when a directed-speed cell
// gets them (REQ-KER-073), as the passes read them.
void load_robot(const ssm_monitor& m, const ssm_robot_input& robot, RobotSoA& r) {
    for (uint32_t j = 0; j < m.cfg.n_robot; ++j) {
        r.x[j] = robot.kp[j].x_m;
        r.y[j] = robot.kp[j].y_m;
        r.z[j] = robot.kp[j].z_m;
    }
    r.has_v = robot.has_velocity == 1u && m.cfg.directed_speed == 1u ? 1u : 0u;
    for (uint32_t j = 0; r.has_v != 0u && j < m.cfg.n_robot; ++j) {
        r.vx[j] = robot.v[j].x_m;
        r.vy[j] = robot.v[j].y_m;
        r.vz[j] = robot.v[j].z_m;
    }
}

}  // namespace

// The step after the API checks; `extra_faults` carries faults found by the
// caller (the joint checks of ssm_monitor_step_joints).
void step_impl(ssm_monitor& m, const ssm_human_input& human, const ssm_robot_input& robot,
               int64_t now_ns, uint32_t extra_faults, ssm_decision& out) {
    uint32_t faults = check_time(m, human.capture_ns, robot.capture_ns, now_ns);
    faults |= check_inputs(m, human, robot);
    faults |= check_ids(human);
    faults |= check_velocity(m, robot);
    faults |= extra_faults;

    Eval e = fresh_eval(SSM_MODE_NORMAL);
    RobotSoA r;
    r.has_v = 0u;
    const bool evaluate = faults == 0u;
    if (evaluate) {
        load_robot(m, robot, r);
    }
    faults |= eval_persons(m, r, human, robot, evaluate, e);
    if (faults != 0u) {  // nothing of a faulty input's evaluation is kept
        e = fresh_eval(SSM_MODE_STOP);
        r.has_v = 0u;
    }

    if (m.cfg.restart == SSM_RESTART_MANUAL) {
        m.latched_faults |= faults;
    }
    const uint32_t fault_active = faults | m.latched_faults;
    const bool iso = m.cfg.speed_policy == SSM_SPEED_ISO15066;
    uint32_t raw_level = 0u;
    if (iso) {
        raw_level = decide_iso(m, r, human, e, fault_active != 0u, now_ns);
    } else {
        decide_paper(m, e, fault_active != 0u, now_ns);
    }

    if (faults == 0u && m.reach_gap_ns > 0) {
        update_tracks(m, human);
    }

    // Time history keeps the latest accepted values (monotone).
    if ((faults & SSM_FAULT_TIME) == 0u) {
        m.last_now_ns = now_ns;
        m.last_human_ns = human.capture_ns;
        m.last_robot_ns = robot.capture_ns;
        m.have_last = 7u;
    }

    out.mode = m.mode;
    out.raw_mode = iso ? mode_of_level(m.cfg, raw_level) : e.raw;
    out.faults = fault_active;
    out.flags = e.flags | (m.pending != 0u ? SSM_FLAG_HOLDING : 0u) |
                (m.latched_faults != 0u ? SSM_FLAG_LATCHED : 0u);
    out.speed_fraction = iso ? level_fraction(m.cfg, m.level) : speed_of(m.mode);
    write_pair(m, e, r, human, out);
}

}  // namespace detail
}  // namespace ssm
