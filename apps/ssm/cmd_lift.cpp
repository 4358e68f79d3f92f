// `ssm lift SESSION [--out FRAMES.jsonl] [--robot-mask]`
// Implements: REQ-PER-005, REQ-PER-010, REQ-PER-013
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "ssm/output/atomic.hpp"
#include "ssm/pipeline/replay.hpp"
#include "ssm/perception/session.hpp"
#include "ssm/robots/joint_log.hpp"

namespace ssm::cli {
using namespace ssm::pipeline;

const CommandSpec& lift_spec() {
    static const CommandSpec spec{
        "lift",
        "SESSION",
        "Lifts a recorded session (spec/session.md) to 3D: every OpenPose keypoint with\n"
        "trustworthy depth (window median of the aligned 16-bit depth) is deprojected\n"
        "with the intrinsics and moved to the robot frame with the calibration; the others\n"
        "are left out (missing, for the kernel to bound) and counted by reason on standard\n"
        "error (not detected, outside the image, without trustworthy depth, not\n"
        "deprojectable, dropped by the skeleton check, on the robot; detections outside\n"
        "the image are named, the first ten). Writes one `ssm monitor` frame\n"
        "line per frame, with the latest joint sample of the session's joint log at or\n"
        "before the frame time as robot.joints (no joint log: no robot part, which\n"
        "`ssm monitor` refuses). Names are those of the session's pose model.\n"
        "With --robot-mask the Nao left arm at the joint log's sample is masked out of\n"
        "the depth first: no keypoint takes its depth from a robot pixel (counted as on\n"
        "the robot; spec/session.md, REQ-PER-013).\n"
        "",
        {{"out", "FILE", "write the frame lines there (default: standard output)", true},
         {"robot-mask", "", "mask the Nao left arm (at the session's logged joint values) out of the depth"}}};
    return spec;
}

namespace {
// A detection outside the image is named (the first ten) and counted (REQ-PER-010).
void name_outside(const std::vector<perception::Person3D>& persons, const std::vector<std::string>& names,
                  const std::string& file, const perception::DepthImage& depth, size_t& shown, std::ostream& err) {
    for (size_t p = 0; p < persons.size(); ++p)
        for (size_t i = 0; i < persons[p].kp.size(); ++i) {
            const perception::Keypoint3D& kp = persons[p].kp[i];
            if (kp.why != perception::Missing::outside_image || shown++ >= 10)
                continue;
            char b[96];
            std::snprintf(b, sizeof b, "(%.1f, %.1f) is outside the %dx%d image", kp.u, kp.v, depth.width,
                          depth.height);
            err << "ssm lift: " << file << ": person " << p << ": " << names[i] << " at " << b << " (missing)\n";
        }
}
}  // namespace

int cmd_lift(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, lift_spec());
    if (a.help) {
        out << help_text(lift_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one SESSION argument (see --help)");
    const perception::Session s = perception::load_session(a.positional[0]);
    std::optional<robots::JointLog> joints;
    if (!s.joints.empty())
        joints = robots::read_joint_log(s.joints);
    const bool mask = a.get("robot-mask").has_value();
    if (mask && !joints)
        throw UsageError("--robot-mask: " + a.positional[0] + " has no joint log, so the robot's pose is not known");
    const auto& names = perception::pose_model_names(s.model);
    // --out: written whole or not at all; standard output: checked at the end.
    std::unique_ptr<output::AtomicFile> file;
    if (auto o = a.get("out"); o && *o != "-")
        file = std::make_unique<output::AtomicFile>(*o);
    perception::LiftCounts counts;
    perception::SkeletonHistory history;  // the skeleton check's previous frame, as in ssm replay
    size_t shown = 0;
    for (size_t k = 0; k < s.frames.size(); ++k) {
        const perception::SessionFrame& sf = s.frames[k];
        const perception::Frame2D f2d = perception::read_openpose(sf.keypoints, s.model);
        const perception::DepthImage depth = perception::load_depth_png(sf.depth);
        const std::vector<perception::RobotCapsule> robot =
            mask ? nao_arm_mask(*joints, sf.t, s.joints) : std::vector<perception::RobotCapsule>{};
        const auto persons = perception::lift_frame(s, f2d, depth, &history, sf.t, mask ? &robot : nullptr);
        counts.add(persons);
        name_outside(persons, names, sf.keypoints, depth, shown, err);
        std::optional<size_t> sample;
        if (joints)
            for (size_t n = 0; n < joints->t.size() && joints->t[n] <= sf.t + 1e-9; ++n)
                sample = n;
        const nlohmann::json frame =
            frame_json(sf.t, names, persons, sample ? &joints->joints : nullptr, sample ? &joints->q[*sample] : nullptr,
                       sample ? joints->t[*sample] : 0.0);
        if (file)
            file->write(frame.dump() + "\n");
        else
            out << frame.dump() << "\n";
        if ((k + 1) % 50 == 0 || k + 1 == s.frames.size())
            err << "ssm lift: " << (k + 1) << "/" << s.frames.size() << " frames\n";
    }
    if (file)
        file->commit();
    err << "ssm lift: keypoints: " << counts.text() << "\n";
    return 0;
}

}  // namespace ssm::cli
