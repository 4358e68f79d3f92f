// Implements: REQ-ROB-005, REQ-SIM-011
// SPDX-License-Identifier: Apache-2.0
#include "ssm/robots/sim_nao.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ssm::robots {
namespace {
constexpr double kTwoPi = 6.283185307179586;
// The reference motion: shoulder roll swings by +-0.25 rad around 0.1 with the
// arm raised (pitch 0.5) and the elbow bent, the hand in front of the chest;
// within every joint limit of the left arm.
std::vector<double> reference(double phase) { return {0.5, 0.1 + 0.25 * std::sin(kTwoPi * phase), -1.2, -1.0, 0.0}; }
}  // namespace

ArmMotion nao_motion() { return {SimulatedArm::joint_names(), reference, 0.25 * kTwoPi}; }

SimulatedArm::SimulatedArm(SimNaoParams p, ArmMotion m) : p_(p), m_(std::move(m)) {
    if (!(p_.period_s > 0) || !(p_.reaction_s >= 0) || !(p_.phase_accel > 0) || !(p_.step_s > 0))
        throw std::invalid_argument("SimulatedArm: period, deceleration and step must be > 0, reaction >= 0");
    if (!m_.at || m_.joints.empty())
        throw std::invalid_argument("SimulatedArm: the motion has no joints");
}

const std::vector<std::string>& SimulatedArm::joint_names() {
    static const std::vector<std::string> n = {"LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
                                               "LWristYaw"};
    return n;
}

double SimulatedArm::stopping_phase(double v) const { return v * p_.reaction_s + v * v / (2.0 * p_.phase_accel); }

void SimulatedArm::command(double t, double fraction) {
    if (!(fraction >= 0.0 && fraction <= 1.0))
        fraction = 0.0;  // anything odd halts the arm
    pending_.push_back({t + p_.reaction_s, fraction});
}

std::vector<double> SimulatedArm::sense(double t) {
    if (t < t_)
        throw std::invalid_argument("SimulatedArm::sense: time goes backwards");
    while (t_ < t) {
        const double h = std::min(p_.step_s, t - t_);
        while (!pending_.empty() && pending_.front().t <= t_) {
            target_ = pending_.front().fraction / p_.period_s;
            pending_.erase(pending_.begin());
        }
        const double dv = p_.phase_accel * h;
        if (rate_ < target_)
            rate_ = std::min(target_, rate_ + dv);
        else
            rate_ = std::max(target_, rate_ - dv);
        phase_ += rate_ * h;
        t_ += h;
    }
    return m_.at(phase_);
}

}  // namespace ssm::robots
