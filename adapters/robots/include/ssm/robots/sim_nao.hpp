// A simulated Nao arm closing the loop with the kernel: it plays the paper's
// motion (the hand moving back and forth in front of the chest), time-scaled
// by the commanded speed fraction, and stops with a modelled reaction time and
// deceleration. Adapter code; also the reference for the NAOqi bridge's
// protocol (decision lines in, joint lines out).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <string>
#include <vector>

namespace ssm::robots {

struct SimNaoParams {
    double period_s = 4.0;     // one back-and-forth cycle at full speed
    double reaction_s = 0.05;  // command to motor: the arm keeps its rate meanwhile
    double phase_accel = 8.0;  // |d(rate)/dt| limit, rate in 1/s of phase (full speed = 1/period)
    double step_s = 0.001;     // integration step
};

class SimulatedNao {
public:
    explicit SimulatedNao(SimNaoParams p = {});
    // The command sink: the speed fraction of a decision (0 = stop: hold the
    // current sensed angles), taking effect after the reaction time.
    void command(double t, double speed_fraction);
    // Advances to time t (non-decreasing) and returns the encoder values of
    // LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw (rad).
    std::vector<double> sense(double t);
    static const std::vector<std::string>& joint_names();
    // The joint motion per unit of phase is bounded by this (rad): the
    // largest |dq/dphase| of the reference motion.
    static double max_joint_per_phase();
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
    double t_ = 0.0, phase_ = 0.0, rate_ = 0.0, target_ = 0.0;
    std::vector<Pending> pending_;
};

}  // namespace ssm::robots
