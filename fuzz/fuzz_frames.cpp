// libFuzzer target: `ssm monitor` frame lines on the paper's scenario A cell.
// Invariants: every line yields a decision; a line that does not parse gives
// STOP with a problem, one line of UTF-8 text (it goes to standard error;
// spec/inputs.md rule 7); speed matches mode; no crash on any text.
// Verifies: REQ-CLI-002
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "ssm/pipeline/frames.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {
const char* kCell = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18","offsets":{"wrists":{"h_compen":0.15}}},
 "robot":{"keypoints":[{"name":"end_effector","r_compen":0.06},{"name":"wrist","r_compen":0.05}]},
 "separation":{"s_p":0.05,"s_p_red":0.2},"resume":{"restart":"automatic"},"data":{"max_human_age":0.5,"max_robot_age":0.5}})";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const ssm::config::CellConfig cc = ssm::config::parse_cell_config(kCell, "cell.json");
    static ssm_monitor mon;
    static bool init = false;
    if (!init) {
        FUZZ_CHECK(ssm_monitor_init(&mon, cc.kernel.get(), nullptr) == SSM_OK);
        init = true;
    }
    const std::string line(reinterpret_cast<const char*>(data), size);
    static ssm::pipeline::Frame f;
    int64_t last_now = 0;
    const ssm::pipeline::LineResult r = ssm::pipeline::step_line(mon, cc, line, f, last_now);
    const ssm_decision& d = r.decision;
    const double speed[] = {0.0, SSM_REDUCED_SPEED_FRACTION, 1.0};
    FUZZ_CHECK(d.mode < SSM_MODE_COUNT);
    FUZZ_CHECK(d.speed_fraction == speed[d.mode]);
    FUZZ_CHECK(d.mode <= d.raw_mode);
    if (!r.problem.empty()) FUZZ_CHECK(d.mode == SSM_MODE_STOP && d.faults != 0u && ssm_fuzz::utf8_text(r.problem));
    const std::string out = ssm::pipeline::decision_line(d, cc, r.t, r.problem, std::nullopt);
    FUZZ_CHECK(out.find("\"config_hash\"") != std::string::npos);
    ssm_monitor_reset(&mon) == SSM_OK ? void() : std::abort();
    return 0;
}
