// `ssm verify CONFIG [--cases N] [--seed S] [--junit FILE]`
// Implements: REQ-CLI-006
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "ssm/output/atomic.hpp"
#include "ssm/verify/verify.hpp"

namespace ssm::cli {
using namespace ssm::verify;

const CommandSpec& verify_spec() {
    static const CommandSpec spec{
        "verify",
        "CONFIG",
        "Checks that this build keeps the guarantees on this cell, for integrators' CI:\n"
        "  kernel-reference     the kernel's decision on N random scenes of the cell (persons\n"
        "                       placed near the thresholds, robot poses from the chain) against\n"
        "                       an independent long-double reference model: never less severe,\n"
        "                       equal outside the documented margin band. A build with unsafe\n"
        "                       floating-point flags or a changed kernel fails here.\n"
        "  fail-safe-nonfinite  a NaN or infinity anywhere gives STOP with a fault\n"
        "  kernel-fk            the kernel's forward kinematics against an Eigen reference\n"
        "  iso15066-thresholds  S_p and S_p_red are what the ISO/TS 15066 parameters give\n"
        "  compensation-coverage  at random poses, every sampled point of the human body model\n"
        "                       (COCO-18 cells), of the Nao arm geometry or of a URDF arm's\n"
        "                       collision geometry lies within its keypoint's coefficient\n"
        "                       (spec/compensation.md); a failure names the point and the pose\n"
        "Each check prints its result, case count and seed; a failure prints the smallest\n"
        "counterexample as an `ssm monitor` frame line.\n"
        "",
        {{"cases", "N", "random scenes per check, 1..10000000 (default 2000)"},
         {"seed", "S", "seed, 0..2147483647 (default 1)"},
         {"junit", "FILE", "also write the results as JUnit XML"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 every check passed, 1 a check failed, 2 usage error"};
    return spec;
}

int cmd_verify(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, verify_spec());
    if (a.help) {
        out << help_text(verify_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one CONFIG argument (see --help)");
    // Ranges checked: "-1" is no huge number of cases (std::stoull wraps it).
    const size_t cases = size_t(whole_option(a, "cases", 2000, 1, 10000000));
    const uint64_t seed = uint64_t(whole_option(a, "seed", 1, 0, 2147483647));
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    const auto results = run_verify(cc, cases, seed, kernel_decide, err);
    int failed = 0;
    for (const auto& r : results) {
        char b[160];
        std::snprintf(b, sizeof b, "%-22s %-4s cases %-6zu seed %-6llu ", r.name.c_str(), r.status.c_str(), r.cases,
                      static_cast<unsigned long long>(r.seed));
        out << b << r.message << "\n";
        if (!r.counterexample.empty())
            out << "  counterexample: " << r.counterexample << "\n";
        failed += r.status == "FAIL";
    }
    if (auto j = a.get("junit")) {
        output::write_file(*j, junit_xml(results, cc.file, cc.hash));
    }
    out << "ssm verify: configuration " << cc.file << " sha256:" << cc.hash << "\n";
    out << "ssm verify: kernel " << ssm_version_string() << " (ABI " << ssm_abi_version() << ", " << ssm_kernel_isa()
        << ")\n";
    out << (failed ? "ssm verify: FAILED (" + std::to_string(failed) + " checks)\n"
                   : std::string("ssm verify: passed (skipped checks are listed above)\n"));
    return failed ? 1 : 0;
}

}  // namespace ssm::cli
