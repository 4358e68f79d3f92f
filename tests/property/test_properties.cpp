// RapidCheck properties, one per invariant, against the reference model.
// Seed fixed by ctest (RC_PARAMS); a failure prints a reproduce= string.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <vector>

#include "internal.hpp"  // ssm::kernel_internal
#include "ssm/reference/reference_model.hpp"

namespace {

constexpr int64_t kT0 = 1'000'000'000;

double offset_gen() {
    // Mostly ordinary offsets; sometimes 0 or exactly representable values.
    const int kind = *rc::gen::inRange(0, 10);
    if (kind == 0) return 0.0;
    if (kind == 1) return 0.25;
    return *rc::gen::inRange(0, 500000) / 1e6;
}

ssm_config gen_config() {
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = uint32_t(*rc::gen::inRange(1, 19));
    c.n_robot = uint32_t(*rc::gen::inRange(1, 9));
    for (uint32_t i = 0; i < c.n_human; ++i) { c.h_s_m[i] = offset_gen(); c.h_compen_m[i] = offset_gen(); }
    for (uint32_t j = 0; j < c.n_robot; ++j) { c.r_s_m[j] = offset_gen(); c.r_compen_m[j] = offset_gen(); }
    c.s_p_m = offset_gen();
    c.s_p_red_m = c.s_p_m + offset_gen();
    c.min_confidence = *rc::gen::inRange(0, 100) / 100.0;
    c.restart = SSM_RESTART_AUTOMATIC;
    c.missing_policy = *rc::gen::inRange(0, 5) == 0 ? SSM_MISSING_STOP : SSM_MISSING_SKELETON;
    c.max_human_age_s = 1.0;
    c.max_robot_age_s = 1.0;
    // A random forest of limbs: each type i > 0 joins an earlier type with some probability.
    for (uint32_t i = 1; i < c.n_human; ++i) {
        if (*rc::gen::inRange(0, 10) < 8) {
            ssm_limb& l = c.limbs[c.n_limbs++];
            l.a = uint32_t(*rc::gen::inRange(0, int(i)));
            l.b = i;
            // Sometimes one of two lengths, so that a missing keypoint's present
            // neighbours tie (REQ-KER-024), as on a symmetric skeleton.
            l.max_length_m = *rc::gen::inRange(0, 4) == 0 ? *rc::gen::element(0.15, 0.3)
                                                          : *rc::gen::inRange(1, 600) / 1000.0;
        }
    }
    const int npairs = *rc::gen::inRange(0, 4);
    for (int k = 0; k < npairs; ++k) {
        const uint32_t hi = uint32_t(*rc::gen::inRange(0, int(c.n_human)));
        const uint32_t rj = uint32_t(*rc::gen::inRange(0, int(c.n_robot)));
        bool dup = false;
        for (uint32_t q = 0; q < c.n_pair_offsets; ++q)
            dup = dup || (c.pair_offsets[q].human == hi && c.pair_offsets[q].robot == rj);
        if (!dup) c.pair_offsets[c.n_pair_offsets++] = ssm_pair_offset{hi, rj, offset_gen()};
    }
    RC_ASSERT(ssm_config_validate(&c, nullptr) == SSM_OK);
    return c;
}

double coord() { return *rc::gen::inRange(-2000000, 2000000) / 1e6; }

struct Scene {
    ssm_human_input h;
    ssm_robot_input r;
};

Scene gen_scene(const ssm_config& c, int min_persons = 0) {
    Scene s;
    std::memset(&s, 0, sizeof s);
    s.h.struct_size = sizeof s.h;
    s.r.struct_size = sizeof s.r;
    s.h.capture_ns = kT0;
    s.r.capture_ns = kT0;
    s.r.n_keypoints = c.n_robot;
    for (uint32_t j = 0; j < c.n_robot; ++j) s.r.kp[j] = {coord() / 2, coord() / 2, coord() / 2};
    s.h.n_persons = uint32_t(*rc::gen::inRange(min_persons, 4));
    for (uint32_t p = 0; p < s.h.n_persons; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) {
            ssm_human_keypoint& k = s.h.persons[p].kp[i];
            k.p = {coord(), coord(), coord()};
            k.confidence = *rc::gen::inRange(0, 101) / 100.0;
            k.valid = *rc::gen::inRange(0, 10) < 9 ? 1u : 0u;
        }
    // Boundary cases: put some keypoint at (almost) exactly a threshold.
    if (s.h.n_persons > 0 && *rc::gen::inRange(0, 3) == 0) {
        const uint32_t i = uint32_t(*rc::gen::inRange(0, int(c.n_human)));
        const uint32_t j = uint32_t(*rc::gen::inRange(0, int(c.n_robot)));
        const bool red = *rc::gen::arbitrary<bool>();
        const double t = double(red ? ref::s_d_red(c, i, j) : ref::s_d(c, i, j));
        const double nudge = double(*rc::gen::inRange(-3, 4)) * 1e-12;
        ssm_human_keypoint& k = s.h.persons[0].kp[i];
        k.p = s.r.kp[j];
        k.p.x_m += t + nudge;
        k.valid = 1;
        k.confidence = 1.0;
    }
    return s;
}

// Fisher-Yates with generated indices (shrinks towards the identity).
std::vector<uint32_t> shuffled(std::vector<uint32_t> v) {
    for (size_t k = v.size(); k > 1; --k) {
        const size_t j = size_t(*rc::gen::inRange(0, int(k)));
        std::swap(v[k - 1], v[j]);
    }
    return v;
}

struct Run {
    std::unique_ptr<ssm_monitor> mon = std::make_unique<ssm_monitor>();
    explicit Run(const ssm_config& c) { RC_ASSERT(ssm_monitor_init(mon.get(), &c, nullptr) == SSM_OK); }
    ssm_decision step(const Scene& s, int64_t now = kT0) {
        ssm_decision d;
        std::memset(&d, 0, sizeof d);
        d.struct_size = sizeof d;
        RC_ASSERT(ssm_monitor_step(mon.get(), &s.h, &s.r, now, &d) == SSM_OK);
        return d;
    }
};

// The named pair's margin against the reference (REQ-KER-008): its smallest
// margin; with present skeleton neighbours at the same path length, of which
// the kernel takes one (REQ-KER-024: the lowest type index), between the
// smallest margin over every bound of each pair and the one over the largest.
void check_margin(const ssm_decision& got, const ref::Result& want) {
    if (!got.has_pair || got.pair.robot == SSM_NO_INDEX || want.fault) return;
    const bool stop = got.mode == SSM_MODE_STOP;
    const long double hi = stop ? want.min_margin_stop : want.min_margin_red;
    const long double lo = want.tied ? (stop ? want.min_margin_stop_lo : want.min_margin_red_lo) : hi;
    RC_ASSERT((long double)got.margin_m >= lo - 1e-9L);
    RC_ASSERT((long double)got.margin_m <= hi + 1e-9L);
}

// One step of a fresh monitor with hysteresis 0 and hold 0: the commanded mode
// is the data's mode.
ssm_decision decide_once(const ssm_config& c, const Scene& s) {
    Run run(c);
    return run.step(s);
}

}  // namespace

// Verifies: INV-01, REQ-KER-002
RC_GTEST_PROP(Invariants, SeparationMatricesAreOrdered, ()) {
    const ssm_config c = gen_config();
    const size_t n = size_t{c.n_human} * c.n_robot;
    std::vector<double> g(n), d(n), r(n);
    RC_ASSERT(ssm_separation_matrices(&c, g.data(), d.data(), r.data(), n, nullptr) == SSM_OK);
    for (size_t k = 0; k < n; ++k) {
        RC_ASSERT(g[k] <= d[k]);
        RC_ASSERT(d[k] <= r[k]);
        RC_ASSERT(std::fabs(d[k] - double(ref::s_d(c, uint32_t(k / c.n_robot), uint32_t(k % c.n_robot)))) < 1e-12);
    }
}

// Verifies: INV-02, REQ-KER-004, REQ-KER-005, REQ-KER-006, REQ-KER-024, REQ-KER-032
RC_GTEST_PROP(Invariants, DecisionEqualsReferenceAndIsNeverLessSevere, ()) {
    const ssm_config c = gen_config();
    const Scene s = gen_scene(c);
    const ref::Result want = ref::decide(c, s.h, s.r);
    const ssm_decision got = decide_once(c, s);
    RC_ASSERT(got.mode <= want.mode);          // never less severe than real arithmetic
    RC_ASSERT(got.raw_mode <= want.mode);      // the data's mode too (a fresh monitor commands
    if (!want.near_boundary) {                 // it through the relaxed thresholds)
        RC_ASSERT(got.mode == want.mode);
        RC_ASSERT(got.raw_mode == want.mode);
    }
    RC_ASSERT((got.faults != 0u) == want.fault);
    RC_CLASSIFY(want.tied);  // how often check_margin's tied branch ran (printed)
    check_margin(got, want);
}

// Verifies: INV-03
RC_GTEST_PROP(Invariants, MovingAHumanKeypointCloserNeverRelaxes, ()) {
    ssm_config c = gen_config();
    c.n_robot = 1;  // closer to the only robot keypoint = every distance shrinks
    c.n_pair_offsets = 0;
    Scene s = gen_scene(c, 1);
    s.r.n_keypoints = 1;
    const ssm_decision before = decide_once(c, s);
    const uint32_t p = uint32_t(*rc::gen::inRange(0, int(s.h.n_persons)));
    const uint32_t i = uint32_t(*rc::gen::inRange(0, int(c.n_human)));
    const double lambda = *rc::gen::inRange(0, 990) / 1000.0;
    ssm_vec3& k = s.h.persons[p].kp[i].p;
    const ssm_vec3 r = s.r.kp[0];
    k = {r.x_m + lambda * (k.x_m - r.x_m), r.y_m + lambda * (k.y_m - r.y_m), r.z_m + lambda * (k.z_m - r.z_m)};
    const ssm_decision after = decide_once(c, s);
    RC_ASSERT(after.mode <= before.mode);
}

// Verifies: INV-04
RC_GTEST_PROP(Invariants, RaisingAnyOffsetNeverRelaxes, ()) {
    const ssm_config c = gen_config();
    const Scene s = gen_scene(c);
    const ssm_decision before = decide_once(c, s);
    ssm_config up = c;
    const double delta = *rc::gen::inRange(0, 300000) / 1e6;
    switch (*rc::gen::inRange(0, 7)) {
        case 0: up.h_s_m[*rc::gen::inRange(0, int(c.n_human))] += delta; break;
        case 1: up.h_compen_m[*rc::gen::inRange(0, int(c.n_human))] += delta; break;
        case 2: up.r_s_m[*rc::gen::inRange(0, int(c.n_robot))] += delta; break;
        case 3: up.r_compen_m[*rc::gen::inRange(0, int(c.n_robot))] += delta; break;
        case 4: up.s_p_m += delta; up.s_p_red_m += delta; break;
        case 5: up.s_p_red_m += delta; break;
        default:
            if (up.n_pair_offsets > 0) up.pair_offsets[0].extra_m += delta;
            else up.limbs[0].max_length_m = std::min(3.0, up.limbs[0].max_length_m + delta);
            break;
    }
    RC_PRE(ssm_config_validate(&up, nullptr) == SSM_OK);
    const ssm_decision after = decide_once(up, s);
    RC_ASSERT(after.mode <= before.mode);
}

// Verifies: INV-05, REQ-KER-025
RC_GTEST_PROP(Invariants, OrderOfPersonsAndKeypointsDoesNotMatter, ()) {
    const ssm_config c = gen_config();
    const Scene s = gen_scene(c);
    const ssm_decision base = decide_once(c, s);
    // Permute persons, human types (with limbs and pair offsets) and robot keypoints.
    std::vector<uint32_t> pp(s.h.n_persons), hp(c.n_human), rp(c.n_robot);
    std::iota(pp.begin(), pp.end(), 0u);
    std::iota(hp.begin(), hp.end(), 0u);
    std::iota(rp.begin(), rp.end(), 0u);
    pp = shuffled(pp);
    hp = shuffled(hp);  // new index of old type i is hp[i]
    rp = shuffled(rp);
    ssm_config c2 = c;
    for (uint32_t i = 0; i < c.n_human; ++i) { c2.h_s_m[hp[i]] = c.h_s_m[i]; c2.h_compen_m[hp[i]] = c.h_compen_m[i]; }
    for (uint32_t j = 0; j < c.n_robot; ++j) { c2.r_s_m[rp[j]] = c.r_s_m[j]; c2.r_compen_m[rp[j]] = c.r_compen_m[j]; }
    for (uint32_t k = 0; k < c.n_limbs; ++k) { c2.limbs[k].a = hp[c.limbs[k].a]; c2.limbs[k].b = hp[c.limbs[k].b]; }
    for (uint32_t k = 0; k < c.n_pair_offsets; ++k) {
        c2.pair_offsets[k].human = hp[c.pair_offsets[k].human];
        c2.pair_offsets[k].robot = rp[c.pair_offsets[k].robot];
    }
    Scene s2 = s;
    for (uint32_t p = 0; p < s.h.n_persons; ++p)
        for (uint32_t i = 0; i < c.n_human; ++i) s2.h.persons[pp[p]].kp[hp[i]] = s.h.persons[p].kp[i];
    for (uint32_t j = 0; j < c.n_robot; ++j) s2.r.kp[rp[j]] = s.r.kp[j];
    const ssm_decision perm = decide_once(c2, s2);
    RC_ASSERT(perm.faults == base.faults);
    RC_ASSERT(perm.has_pair == base.has_pair);
    const ref::Result want = ref::decide(c, s.h, s.r);
    RC_CLASSIFY(want.tied);
    if (want.tied) {
        // Of present neighbours at the same path length the kernel takes the
        // lowest type index (REQ-KER-024), so a permutation may take another,
        // equally sound bound: each order is checked against the reference.
        RC_ASSERT(base.mode <= want.mode);
        RC_ASSERT(perm.mode <= want.mode);
        check_margin(base, want);
        check_margin(perm, want);
        return;
    }
    RC_ASSERT(perm.mode == base.mode);
    if (base.has_pair && base.pair.robot != SSM_NO_INDEX) RC_ASSERT(std::fabs(perm.margin_m - base.margin_m) < 1e-12);
}

// A missing keypoint whose two present skeleton neighbours are at the same
// limb length is evaluated at the one of the lower type index (REQ-KER-024):
// the decision equals the reference's for the cell without the limb to the
// other one. (Each neighbour is a sound bound; the permutation property above
// checks every order against both.)
// Verifies: REQ-KER-024
RC_GTEST_PROP(Invariants, TiedNeighboursTakeTheLowerTypeIndex, ()) {
    ssm_config c = gen_config();
    RC_PRE(c.n_human >= 3u);
    c.missing_policy = SSM_MISSING_SKELETON;
    std::vector<uint32_t> types(c.n_human);
    std::iota(types.begin(), types.end(), 0u);
    types = shuffled(types);
    const uint32_t i = types[0], a = std::min(types[1], types[2]), b = std::max(types[1], types[2]);
    const double len = *rc::gen::inRange(1, 600) / 1000.0;
    c.n_limbs = 2;
    c.limbs[0] = ssm_limb{i, b, len};  // the higher neighbour first: limb order does not matter
    c.limbs[1] = ssm_limb{i, a, len};
    RC_ASSERT(ssm_config_validate(&c, nullptr) == SSM_OK);
    Scene s = gen_scene(c, 1);
    s.h.n_persons = 1;
    for (uint32_t t = 0; t < c.n_human; ++t) {
        s.h.persons[0].kp[t].valid = 1u;
        s.h.persons[0].kp[t].confidence = 1.0;
    }
    s.h.persons[0].kp[i].valid = 0u;
    ssm_config lower = c;  // the same cell with only the limb to the lower neighbour
    lower.n_limbs = 1;
    lower.limbs[0] = ssm_limb{i, a, len};
    const ref::Result want = ref::decide(lower, s.h, s.r);
    RC_ASSERT(!want.tied);
    const ssm_decision got = decide_once(c, s);
    RC_CLASSIFY(got.pair.human == i);  // the tied keypoint named (printed)
    RC_ASSERT(got.mode <= want.mode);
    if (!want.near_boundary) RC_ASSERT(got.mode == want.mode);
    check_margin(got, want);
}

// Verifies: INV-06, REQ-KER-020
RC_GTEST_PROP(Invariants, NonFiniteAnywhereGivesStop, ()) {
    const ssm_config c = gen_config();
    Scene s = gen_scene(c);
    const double bad = *rc::gen::element(std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::infinity(),
                                         -std::numeric_limits<double>::infinity(),
                                         std::numeric_limits<double>::signaling_NaN());
    if (s.h.n_persons > 0 && *rc::gen::arbitrary<bool>()) {
        ssm_human_keypoint& k = s.h.persons[*rc::gen::inRange(0, int(s.h.n_persons))]
                                    .kp[*rc::gen::inRange(0, int(c.n_human))];
        double* fields[] = {&k.p.x_m, &k.p.y_m, &k.p.z_m, &k.confidence};
        *fields[*rc::gen::inRange(0, 4)] = bad;
        k.valid = uint32_t(*rc::gen::inRange(0, 2));
    } else {
        ssm_vec3& v = s.r.kp[*rc::gen::inRange(0, int(c.n_robot))];
        double* fields[] = {&v.x_m, &v.y_m, &v.z_m};
        *fields[*rc::gen::inRange(0, 3)] = bad;
    }
    const ssm_decision d = decide_once(c, s);
    RC_ASSERT(d.mode == uint32_t(SSM_MODE_STOP));
    RC_ASSERT(d.speed_fraction == 0.0);
    RC_ASSERT((d.faults & SSM_FAULT_NONFINITE) != 0u);
}

// Verifies: INV-07, REQ-KER-007
RC_GTEST_PROP(Invariants, SpeedFractionMatchesMode, ()) {
    const ssm_config c = gen_config();
    const ssm_decision d = decide_once(c, gen_scene(c));
    const double want[] = {0.0, SSM_REDUCED_SPEED_FRACTION, 1.0};
    RC_ASSERT(d.mode < 3u);
    RC_ASSERT(d.speed_fraction == want[d.mode]);
}

// ---- The iso15066 policy and the reachability bound against the reference ----
namespace {
// An iso15066 table over the generated configuration: 2..9 levels, S_p never
// decreasing; sometimes a minimum useful fraction.
void make_iso(ssm_config& c) {
    c.speed_policy = SSM_SPEED_ISO15066;
    c.n_speed_levels = uint32_t(*rc::gen::inRange(2, 10));
    double sp = offset_gen();
    for (uint32_t k = 0; k < c.n_speed_levels; ++k) {
        c.speed_s_p_m[k] = sp;
        sp += *rc::gen::inRange(0, 4) == 0 ? 0.0 : offset_gen() / 2;
    }
    c.min_speed_fraction = *rc::gen::inRange(0, 3) == 0 ? 0.3 : 0.0;
}

// Levels commanded by a fresh monitor (hysteresis 0, hold 0): the data's level.
uint32_t level_of(const ssm_config& c, const ssm_decision& d) {
    return uint32_t(std::lround(d.speed_fraction * double(c.n_speed_levels - 1u)));
}
}  // namespace

// Verifies: REQ-KER-070, REQ-KER-071
RC_GTEST_PROP(Invariants, IsoLevelEqualsReferenceAndNeverExceedsIt, ()) {
    ssm_config c = gen_config();
    make_iso(c);
    RC_ASSERT(ssm_config_validate(&c, nullptr) == SSM_OK);
    const Scene s = gen_scene(c);
    const ref::IsoLevel want = ref::decide_iso(c, s.h, s.r);
    const ssm_decision got = decide_once(c, s);
    const uint32_t k = level_of(c, got);
    RC_ASSERT(k <= want.level || want.near_boundary);  // never faster than real arithmetic allows
    if (!want.near_boundary) RC_ASSERT(k == want.level);
    RC_ASSERT((got.faults != 0u) == want.fault);
}

namespace {
// One person whose keypoint i alone is near: between the thresholds of
// directed columns q-1 and q at level k from robot keypoint j, in a random
// direction u, with robot keypoint j moving at phi = (q - 1/2)/8 toward it
// (so column q decides); every other keypoint is 50 m away.
void focus_directed(const ssm_config& c, Scene& s) {
    s.h.n_persons = 1;
    for (uint32_t t = 0; t < c.n_human; ++t) s.h.persons[0].kp[t] = {{50.0, 50.0, 50.0 + t}, 1.0, 1u, 0u};
    const uint32_t i = uint32_t(*rc::gen::inRange(0, int(c.n_human)));
    const uint32_t j = uint32_t(*rc::gen::inRange(0, int(c.n_robot)));
    const uint32_t k = uint32_t(*rc::gen::inRange(1, int(c.n_speed_levels)));
    const uint32_t q = uint32_t(*rc::gen::inRange(1, int(SSM_SPEED_DIRECTIONS)));
    double u[3] = {*rc::gen::inRange(-10, 11) / 10.0, *rc::gen::inRange(-10, 11) / 10.0, 1.0};
    const double un = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& x : u) x /= un;
    double w[3] = {u[1], -u[0], 0.0};  // perpendicular to u (u[2] != 0)
    const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1]);
    if (wn > 0) { w[0] /= wn; w[1] /= wn; } else { w[0] = 1.0; }
    const double base = double(ref::s_d(c, i, j)) - c.s_p_m;
    const double t = base + (c.speed_s_p_dir_m[q - 1][k] + c.speed_s_p_dir_m[q][k]) / 2;
    const ssm_vec3 r = s.r.kp[j];
    s.h.persons[0].kp[i].p = {r.x_m + t * u[0], r.y_m + t * u[1], r.z_m + t * u[2]};
    const double phi = (q - 0.5) / 8.0, along = 0.99 * c.speed_v_r_m_s, cs = phi / 0.99;
    const double sn = std::sqrt(1.0 - cs * cs);
    s.r.v[j] = {along * (cs * u[0] + sn * w[0]), along * (cs * u[1] + sn * w[1]), along * (cs * u[2] + sn * w[2])};
}
}  // namespace

// The robot's speed toward the person (REQ-KER-073): with velocities (below
// v_r, some straight at or away from a keypoint) the kernel's level equals the
// reference's, whose column is the exact ceil(8 phi), except where phi lies
// on a column boundary; it never exceeds it, and never falls below the level
// without velocities (a directed column never exceeds the undirected table).
// Verifies: REQ-KER-073, REQ-KER-071
RC_GTEST_PROP(Invariants, DirectedLevelEqualsReferenceAndNeverExceedsIt, ()) {
    ssm_config c = gen_config();
    make_iso(c);
    c.directed_speed = 1;
    c.speed_v_r_m_s = *rc::gen::inRange(1, 21) / 10.0;
    double frac = 0.0;
    for (uint32_t q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
        frac += *rc::gen::inRange(0, 126) / 1000.0;
        for (uint32_t k = 0; k < c.n_speed_levels; ++k) c.speed_s_p_dir_m[q][k] = frac * c.speed_s_p_m[k];
    }
    RC_ASSERT(ssm_config_validate(&c, nullptr) == SSM_OK);
    Scene s = gen_scene(c);
    s.r.has_velocity = 1;
    for (uint32_t j = 0; j < c.n_robot; ++j) {
        const double vr = c.speed_v_r_m_s * *rc::gen::inRange(0, 100) / 100.0;
        s.r.v[j] = {vr * *rc::gen::inRange(-10, 11) / 10.0, 0.0, 0.0};
        if (s.h.n_persons > 0 && *rc::gen::inRange(0, 3) == 0) {  // straight at or away from one keypoint
            const ssm_vec3& h = s.h.persons[0].kp[uint32_t(*rc::gen::inRange(0, int(c.n_human)))].p;
            const double dx = h.x_m - s.r.kp[j].x_m, dy = h.y_m - s.r.kp[j].y_m, dz = h.z_m - s.r.kp[j].z_m;
            const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
            const double sign = *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
            if (n > 1e-3) s.r.v[j] = {sign * vr * dx / n, sign * vr * dy / n, sign * vr * dz / n};
        }
    }
    if (*rc::gen::arbitrary<bool>()) focus_directed(c, s);
    const ref::IsoLevel want = ref::decide_iso(c, s.h, s.r);
    const uint32_t k = level_of(c, decide_once(c, s));
    RC_ASSERT(k <= want.level || want.near_boundary);
    if (!want.near_boundary) RC_ASSERT(k == want.level);
    Scene none = s;
    none.r.has_velocity = 0;
    RC_ASSERT(k >= level_of(c, decide_once(c, none)));
}

// A sequence of steps of tracked and untracked persons whose keypoints drop
// out, under both policies: the kernel's data-alone decision equals the
// reference's with its tracks (and is never less severe).
// Verifies: REQ-KER-072, REQ-KER-024, REQ-KER-071
RC_GTEST_PROP(Invariants, ReachBoundEqualsReferenceOverSteps, ()) {
    ssm_config c = gen_config();
    c.missing_policy = SSM_MISSING_SKELETON;
    c.reach_speed_m_s = *rc::gen::inRange(1, 31) / 10.0;
    c.reach_gap_s = *rc::gen::element(0.17, 0.37, 0.77);  // never a multiple of the 50 ms steps
    const bool iso = *rc::gen::arbitrary<bool>();
    if (iso) make_iso(c);
    RC_ASSERT(ssm_config_validate(&c, nullptr) == SSM_OK);
    Run run(c);
    ref::Tracks tracks;
    int64_t t = kT0;
    const int steps = *rc::gen::inRange(2, 8);
    // The persons move a little between steps (so where a keypoint was last
    // seen matters), keypoints drop out and come back, ids sometimes change.
    Scene s = gen_scene(c, 1);
    for (uint32_t p = 0; p < s.h.n_persons; ++p) s.h.persons[p].id = uint32_t(*rc::gen::inRange(0, 4));
    for (int n = 0; n < steps; ++n) {
        t += 50'000'000LL * *rc::gen::inRange(1, 5);
        s.h.capture_ns = s.r.capture_ns = t;
        for (uint32_t p = 0; p < s.h.n_persons; ++p) {
            if (*rc::gen::inRange(0, 8) == 0) s.h.persons[p].id = uint32_t(*rc::gen::inRange(0, 4));  // repeats: a fault
            for (uint32_t i = 0; i < c.n_human; ++i) {
                ssm_human_keypoint& k = s.h.persons[p].kp[i];
                k.p.x_m += *rc::gen::inRange(-50, 51) / 1000.0;
                k.p.y_m += *rc::gen::inRange(-50, 51) / 1000.0;
                k.valid = *rc::gen::inRange(0, 3) == 0 ? 0u : 1u;
            }
        }
        const ssm_decision got = run.step(s, t);
        if (iso) {
            const ref::IsoLevel want = ref::decide_iso(c, s.h, s.r, &tracks);
            const uint32_t k = uint32_t(got.raw_mode == SSM_MODE_STOP ? 0u : level_of(c, got));
            RC_ASSERT((got.faults != 0u) == want.fault);
            RC_ASSERT(k <= want.level || want.near_boundary);
            if (!want.near_boundary) RC_ASSERT(k == want.level);
        } else {
            const ref::Result want = ref::decide(c, s.h, s.r, &tracks);
            RC_ASSERT((got.faults != 0u) == want.fault);
            RC_ASSERT(got.raw_mode <= want.mode);
            if (!want.near_boundary) RC_ASSERT(got.raw_mode == want.mode);
            if (got.has_pair && got.pair.robot != SSM_NO_INDEX && !want.fault && !want.near_boundary) {
                const long double m = got.raw_mode == SSM_MODE_STOP ? want.min_margin_stop : want.min_margin_red;
                RC_ASSERT(std::fabs((long double)got.margin_m - m) < 1e-9L);
            }
        }
        if (got.faults == 0u) tracks.accept(c, s.h);
    }
}

// ---- Model-based test of the resume rules (REQ-KER-011/012/022/023) ----
// The reference keeps the whole history and decides from it.
namespace {
struct HistoryModel {
    struct Entry { uint32_t raw, relaxed; bool fault; int64_t t; };
    std::vector<Entry> hist;
    std::vector<uint32_t> modes;
    int64_t hold_ns;
    bool manual;
    bool latched = false;
    uint32_t step(uint32_t raw, uint32_t relaxed, bool fault, int64_t t) {
        if (manual && fault) latched = true;
        const bool f = fault || latched;
        hist.push_back({raw, relaxed, f, t});
        const uint32_t prev = modes.empty() ? SSM_MODE_STOP : modes.back();
        uint32_t m = prev;
        if (f) m = SSM_MODE_STOP;
        else if (raw < prev) m = raw;
        else {
            // Streak: latest steps (since the mode last changed) with relaxed > prev.
            size_t k = hist.size();
            uint32_t least = SSM_MODE_NORMAL;
            while (k > 0 && k - 1 >= first_of_mode() && hist[k - 1].relaxed > prev && !hist[k - 1].fault &&
                   !(hist[k - 1].raw < prev)) {
                least = std::min(least, hist[k - 1].relaxed);
                --k;
            }
            if (k < hist.size() && t - hist[k].t >= hold_ns) m = least;
        }
        if (m != prev) mode_start = hist.size();  // next step starts a fresh streak
        modes.push_back(m);
        return m;
    }
    void reset() { latched = false; modes.push_back(SSM_MODE_STOP); mode_start = hist.size(); }
    size_t mode_start = 0;
    size_t first_of_mode() const { return mode_start; }
};
}  // namespace

// Verifies: INV-08, INV-09, INV-10, REQ-KER-011, REQ-KER-012, REQ-KER-022, REQ-KER-023
RC_GTEST_PROP(Invariants, ResumeRulesMatchHistoryModel, ()) {
    // One human type and one robot keypoint; S_d = 0.3, S_d_red = 0.6.
    ssm_config c;
    ssm_config_init(&c);
    c.n_human = 1;
    c.n_robot = 1;
    c.s_p_m = 0.3;
    c.s_p_red_m = 0.6;
    c.hysteresis_m = *rc::gen::element(0.0, 0.05, 0.1);
    c.hold_s = *rc::gen::element(0.0, 0.1, 0.25);
    c.max_human_age_s = 1.0;
    c.max_robot_age_s = 1.0;
    c.min_confidence = 0.0;
    c.restart = *rc::gen::arbitrary<bool>() ? SSM_RESTART_MANUAL : SSM_RESTART_AUTOMATIC;
    auto mon = std::make_unique<ssm_monitor>();
    RC_ASSERT(ssm_monitor_init(mon.get(), &c, nullptr) == SSM_OK);
    HistoryModel model;
    model.hold_ns = ssm::detail::seconds_to_ns(c.hold_s);
    model.manual = c.restart == SSM_RESTART_MANUAL;
    int64_t t = kT0;
    const int n = *rc::gen::inRange(1, 60);
    for (int k = 0; k < n; ++k) {
        const int action = *rc::gen::inRange(0, 20);
        if (action == 0) {
            RC_ASSERT(ssm_monitor_reset(mon.get()) == SSM_OK);
            model.reset();
            continue;
        }
        t += *rc::gen::element<int64_t>(0, 20'000'000, 50'000'000, 100'000'000);
        const double d = *rc::gen::element(0.1, 0.3, 0.32, 0.38, 0.5, 0.62, 0.65, 0.75, 1.5);
        const bool fault = action == 1;
        ssm_human_input h;
        std::memset(&h, 0, sizeof h);
        h.struct_size = sizeof h;
        h.capture_ns = t;
        h.n_persons = 1;
        h.persons[0].kp[0] = {{d, 0, 0}, fault ? std::numeric_limits<double>::quiet_NaN() : 1.0, 1, 0};
        ssm_robot_input r;
        std::memset(&r, 0, sizeof r);
        r.struct_size = sizeof r;
        r.capture_ns = t;
        r.n_keypoints = 1;
        ssm_decision out;
        std::memset(&out, 0, sizeof out);
        out.struct_size = sizeof out;
        RC_ASSERT(ssm_monitor_step(mon.get(), &h, &r, t, &out) == SSM_OK);
        const auto level = [&](double extra) {
            return d <= 0.3 + extra ? SSM_MODE_STOP : (d <= 0.6 + extra ? SSM_MODE_REDUCED : SSM_MODE_NORMAL);
        };
        const uint32_t raw = fault ? SSM_MODE_STOP : uint32_t(level(0));
        const uint32_t relaxed = fault ? SSM_MODE_STOP : uint32_t(level(c.hysteresis_m));
        const uint32_t want = model.step(raw, relaxed, fault, t);
        RC_ASSERT(out.mode == want);
        RC_ASSERT(out.mode <= raw);  // INV-08: never less severe than this step's data
        if (out.faults != 0u) RC_ASSERT(out.mode == uint32_t(SSM_MODE_STOP));  // INV-10
    }
}
