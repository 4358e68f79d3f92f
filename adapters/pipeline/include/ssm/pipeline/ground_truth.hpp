// The ground-truth check of simulated replays (spec/simulation.md, "The
// ground-truth check"): per pair, the true distance between the body points
// assigned to a human keypoint and the robot points assigned to a robot
// keypoint must stay above that pair's S_g while the robot moves. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ssm/sim/body.hpp"

namespace ssm::pipeline {

// S_g of the cell, indexed [human][robot] in the bodies' keypoint order
// (COCO-18 human, the chain's robot keypoints).
struct PairThresholds {
    std::vector<std::vector<double>> s_g;
    double max_s_g = 0;
};

// The smallest margin (true distance minus that pair's S_g) at one instant.
// For every pair of capsules (a human part, a robot part) the exact surface
// distance is charged the largest S_g[i][j] over the keypoints i, j that points
// of the two parts may be assigned to (each point to its body's nearest
// keypoint, as the compensation is computed; the sets are found on a sampling
// grid widened by twice its covering radius, so no assignment is missed). The
// check is therefore conservative: it may fail where a finer assignment would
// pass, never the other way round.
struct InstantTruth {
    double margin = 0;           // min over part pairs of distance - S_g[i][j]; >= 0: no pair below its S_g
    int human = -1, robot = -1;  // the pair of that margin
    double distance = 0;         // the parts' true surface distance there
    bool near = false;           // the bodies come within max S_g of each other
};
InstantTruth instant_truth(const sim::Body& human, const sim::Body& robot, const PairThresholds& t);
// The covering radius of the grid on which the assignment sets are found.
double truth_sampling_delta();

// One instant the check looked at: a frame time or a time between frames.
struct TruthSample {
    double t = 0;
    bool moving = false;   // the robot moves at t
    bool at_frame = true;  // false: between frames
    size_t frame = 0;
    InstantTruth truth;
    double body_distance = 0;  // true smallest surface distance of the bodies
};
// Per frame: the used keypoints whose lift error exceeded the tolerance.
struct LiftErrors {
    std::vector<std::pair<int, double>> over;  // (keypoint, error) above the tolerance
    std::vector<std::pair<int, double>> all;   // (keypoint, error) of every keypoint the kernel used
};

// The verdict and the figures of spec/simulation.md.
nlohmann::json ground_truth_summary(const std::vector<TruthSample>& samples, const std::vector<LiftErrors>& lift,
                                    const std::vector<std::string>& human_names,
                                    const std::vector<std::string>& robot_names, double tolerance,
                                    bool between_frames_checked);

}  // namespace ssm::pipeline
