// A small, obviously-correct reference model of the kernel's decision,
// written independently of it: long double, square roots, Dijkstra. Used by
// the property tests, the step fuzz target and `ssm verify`. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <vector>

#include "ssm/ssm.h"

namespace ref {

struct Result {
    uint32_t mode;                // ssm_mode from the data alone (no hysteresis)
    bool fault;                   // the kernel must report a fault
    bool near_boundary;           // some pair lies within the kernel's margin band
    long double min_margin_stop;  // min over pairs of d - S_d (lower bound form)
    long double min_margin_red;
    bool any_pair;
    // A missing keypoint had present skeleton neighbours at the same path
    // length (within 1e-9 m). Each is a sound bound: the margins above take
    // the largest of them (as the reach bound's), the _lo ones below the
    // smallest of every bound of the pair, so a kernel that takes any one of
    // them (REQ-KER-024: the lowest type index) lies between the two.
    bool tied;
    long double min_margin_stop_lo;
    long double min_margin_red_lo;
};

// Thresholds of pair (i, j) in long double.
long double s_d(const ssm_config& c, uint32_t i, uint32_t j);
long double s_d_red(const ssm_config& c, uint32_t i, uint32_t j);

// Shortest path lengths over the limbs from type `from` (negative = unreachable).
std::vector<long double> skeleton_paths(const ssm_config& c, uint32_t from);

// Where and when the steps so far saw each keypoint type of each tracked
// person (REQ-KER-072), kept as the specification states it: the tracks of
// the last accepted step; a person absent from it loses its track.
struct Track {
    uint32_t id = 0;
    std::vector<bool> seen;
    std::vector<ssm_vec3> p;
    std::vector<int64_t> t_ns;
};
struct Tracks {
    std::vector<Track> list;
    const Track* find(uint32_t id) const;
    void accept(const ssm_config& c, const ssm_human_input& h);  // after an accepted step
};

// With `tracks` and the bound on (reach_speed_m_s > 0), a missing keypoint
// seen within the gap is bounded by where it was seen, widened by the reach,
// beside the skeleton bound: each pair takes the less severe of the two.
// directed_level >= 0 (decide_iso): present keypoints take the directed
// column of that speed level when the robot's velocities are given
// (REQ-KER-073), with phi computed exactly.
Result decide(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r, const Tracks* tracks = nullptr,
              int directed_level = -1);

// The iso15066 speed policy's level from the data alone (REQ-KER-071): the
// largest level k >= 1 whose thresholds (S_d with S_p = speed_s_p_m[k], in
// long double as decide) no pair is within, else 0; 0 too on a fault and
// below the minimum useful fraction. near_boundary: some level looked at had
// a pair within the kernel's margin band.
struct IsoLevel {
    uint32_t level;
    bool fault;
    bool near_boundary;
};
IsoLevel decide_iso(const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r,
                    const Tracks* tracks = nullptr);

}  // namespace ref
