// A simulated arm closing the loop with the kernel: it plays a periodic
// reference motion (by default the paper's Nao motion, the hand moving back and
// forth in front of the chest; any arm's ArmMotion, REQ-SIM-011), time-scaled
// by the commanded speed fraction, and stops with a modelled reaction time and
// deceleration. Adapter code; also the reference for the NAOqi bridge's
// protocol (decision lines in, joint lines out).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace ssm::robots {

struct SimNaoParams {
    double period_s = 4.0;     // one back-and-forth cycle at full speed
    double reaction_s = 0.05;  // command to motor: the arm keeps its rate meanwhile
    double phase_accel = 8.0;  // |d(rate)/dt| limit, rate in 1/s of phase (full speed = 1/period)
    double step_s = 0.001;     // integration step
};

// A periodic joint motion: the joint values at a phase (one cycle per unit of
// phase) and the bound on |dq/dphase| over all joints and phases.
struct ArmMotion {
    std::vector<std::string> joints;
    std::function<std::vector<double>(double phase)> at;
    double max_joint_per_phase = 0;
};
// The paper's motion of the Nao left arm (the joints of SimulatedArm::joint_names()).
ArmMotion nao_motion();

class SimulatedArm {
public:
    explicit SimulatedArm(SimNaoParams p = {}, ArmMotion m = nao_motion());
    // The command sink: the speed fraction of a decision (0 = stop: hold the
    // current sensed angles), taking effect after the reaction time.
    void command(double t, double speed_fraction);
    // Advances to time t (non-decreasing) and returns the encoder values of
    // the motion's joints (rad; the Nao's: LShoulderPitch, LShoulderRoll,
    // LElbowYaw, LElbowRoll, LWristYaw).
    std::vector<double> sense(double t);
    // The Nao left arm's joints (nao_motion's).
    static const std::vector<std::string>& joint_names();
    // The joint motion per unit of phase is bounded by this (rad): the
    // largest |dq/dphase| of the reference motion.
    double max_joint_per_phase() const { return m_.max_joint_per_phase; }
    // Modelled stopping distance in phase from a phase rate v: v T_r + v^2/(2a).
    double stopping_phase(double rate) const;
    double rate() const { return rate_; }
    double phase() const { return phase_; }

private:
    struct Pending {
        double t;
        double fraction;
    };
    SimNaoParams p_;
    ArmMotion m_;
    double t_ = 0.0, phase_ = 0.0, rate_ = 0.0, target_ = 0.0;
    std::vector<Pending> pending_;
};

// The Nao left arm (the name the NAOqi bridge and the first tests know it by).
using SimulatedNao = SimulatedArm;

}  // namespace ssm::robots
