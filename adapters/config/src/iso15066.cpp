// Implements: REQ-CFG-010, REQ-CFG-011, REQ-CFG-012, REQ-CFG-016
// SPDX-License-Identifier: Apache-2.0
#include "ssm/config/iso15066.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ssm::config {
namespace {

void require(bool ok, const std::string& what) {
    if (!ok)
        throw std::invalid_argument(what);
}
void non_negative(const std::optional<double>& v, const char* name) {
    if (v)
        require(std::isfinite(*v) && *v >= 0.0, std::string(name) + ": must be finite and >= 0");
}

struct Stop {
    double T_s, S_s;
    std::string rule;
};

// The first sample of the manufacturer's table at or above speed v (the
// table covers v_r, checked; stopping time and distance never decrease with
// speed, checked, so the sample bounds every speed up to its own: ASM-10).
Stop from_table(const IsoParams& p, double v) {
    for (const StopSample& s : p.stopping_table) {
        if (s.speed >= v) {  // v is at least the real speed (speed_bound)
            std::ostringstream rule;
            rule << "manufacturer's stopping table: the sample at " << s.speed << " m/s (the first at or above " << v
                 << " m/s)";
            return {s.T_s, s.distance, rule.str()};
        }
    }
    throw std::invalid_argument("stopping_table: no sample at or above " + std::to_string(v) + " m/s");
}

void check_table(const IsoParams& p) {
    const auto& t = p.stopping_table;
    require(!p.deceleration && !p.T_s && !p.stopping_distance && !p.T_s_reduced && !p.stopping_distance_reduced,
            "stopping_table: give either a stopping table, or a deceleration, or stopping time and distance");
    for (size_t k = 0; k < t.size(); ++k) {
        const std::string at = "stopping_table: sample " + std::to_string(k) + ": ";
        require(std::isfinite(t[k].speed) && t[k].speed > 0.0, at + "speed must be > 0");
        require(std::isfinite(t[k].T_s) && t[k].T_s >= 0.0, at + "T_s must be finite and >= 0");
        require(std::isfinite(t[k].distance) && t[k].distance >= 0.0, at + "distance must be finite and >= 0");
        if (k == 0)
            continue;
        require(t[k].speed > t[k - 1].speed, at + "speeds must increase");
        require(t[k].T_s >= t[k - 1].T_s,
                at + "T_s decreases with speed (a table that does not bound the speeds between its samples)");
        require(t[k].distance >= t[k - 1].distance,
                at + "distance decreases with speed (a table that does not bound the speeds between its samples)");
    }
    require(t.back().speed >= p.v_r,
            "stopping_table: the last sample's speed is below v_r (the table must cover full speed)");
}

// v: the speed in binary64 (the formula's); v_sel: at least the real speed,
// for choosing the stopping data (speed_bound).
Stop stopping(const IsoParams& p, double v, double v_sel, bool reduced) {
    if (!p.stopping_table.empty())
        return from_table(p, v_sel);
    if (p.deceleration) {
        const double a = *p.deceleration;
        return {v / a, v * v / (2.0 * a), "constant deceleration: T_s = v/a, S_s = v^2/(2a)"};
    }
    if (reduced && p.T_s_reduced && p.stopping_distance_reduced) {
        return {*p.T_s_reduced, *p.stopping_distance_reduced, "given at reduced speed"};
    }
    if (reduced) {
        return {*p.T_s, *p.stopping_distance, "full-speed stopping data used at reduced speed (conservative)"};
    }
    return {*p.T_s, *p.stopping_distance, "given at full speed"};
}

// S_p in binary64, left to right, as proofs/gappa/iso_table_decel.g and
// iso_table_given.g model it (tied by proofs/check_proofs.py).
double sp_formula(const IsoTerms& t, double v_h) { return v_h * (t.T_r + t.T_s) + t.S_r + t.S_s + t.C + t.Z_d + t.Z_r; }

// phi: the robot's speed toward the person over v_r, in S_r only (1, or q/8
// for a directed column, REQ-KER-073); phi * v_r is exact for phi = 1.
IsoTerms terms(const IsoParams& p, double v_r, double v_sel, bool reduced, double phi = 1.0) {
    IsoTerms t;
    t.v_r = v_r;
    t.T_r = p.T_r + p.sensing_latency;
    const Stop s = stopping(p, v_r, v_sel, reduced);
    t.T_s = s.T_s;
    t.S_s = s.S_s;
    t.stop_rule = s.rule;
    t.S_r = (phi * v_r) * t.T_r;
    t.C = p.C;
    t.Z_d = p.Z_d;
    t.Z_r = p.Z_r;
    auto total = [&](double v_h) { return sp_formula(t, v_h); };
    if (p.v_h) {
        t.v_h = *p.v_h;
        t.v_h_rule = "given";
        t.S_p = total(t.v_h);
    } else {
        // ISO 13855: K = 2000 mm/s; if S > 500 mm, K = 1600 mm/s but S >= 500 mm.
        const double s2 = total(2.0);
        if (s2 <= 0.5) {
            t.v_h = 2.0;
            t.v_h_rule = "ISO 13855: 2.0 m/s (separation <= 0.5 m)";
            t.S_p = s2;
        } else {
            t.v_h = 1.6;
            const double s16 = total(1.6);
            if (s16 >= 0.5) {
                t.v_h_rule = "ISO 13855: 1.6 m/s (separation > 0.5 m)";
                t.S_p = s16;
            } else {
                t.v_h_rule = "ISO 13855: 1.6 m/s, separation raised to 0.5 m";
                t.S_p = 0.5;
            }
        }
    }
    t.S_h = t.S_p - (t.S_r + t.S_s + t.C + t.Z_d + t.Z_r);
    return t;
}

// At least the real product s * v_r: v = fl(s * v_r), or the next binary64
// number above it when the rounding went down (the fma's residual is exact
// unless v is subnormal, where the next number is taken as well).
double speed_bound(double s, double v_r, double v) {
    const double residual = std::fma(s, v_r, -v);
    const bool tiny = v != 0.0 && std::fabs(v) < DBL_MIN;
    return residual > 0.0 || tiny ? std::nextafter(v, INFINITY) : v;
}

// The ranges of the table's rounding proof (proofs/gappa/iso_table_*.g).
void at_most(double v, double max, const char* name, const char* unit) {
    if (v > max) {
        std::ostringstream m;
        m << name << ": must be at most " << max << " " << unit
          << " (the range the speed table's rounding is proved for)";
        throw std::invalid_argument(m.str());
    }
}
void check_ranges(const IsoParams& p) {
    at_most(p.v_r, kIsoMaxSpeed, "v_r", "m/s");
    at_most(p.v_h.value_or(0.0), kIsoMaxSpeed, "v_h", "m/s");
    at_most(p.T_r, kIsoMaxTime, "T_r", "s");
    at_most(p.sensing_latency, kIsoMaxTime, "sensing_latency", "s");
    at_most(p.T_s.value_or(0.0), kIsoMaxTime, "T_s", "s");
    at_most(p.T_s_reduced.value_or(0.0), kIsoMaxTime, "T_s_reduced", "s");
    at_most(p.stopping_distance.value_or(0.0), kIsoMaxDistance, "stopping_distance", "m");
    at_most(p.stopping_distance_reduced.value_or(0.0), kIsoMaxDistance, "stopping_distance_reduced", "m");
    at_most(p.C, kIsoMaxDistance, "C", "m");
    at_most(p.Z_d, kIsoMaxDistance, "Z_d", "m");
    at_most(p.Z_r, kIsoMaxDistance, "Z_r", "m");
    at_most(p.deceleration.value_or(kIsoMinDeceleration), kIsoMaxDeceleration, "deceleration", "m/s^2");
    if (p.deceleration && *p.deceleration < kIsoMinDeceleration) {
        std::ostringstream m;
        m << "deceleration: must be at least " << kIsoMinDeceleration << " m/s^2"
          << " (the range the speed table's rounding is proved for)";
        throw std::invalid_argument(m.str());
    }
    for (size_t k = 0; k < p.stopping_table.size(); ++k) {
        const std::string at = "stopping_table: sample " + std::to_string(k) + ": ";
        at_most(p.stopping_table[k].T_s, kIsoMaxTime, (at + "T_s").c_str(), "s");
        at_most(p.stopping_table[k].distance, kIsoMaxDistance, (at + "distance").c_str(), "m");
    }
}

}  // namespace

IsoResult derive_iso15066(const IsoParams& p) {
    require(std::isfinite(p.v_r) && p.v_r > 0.0, "v_r: must be > 0");
    if (p.v_h)
        require(std::isfinite(*p.v_h) && *p.v_h > 0.0, "v_h: must be > 0 (a human speed of 0 is never safe)");
    const double v_red = p.v_r_reduced ? *p.v_r_reduced : 0.5 * p.v_r;
    require(std::isfinite(v_red) && v_red > 0.0 && v_red <= p.v_r, "v_r_reduced: must be in (0, v_r]");
    require(std::isfinite(p.T_r) && p.T_r >= 0.0, "T_r: must be finite and >= 0");
    require(std::isfinite(p.sensing_latency) && p.sensing_latency >= 0.0, "sensing_latency: must be finite and >= 0");
    non_negative(p.T_s, "T_s");
    non_negative(p.stopping_distance, "stopping_distance");
    non_negative(p.T_s_reduced, "T_s_reduced");
    non_negative(p.stopping_distance_reduced, "stopping_distance_reduced");
    require(std::isfinite(p.C) && p.C >= 0.0, "C: must be finite and >= 0");
    require(std::isfinite(p.Z_d) && p.Z_d >= 0.0, "Z_d: must be finite and >= 0");
    require(std::isfinite(p.Z_r) && p.Z_r >= 0.0, "Z_r: must be finite and >= 0");
    if (!p.stopping_table.empty()) {
        check_table(p);
    } else if (p.deceleration) {
        require(std::isfinite(*p.deceleration) && *p.deceleration > 0.0, "deceleration: must be > 0");
        require(!p.T_s && !p.stopping_distance && !p.T_s_reduced && !p.stopping_distance_reduced,
                "deceleration: give either a deceleration or stopping time and distance, not both");
    } else {
        require(p.T_s.has_value() && p.stopping_distance.has_value(),
                "T_s: give either deceleration, or both T_s and stopping_distance");
        require(p.T_s_reduced.has_value() == p.stopping_distance_reduced.has_value(),
                "T_s_reduced: give both T_s_reduced and stopping_distance_reduced, or neither");
    }
    check_ranges(p);
    IsoResult r;
    r.full = terms(p, p.v_r, p.v_r, false);
    r.reduced = terms(p, v_red, v_red, true);
    // Slowing from v_r to v_red takes the reaction time plus the braking time.
    double a = 0.0;
    if (p.deceleration) {
        a = *p.deceleration;
    } else {
        // Constant-deceleration estimates from the full-speed stop; take the smaller.
        const double T_s = r.full.T_s, S_s = r.full.S_s;
        const double a_t = T_s > 0.0 ? p.v_r / T_s : INFINITY;
        const double a_d = S_s > 0.0 ? p.v_r * p.v_r / (2.0 * S_s) : INFINITY;
        a = std::min(a_t, a_d);
    }
    const double brake = std::isfinite(a) && a > 0.0 ? (p.v_r - v_red) / a : 0.0;
    r.slow_time_s = r.full.T_r + brake;
    r.transient_m = std::max(r.full.v_h, r.reduced.v_h) * r.slow_time_s;
    r.s_p_m = r.reduced.S_p;
    const double need = r.reduced.S_p + r.transient_m;
    if (need > r.full.S_p) {
        r.s_p_red_m = need;
        r.s_p_red_rule = "S_p(v_r_reduced) + v_h * slow time (the person cannot reach S_p before the robot is slow)";
    } else {
        r.s_p_red_m = r.full.S_p;
        r.s_p_red_rule = "S_p(v_r) (full-speed formula)";
    }
    return r;
}

// Implements: REQ-CFG-014, REQ-CFG-017
std::vector<double> iso_speed_table(const IsoParams& p, unsigned n, double phi) {
    (void)derive_iso15066(p);  // the same parameter checks
    require(n >= 2, "speed_levels: must be at least 2");
    require(phi >= 0.0 && phi <= 1.0, "directed speed: phi must be in [0, 1]");
    const double v_red = p.v_r_reduced ? *p.v_r_reduced : 0.5 * p.v_r;
    std::vector<double> table(n);
    for (unsigned k = 0; k < n; ++k) {
        const double s = double(k) / double(n - 1);  // the fraction the kernel commands at level k
        const double v = s * p.v_r;
        // Stopping data bound every speed up to their own (ASM-10); chosen by
        // v_sel, at least the real speed s * v_r.
        const double v_sel = speed_bound(s, p.v_r, v);
        const double sp = terms(p, v, v_sel, v_sel <= v_red, phi).S_p;
        table[k] = sp + kIsoTableMargin;
    }
    return table;
}

}  // namespace ssm::config
