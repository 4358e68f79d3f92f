// libFuzzer target: the cell configuration loader on arbitrary text.
// Invariants: it either throws ConfigError with a "file: /pointer: value:
// reason" message of one line of UTF-8 text, or returns a configuration the
// kernel accepts, whose matrices are ordered, whose names are text (no
// control character: they are quoted in tables and messages), and whose
// hash is stable under re-canonicalisation.
// Verifies: REQ-CFG-001, REQ-CFG-002, REQ-CFG-013, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const ssm::config::CellConfig cc = ssm::config::parse_cell_config(text, "fuzz.json");
        FUZZ_CHECK(ssm_config_validate(cc.kernel.get(), nullptr) == SSM_OK);
        FUZZ_CHECK(cc.human.size() == cc.kernel->n_human && cc.robot.size() == cc.kernel->n_robot);
        FUZZ_CHECK(cc.hash.size() == 64);
        const size_t n = cc.human.size() * cc.robot.size();
        std::vector<double> g(n), d(n), r(n);
        FUZZ_CHECK(ssm_separation_matrices(cc.kernel.get(), g.data(), d.data(), r.data(), n, nullptr) == SSM_OK);
        for (size_t k = 0; k < n; ++k) FUZZ_CHECK(g[k] <= d[k] && d[k] <= r[k]);
        FUZZ_CHECK(ssm_fuzz::utf8_text(cc.name) && ssm_fuzz::utf8_text(cc.chain_name));
        for (const auto* names : {&cc.human, &cc.robot, &cc.joint_names})
            for (const std::string& name : *names) FUZZ_CHECK(ssm_fuzz::utf8_text(name));
        // The canonical text loads to the same hash.
        const ssm::config::CellConfig again = ssm::config::parse_cell_config(cc.canonical, "canonical.json");
        FUZZ_CHECK(again.hash == cc.hash);
    } catch (const ssm::config::ConfigError& e) {
        const std::string msg = e.what();
        FUZZ_CHECK(msg.rfind("fuzz.json: /", 0) == 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(msg));
        FUZZ_CHECK(!e.reason().empty());
    }
    return 0;
}
