// SVG plots written by the project itself (no plotting library): distance of
// one keypoint pair over time with S_d and S_d_red, shaded orange where the
// robot ran at reduced speed and red where it stood (the paper's Figs. 3-5),
// the shading saying who decided (DistancePlot::why), the frames without the
// pair's distance marked, round ticks, the legend in a column beside the data.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace ssm::pipeline {

struct DistancePlot {
    std::string title;
    std::vector<double> t;
    std::vector<std::optional<double>> distance;  // gaps where the keypoint was missing
    std::vector<int> mode;                        // ssm_mode per sample
    // Why the mode was not NORMAL, per sample (empty: all kThisPair): this
    // plot's pair decided, another measured pair did, a missing keypoint
    // (bounded or not) did, or a fault. Each is shaded differently.
    enum Why { kThisPair = 0, kOtherPair = 1, kMissing = 2, kFault = 3 };
    std::vector<int> why;
    double s_d = 0, s_d_red = 0;
    std::optional<std::vector<std::optional<double>>> truth;  // true surface distance, when known
    double s_g = 0;
};
std::string distance_svg(const DistancePlot& p);

}  // namespace ssm::pipeline
