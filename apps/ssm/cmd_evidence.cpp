// `ssm evidence CONFIG --out DIR [--quick] [--build DIR]`: runs the evidence
// collector (tools/evidence.py) of this source tree with this executable and
// this build.
// Implements: REQ-EVD-001
// SPDX-License-Identifier: Apache-2.0
#include <sys/wait.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <iostream>

#include "cli.hpp"

namespace ssm::cli {

const CommandSpec& evidence_spec() {
    static const CommandSpec spec{
        "evidence", "CONFIG --out DIR",
        "Certification evidence for CONFIG and this build, as a self-contained DIR/report.html\n"
        "and a deterministic DIR/index.json (same inputs, same bytes; its SHA-256 beside it):\n"
        "the configuration and its hash, the separation matrices, the ISO/TS 15066 term audit,\n"
        "ssm verify with the compensation-coverage check, the requirements trace with a verdict\n"
        "per requirement from the tests, properties, fuzz targets and proofs verifying it, the\n"
        "test results of BUILD (default: the build of this executable), kernel line and branch\n"
        "coverage (gcovr summary of the coverage build of scripts/test.sh), fuzz campaign logs,\n"
        "proof status, cppcheck and clang-tidy findings on the kernel, the strict warning set,\n"
        "the allocation-free and stack-usage audits, tool versions, the source commit and the\n"
        "scenario plots, the identity of what was evaluated (SHA-256 of this ssm and of the\n"
        "kernel library, build type, compiler and kernel flags as BUILD recorded them) and a\n"
        "copy of every input file (configuration, URDF, meshes) under DIR/inputs.\n"
        "The verdict is PASS only when every requirement has a verifying artifact that ran in\n"
        "this bundle and passed, every ssm verify check passed, all tests of BUILD ran, and\n"
        "coverage and fuzzing (recorded by scripts/test.sh for this source state) and the\n"
        "proofs ran and passed; FAIL when anything failed; INCOMPLETE otherwise, listing what\n"
        "did not run. Progress on standard error.\n"
        "",
        {
        {"out", "DIR",
        "output folder (replaced whole at the end)"},
        {"build", "BUILD",
        "the build whose tests run (default: the build of this executable)"},
        {"coverage-build", "DIR",
        "the coverage build of scripts/test.sh (default build/coverage)"},
        {"fuzz-build", "DIR",
        "the fuzz build of scripts/test.sh (default build/fuzz)"},
        {"quick", "",
        "only the fast tests and a 5 frame/s replay (never PASS)"},
        {"expect-hash", "HASH",
        "refuse to run unless the configuration's sha256 is HASH"}},
        "0 PASS, 1 FAIL, 2 usage error, 3 INCOMPLETE"};
    return spec;
}

int cmd_evidence(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, evidence_spec());
    if (a.help) {
        out << help_text(evidence_spec());
        return 0;
    }
    if (a.positional.size() != 1) throw UsageError("expected exactly one CONFIG argument (see --help)");
    if (!a.get("out")) throw UsageError("--out DIR is required");
    char self[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw UsageError("cannot find this executable (/proc/self/exe)");
    self[n] = '\0';
    std::vector<std::string> args = {"python3", std::string(SSM_SOURCE_DIR) + "/tools/evidence.py", a.positional[0],
                                     "--out", *a.get("out"), "--ssm", self, "--build", a.get("build").value_or(SSM_BUILD_DIR)};
    for (const char* k : {"coverage-build", "fuzz-build", "expect-hash"})
        if (auto v = a.get(k)) args.insert(args.end(), {std::string("--") + k, *v});
    if (a.get("quick")) args.push_back("--quick");
    out.flush();
    err.flush();
    const pid_t pid = fork();
    if (pid < 0) throw UsageError("cannot start python3");
    if (pid == 0) {
        std::vector<char*> av;
        for (auto& s : args) av.push_back(s.data());
        av.push_back(nullptr);
        execvp("python3", av.data());
        std::cerr << "ssm evidence: cannot run python3\n";
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) throw UsageError("lost the evidence collector");
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace ssm::cli
