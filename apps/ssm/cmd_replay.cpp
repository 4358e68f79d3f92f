// `ssm replay SESSION --config CONFIG --out DIR`
// Implements: REQ-SIM-003, REQ-SIM-004, REQ-SIM-005, REQ-PER-013
// SPDX-License-Identifier: Apache-2.0
#include <iostream>

#include <filesystem>

#include "cli.hpp"
#include "ssm/pipeline/replay.hpp"

namespace ssm::cli {
using namespace ssm::pipeline;

const CommandSpec& replay_spec() {
    static const CommandSpec spec{
        "replay",
        "SESSION --config CONFIG --out DIR",
        "Runs a recorded or simulated session (spec/session.md) through the whole pipeline,\n"
        "frame by frame: OpenPose keypoints and aligned depth to 3D, camera to robot frame,\n"
        "joint values to the kernel's forward kinematics, the kernel step, and the decision\n"
        "to the command sink: the cell's simulated robot (the Nao arm, or a URDF arm\n"
        "sweeping about its zero pose) closes the loop (it slows and stops as commanded),\n"
        "or with --open-loop the session's joint log is replayed as recorded.\n"
        "The robot in the picture (at the session's logged joint values) is masked out of\n"
        "the depth: no human keypoint takes its depth from a robot pixel (--no-robot-mask:\n"
        "off; spec/session.md).\n"
        "Writes into DIR (built beside it, renamed into place):\n"
        "  decisions.jsonl   the `ssm monitor` decision lines, with the frame index\n"
        "  summary.json      time in each mode, first REDUCED / STOP / resume times, the\n"
        "                    transitions, worst margin, faults and, for simulated sessions,\n"
        "                    the ground-truth check (spec/simulation.md)\n"
        "  distance_H_R.svg  distance over time with S_d and S_d_red, shaded orange where\n"
        "                    the robot ran at reduced speed and red where it stood (solid:\n"
        "                    this pair decided; pale: another pair; hatched: a missing\n"
        "                    keypoint; grey: a fault), a dark strip where this pair's\n"
        "                    keypoint was missing\n"
        "  overlay.png       the colour frame of the closest approach with the keypoints,\n"
        "                    the skeleton, the arm and the mode\n"
        "  index.html        all of it on one page\n"
        "An existing DIR that is not empty is replaced only with --force, and never when it\n"
        "is or holds the session, the configuration or the current directory.\n"
        "",
        {{"config", "CONFIG", "the cell configuration"},
         {"out", "DIR", "output folder"},
         {"open-loop", "", "replay the session's joint log instead of the simulated robot"},
         {"no-robot-mask", "", "lift without masking the robot out of the depth (to measure what the mask does)"},
         {"force", "", "replace an existing non-empty DIR"},
         {"pairs", "H:R,H:R",
          "keypoint pairs to plot (default r_wrist:R,nose:R with R end_effector,\n"
          "or the cell's last robot keypoint when it has none of that name); a pair\n"
          "whose plot name distance_H_R.svg holds '/', is over 255 bytes or repeats\n"
          "another pair's is refused before the first frame"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 success, 1 failure (the ground-truth check failed), 2 usage error"};
    return spec;
}

namespace {
// --pairs HUMAN:ROBOT,...
std::vector<std::pair<std::string, std::string>> parse_pairs(const std::string& p) {
    std::vector<std::pair<std::string, std::string>> pairs;
    size_t start = 0;
    while (start <= p.size()) {
        const size_t end = std::min(p.find(',', start), p.size());
        const std::string item = p.substr(start, end - start);
        const size_t colon = item.find(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == item.size())
            throw UsageError("--pairs: '" + item + "' is not HUMAN:ROBOT");
        pairs.push_back({item.substr(0, colon), item.substr(colon + 1)});
        start = end + 1;
    }
    return pairs;
}

// Time in each mode, first transitions, keypoint counts and the worst margin.
void print_summary(const nlohmann::json& s, std::ostream& out) {
    auto t = [](const nlohmann::json& v) {
        return v.is_null() ? std::string("never") : std::to_string(v.get<double>()) + " s";
    };
    out << "  time NORMAL/REDUCED/STOP: " << s["time_in_mode_s"]["NORMAL"].get<double>() << " / "
        << s["time_in_mode_s"]["REDUCED"].get<double>() << " / " << s["time_in_mode_s"]["STOP"].get<double>() << " s\n";
    out << "  first REDUCED " << t(s["first_reduced_t"]) << ", first STOP " << t(s["first_stop_t"]) << ", resumed "
        << t(s["resumed_t"]) << "\n";
    const auto& kc = s["keypoints"];
    out << "  keypoints: " << kc["lifted"].get<size_t>() << " lifted, " << kc["not_detected"].get<size_t>()
        << " not detected, " << kc["outside_image"].get<size_t>() << " outside the image, "
        << kc["no_depth"].get<size_t>() << " without trustworthy depth, " << kc["not_deprojected"].get<size_t>()
        << " not deprojectable, " << kc["skeleton_dropped"].get<size_t>() << " dropped by the skeleton check, "
        << kc["on_robot"].get<size_t>() << " on the robot\n";
    if (!s["worst_margin"].is_null())
        out << "  worst margin " << s["worst_margin"]["margin"].get<double>() << " m ("
            << s["worst_margin"]["human"].get<std::string>() << " / " << s["worst_margin"]["robot"].get<std::string>()
            << " at " << s["worst_margin"]["t"].get<double>() << " s)\n";
}

// The ground-truth verdict line; returns the verdict.
std::string print_ground_truth(const nlohmann::json& g, std::ostream& out) {
    const std::string verdict = g["verdict"].get<std::string>();
    out << "  ground truth: " << verdict;
    if (g.contains("pass_at_zero_tolerance"))
        out << " at tolerance " << g["tolerance_m"].get<double>() << " m (at tolerance 0: "
            << (g["pass_at_zero_tolerance"].get<bool>() ? "no pair below its S_g" : "pairs below their S_g") << ")";
    if (g.contains("worst_margin_to_s_g_m") && !g["worst_margin_to_s_g_m"].is_null())
        out << "; worst margin to the pair's S_g while moving " << g["worst_margin_to_s_g_m"].get<double>()
            << " m (tolerance " << g["tolerance_m"].get<double>() << " m; " << g["violation_count"].get<size_t>()
            << " instants below S_g - tolerance, " << g["violations_at_zero_tolerance"].get<size_t>()
            << " below S_g); premise violated in " << g["premise_frames_violated"].get<size_t>() << " of "
            << g["frames_bodies_within_max_s_g"].get<size_t>() << " frames with the bodies within max S_g";
    out << "\n";
    return verdict;
}
}  // namespace

int cmd_replay(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, replay_spec());
    if (a.help) {
        out << help_text(replay_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one SESSION argument (see --help)");
    if (!a.get("config"))
        throw UsageError("--config CONFIG is required");
    if (!a.get("out"))
        throw UsageError("--out DIR is required");
    const config::CellConfig cc = load_locked(*a.get("config"), a, err);
    ReplayOptions o;
    o.closed_loop = !a.get("open-loop");
    o.force = a.get("force").has_value();
    o.robot_mask = !a.get("no-robot-mask");
    if (auto p = a.get("pairs")) {
        o.pairs = parse_pairs(*p);
    } else if (cc.robot_index("end_effector") < 0 && !cc.robot.empty()) {
        for (auto& pr : o.pairs)
            pr.second = cc.robot.back();
    }
    ReplaySource src;
    try {
        src = session_source(a.positional[0]);
    } catch (const std::runtime_error& e) {
        // A SESSION that names nothing is a usage error; a bad session is a failure (exit 1).
        if (!std::filesystem::exists(a.positional[0]))
            throw UsageError(e.what());
        throw;
    }
    err << "ssm replay: " << src.frames << " frames, "
        << (o.closed_loop ? "closed loop (the cell's simulated robot)" : "open loop (joint log)") << "\n";
    o.progress = [&](size_t k, size_t n) {
        if (k % 60 == 0 || k == n)
            err << "ssm replay: " << k << "/" << n << " frames\n";
    };
    const ReplayResult r = replay(src, cc, o);
    write_replay(*a.get("out"), src, cc, o, r);
    const auto& s = r.summary;
    out << "replay: " << a.positional[0] << " -> " << *a.get("out") << "\n";
    print_summary(s, out);
    if (s.contains("ground_truth"))
        return print_ground_truth(s["ground_truth"], out) == "FAIL" ? 1 : 0;
    return 0;
}

}  // namespace ssm::cli
