// Person tracking across frames (see tracking.hpp).
// Implements: REQ-PER-011
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/tracking.hpp"

#include <algorithm>
#include <optional>
#include <tuple>

namespace ssm::perception {
namespace {
std::optional<Eigen::Vector3d> centre_of(const Person3D& p) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const Keypoint3D& k : p.kp)
        if (k.present) {
            sum += k.p;
            ++n;
        }
    if (n == 0)
        return std::nullopt;
    return sum / double(n);
}
}  // namespace

std::vector<uint32_t> PersonTracker::assign(double t, const std::vector<Person3D>& persons) {
    tracks_.erase(
        std::remove_if(tracks_.begin(), tracks_.end(), [&](const Track& k) { return t - k.t > p_.max_gap_s; }),
        tracks_.end());
    std::vector<std::optional<Eigen::Vector3d>> centres;
    for (const Person3D& p : persons)
        centres.push_back(centre_of(p));
    // Every (distance, person, track) within its gate, nearest first.
    std::vector<std::tuple<double, size_t, size_t>> cand;
    for (size_t i = 0; i < persons.size(); ++i)
        for (size_t k = 0; k < tracks_.size() && centres[i]; ++k) {
            const double d = (*centres[i] - tracks_[k].centre).norm();
            if (d <= p_.gate_m + p_.speed_m_s * std::max(0.0, t - tracks_[k].t))
                cand.emplace_back(d, i, k);
        }
    std::sort(cand.begin(), cand.end());
    std::vector<uint32_t> ids(persons.size(), 0u);
    std::vector<bool> track_used(tracks_.size(), false);
    for (const auto& [d, i, k] : cand) {
        if (ids[i] != 0u || track_used[k])
            continue;
        ids[i] = tracks_[k].id;
        track_used[k] = true;
        tracks_[k].centre = *centres[i];
        tracks_[k].t = t;
    }
    for (size_t i = 0; i < persons.size(); ++i)
        if (ids[i] == 0u && centres[i]) {
            ids[i] = next_++;
            tracks_.push_back(Track{ids[i], *centres[i], t});
        }
    return ids;
}

}  // namespace ssm::perception
