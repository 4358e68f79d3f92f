// `ssm monitor CONFIG [FRAMES]`
// Implements: REQ-CLI-002
// SPDX-License-Identifier: Apache-2.0
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "frames.hpp"

namespace ssm::cli {

const CommandSpec& monitor_spec() {
    static const CommandSpec spec{
        "monitor", "CONFIG [FRAMES]",
        "Runs the kernel on a stream of frames, one JSON object a line, from FRAMES or\n"
        "standard input (FRAMES - or absent), and writes one decision line per frame line.\n"
        "Frame: {\"t\": s, \"now\": s (optional, default max(t, robot.t)),\n"
        "        \"persons\": [{\"keypoints\": {\"nose\": [x, y, z, confidence], ...}}],\n"
        "        \"robot\": {\"t\": s (optional), \"keypoints\": {\"end_effector\": [x, y, z], ...}}}\n"
        "   or, with a kinematic chain in the configuration (robot.chain):\n"
        "        \"robot\": {\"t\": s, \"joints\": {\"LShoulderPitch\": rad, ...}} (keypoints by the kernel's FK)\n"
        "Positions in the robot frame (m); a human keypoint absent from the object is missing.\n"
        "Decision: {\"t\", \"mode\": STOP|REDUCED|NORMAL, \"speed\": 0|0.5|1, \"pair\": {\"person\",\n"
        "        \"human\", \"robot\"}, \"distance\", \"threshold\", \"margin\", \"faults\", \"flags\",\n"
        "        \"config_hash\"}.\n"
        "A malformed line gives a STOP decision with the fault FRAME and a \"problem\",\n"
        "and a message on standard error; it is never skipped.\n"
        "",
        {
        {"expect-hash", "HASH",
        "refuse to run unless the configuration's sha256 is HASH"}}};
    return spec;
}

int cmd_monitor(int argc, char** argv, std::istream& in, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, monitor_spec());
    if (a.help) {
        out << help_text(monitor_spec());
        return 0;
    }
    if (a.positional.empty() || a.positional.size() > 2)
        throw UsageError("expected CONFIG [FRAMES] (see --help)");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    std::ifstream file;
    std::istream* src = &in;
    if (a.positional.size() == 2 && a.positional[1] != "-") {
        file.open(a.positional[1]);
        if (!file) throw UsageError(a.positional[1] + ": cannot open frames file");
        src = &file;
    }
    auto mon = std::make_unique<ssm_monitor>();
    ssm_config_error e;
    ssm_config_error_init(&e);
    if (ssm_monitor_init(mon.get(), cc.kernel.get(), &e) != SSM_OK)
        throw std::runtime_error("kernel refused a validated configuration");
    if (cc.chain && ssm_monitor_set_chain(mon.get(), cc.chain.get(), &e) != SSM_OK)
        throw std::runtime_error(std::string("kernel refused the chain: ") + ssm_field_name(e.field));
    Frame f;
    int64_t last_now = 0;
    std::string line;
    long lineno = 0;
    while (std::getline(*src, line)) {
        ++lineno;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines carry no frame
        const LineResult r = step_line(*mon, cc, line, f, last_now);
        if (!r.problem.empty()) err << "ssm monitor: line " << lineno << ": " << r.problem << "\n";
        out << decision_line(r.decision, cc, r.t, r.problem, std::nullopt) << "\n";
    }
    return 0;
}

}  // namespace ssm::cli
