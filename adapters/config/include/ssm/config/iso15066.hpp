// ISO/TS 15066 protective separation distance, S_p = S_h + S_r + S_s + C + Z_d + Z_r.
// Derivation of the kernel's two thresholds: spec/iso15066.md. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace ssm::config {

// One sample of the manufacturer's stopping data (ISO 10218-1 Annex B gives
// stopping time and distance at several speeds, e.g. 33 %, 66 %, 100 %).
struct StopSample {
    double speed;     // robot speed, m/s (> 0)
    double T_s;       // stopping time from that speed, s
    double distance;  // stopping distance from that speed, m
};

struct IsoParams {
    std::optional<double> v_h;                        // human approach speed, m/s (> 0); default ISO 13855
    double v_r = 0.0;                                 // robot speed towards the human at full speed, m/s
    std::optional<double> v_r_reduced;                // at reduced speed; default 0.5 * v_r
    double T_r = 0.0;                                 // reaction time of the robot system, s
    double sensing_latency = 0.0;                     // exposure + pose estimation + transport, s (added to T_r)
    std::optional<double> deceleration;               // constant braking deceleration, m/s^2
    std::optional<double> T_s;                        // stopping time at full speed, s
    std::optional<double> stopping_distance;          // at full speed, m
    std::optional<double> T_s_reduced;                // at reduced speed, s
    std::optional<double> stopping_distance_reduced;  // at reduced speed, m
    // The manufacturer's stopping data instead of the above: speeds strictly
    // increasing, the last at least v_r; time and distance never decreasing
    // with speed. A speed v uses the first sample at or above v (ASM-10).
    std::vector<StopSample> stopping_table;
    double C = 0.0;    // intrusion distance (ISO 13855), m
    double Z_d = 0.0;  // human position uncertainty of the sensing, m
    double Z_r = 0.0;  // robot position uncertainty, m
};

struct IsoTerms {
    double v_h = 0, v_r = 0, T_r = 0, T_s = 0;  // T_r includes the sensing latency
    double S_h = 0, S_r = 0, S_s = 0, C = 0, Z_d = 0, Z_r = 0;
    double S_p = 0;
    std::string v_h_rule;   // how v_h was chosen
    std::string stop_rule;  // how T_s and S_s were obtained
};

struct IsoResult {
    IsoTerms full;           // at full speed: S_p(v_r)
    IsoTerms reduced;        // at reduced speed: S_p(v_r_reduced)
    double slow_time_s = 0;  // time for the robot to slow from v_r to v_r_reduced
    double transient_m = 0;  // v_h * slow_time_s
    double s_p_m = 0;        // kernel stop threshold = reduced.S_p
    double s_p_red_m = 0;    // kernel reduced-speed threshold
    std::string s_p_red_rule;
};

// Throws std::invalid_argument naming the parameter for impossible inputs
// (v_h <= 0, v_r <= 0, v_r_reduced outside (0, v_r], negative times, ...).
IsoResult derive_iso15066(const IsoParams& p);

// The iso15066 speed policy's table (spec/iso15066.md, REQ-CFG-014): for
// k = 0..n-1, an upper bound on S_p at the speed k/(n-1) * v_r: the formula
// in binary64 plus kIsoTableMargin for its rounding. With a stopping table,
// each speed its first sample at or above it; otherwise, without a
// deceleration, a speed above v_r_reduced uses the full-speed stopping data,
// one up to it the reduced-speed data where given (else the full-speed data).
// Checks the parameters as derive_iso15066 does (throws std::invalid_argument).
constexpr double kIsoTableMargin = 1e-9;  // m
// The ranges the table's rounding is proved for (proofs/gappa/iso_table_*.g,
// tied by proofs/check_proofs.py); derive_iso15066 refuses values outside.
constexpr double kIsoMaxSpeed = 10.0;           // v_r, v_h, m/s
constexpr double kIsoMaxTime = 10.0;            // T_r, sensing_latency, T_s (also reduced, table), s
constexpr double kIsoMaxDistance = 10.0;        // stopping distances (also table), C, Z_d, Z_r, m
constexpr double kIsoMinDeceleration = 0.01;    // m/s^2
constexpr double kIsoMaxDeceleration = 1000.0;  // m/s^2
// phi in [0, 1]: the robot's speed toward the person over v_r in the S_r
// term only (REQ-KER-073, REQ-CFG-017): 1 is the undirected table, q/8 the
// kernel's directed column q; the stopping terms stay at the full speed.
std::vector<double> iso_speed_table(const IsoParams& p, unsigned n, double phi = 1.0);

}  // namespace ssm::config
