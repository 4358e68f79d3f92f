// `ssm simulate --script NAME --out DIR [options]`
// Implements: REQ-SIM-001, REQ-SIM-002, REQ-SIM-008, REQ-SIM-009, REQ-SIM-010, REQ-SIM-011
// SPDX-License-Identifier: Apache-2.0
#include <iostream>

#include "cli.hpp"
#include "ssm/pipeline/replay.hpp"
#include "ssm/sim/scene.hpp"

namespace ssm::cli {
namespace {

double number(const Args& a, const char* k, double def) { return decimal_option(a, k).value_or(def); }
}  // namespace

const CommandSpec& simulate_spec() {
    static const CommandSpec spec{
        "simulate",
        "--script NAME --out DIR",
        "Writes a synthetic RGB-D session in the recorded-session layout (spec/session.md):\n"
        "a capsule human (COCO-18 keypoints, spec/simulation.md) follows a scripted path in\n"
        "front of a seated Nao whose left arm swings back and forth (full speed, open loop),\n"
        "or of the URDF arm of --cell CELL sweeping about its zero pose; rendered aligned\n"
        "16-bit depth and colour with the robot in the picture (--no-robot: without it),\n"
        "OpenPose 1.3 JSON with pixel noise, confidences, dropouts and occlusion (the robot\n"
        "occludes her too), the joint log, intrinsics, calibration and ground_truth.jsonl\n"
        "(true keypoints, body capsules, true smallest body distance).\n"
        "Deterministic for a seed. The folder is built beside DIR and renamed into place.\n"
        "",
        {{"script", "NAME",
          "wrist (scenario A: the wrist approaches), head (scenarios B, C:\n"
          "the wrist to 0.3 m, then the head), workbench (an industrial arm's\n"
          "bench: she walks up and reaches in; use with --cell), random:SEED"},
         {"cell", "CELL",
          "the robot of this cell configuration (robot.urdf: its arm, each moving\n"
          "link's collision geometry as one enclosing capsule; robot.chain\n"
          "nao_left_arm: the Nao, the default)"},
         {"out", "DIR", "output folder"},
         {"camera", "NAME",
          "d435 (default: a D435-like camera in front of the person) or sr300\n"
          "(the paper's SR300: its distortion, 1/8 mm depth unit, depth only in\n"
          "0.2..1.5 m, beside the workspace; 640 x 480)"},
         {"seed", "S", "noise seed (default 1)"},
         {"fps", "F", "frame rate (default 15)"},
         {"width", "W", "image width (default 640)"},
         {"height", "H", "image height (default 480)"},
         {"pixel-noise", "PX", "keypoint noise sigma in pixels (default 1.5)"},
         {"dropout", "P", "probability that a keypoint is not detected (default 0.01)"},
         {"errors", "SPEC",
          "harder camera and OpenPose errors (spec/simulation.md): realistic, or\n"
          "comma-separated swap=P, ghost=P, jitter=PX, jitter-s=S, edge=P, shadow=PX,\n"
          "dark=P, robot-person=P (the arm reported as a person), reported-visibility\n"
          "(default: none)"},
         {"no-color", "", "no colour images"},
         {"no-robot", "", "leave the robot out of the picture"},
         {"force", "", "replace an existing DIR"}}};
    return spec;
}

namespace {
// The simulation parameters of the command line, each checked (the error names the option).
sim::SimParams sim_params(const Args& a) {
    sim::SimParams p;
    const double seed = number(a, "seed", 1);
    if (!(seed >= 0 && seed < 1.8e19 && seed == double(uint64_t(seed))))
        throw UsageError("--seed: must be a whole number >= 0");
    p.seed = uint64_t(seed);
    p.fps = number(a, "fps", p.fps);
    if (!(p.fps > 0 && p.fps <= 120))
        throw UsageError("--fps: " + std::to_string(p.fps) + ": must be in (0, 120]");
    const double w = number(a, "width", p.width), h = number(a, "height", p.height);
    if (!(w >= 32 && w <= 4096 && h >= 32 && h <= 4096 && w == int(w) && h == int(h)))
        throw UsageError("--width/--height: whole numbers in [32, 4096]");
    p.width = int(w);
    p.height = int(h);
    p.noise.pixel_sigma = number(a, "pixel-noise", p.noise.pixel_sigma);
    if (!(p.noise.pixel_sigma >= 0 && p.noise.pixel_sigma <= 50))
        throw UsageError("--pixel-noise: must be in [0, 50] px");
    p.noise.dropout = number(a, "dropout", p.noise.dropout);
    if (!(p.noise.dropout >= 0 && p.noise.dropout <= 1))
        throw UsageError("--dropout: must be in [0, 1]");
    if (const auto spec = a.get("errors")) {
        try {
            p.noise.errors = sim::parse_errors(*spec);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string("--errors: ") + e.what());
        }
    }
    p.camera = a.get("camera").value_or("d435");
    try {
        (void)sim::camera_for(p);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--camera: ") + e.what());
    }
    return p;
}
}  // namespace

int cmd_simulate(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, simulate_spec());
    if (a.help) {
        out << help_text(simulate_spec());
        return 0;
    }
    if (!a.positional.empty())
        throw UsageError("unexpected argument '" + a.positional[0] + "' (see --help)");
    if (!a.get("script"))
        throw UsageError("--script is required (wrist, head, workbench, random:SEED)");
    if (!a.get("out"))
        throw UsageError("--out DIR is required");
    sim::Script s;
    try {
        s = sim::builtin_script(*a.get("script"));
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--script: ") + e.what());
    }
    sim::SimParams p = sim_params(a);
    p.color = !a.get("no-color");
    p.render_robot = !a.get("no-robot");
    if (const auto cell = a.get("cell")) {
        try {
            p.robot = pipeline::cell_robot(config::load_cell_config(*cell));
        } catch (const std::runtime_error& e) {
            throw UsageError(std::string("--cell: ") + e.what());
        }
    }
    if (!sim::robot_of(p).nao && p.noise.errors.robot_person > 0)  // it knows only the Nao's joints
        throw UsageError("--errors robot-person=" + std::to_string(p.noise.errors.robot_person) +
                         ": the robot detected as a person is modelled for the Nao arm only, not for " +
                         sim::robot_of(p).name);
    if (!p.render_robot && p.noise.errors.robot_person > 0)  // it would draw nothing, silently
        throw UsageError("--errors robot-person=" + std::to_string(p.noise.errors.robot_person) +
                         ": the robot detected as a person needs the robot in the picture (not with --no-robot)");
    const std::string dir = *a.get("out");
    err << "ssm simulate: script " << s.name << " (" << s.description << "), " << sim::robot_of(p).name << ", "
        << sim::frame_count(s, p) << " frames\n";
    try {
        sim::write_session(dir, s, p, a.get("force").has_value(), [&](size_t k, size_t n) {
            if (k % 60 == 0 || k == n)
                err << "ssm simulate: " << k << "/" << n << " frames\n";
        });
    } catch (const std::runtime_error& e) {
        throw UsageError(e.what());
    }
    out << "session: " << dir << "\n";
    return 0;
}

}  // namespace ssm::cli
