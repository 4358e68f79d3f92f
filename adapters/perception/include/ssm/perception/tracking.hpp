// Person tracking across frames (REQ-PER-011): gives each lifted person an id
// that stays with the same person from frame to frame, for the kernel's
// reachability bound (REQ-KER-072, ASM-11). Adapter code, outside the
// certified boundary: the kernel does not trust the ids to be right, it
// assumes it (ASM-11), so this tracker is deliberately simple and its limits
// are stated. A person with no lifted keypoint gets id 0 (untracked).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ssm/perception/session.hpp"

namespace ssm::perception {

struct TrackerParams {
    double gate_m = 0.5;     // a person may be matched to a track whose centre is this near...
    double speed_m_s = 2.0;  // ...plus this speed times the time since the track was last seen
    double max_gap_s = 1.0;  // a track unseen for longer is dropped
};

// Greedy nearest-centre association: the centre of a person is the mean of
// its present keypoints; the (person, track) pairs are taken in order of
// increasing centre distance (ties by index), each within its gate, each
// person and track at most once; an unmatched person starts a new track with
// the next id (ids are never reused). Deterministic. Two persons who cross
// within the gate can swap ids (ASM-11 names this).
class PersonTracker {
public:
    explicit PersonTracker(TrackerParams p = {}) : p_(p) {}
    // Assigns ids to the persons of the frame at time t (seconds, not before
    // the previous frame's): returns them, one per person, in order.
    std::vector<uint32_t> assign(double t, const std::vector<Person3D>& persons);

private:
    struct Track {
        uint32_t id;
        Eigen::Vector3d centre;
        double t;
    };
    TrackerParams p_;
    std::vector<Track> tracks_;
    uint32_t next_ = 1;
};

}  // namespace ssm::perception
