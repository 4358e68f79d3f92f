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
namespace {
const char* kHelp =
    "usage: ssm evidence CONFIG --out DIR [--quick] [--build BUILD] [--coverage-build DIR] [--fuzz-build DIR]\n"
    "\n"
    "Certification evidence for CONFIG and this build, as a self-contained DIR/report.html\n"
    "and a deterministic DIR/index.json (same inputs, same bytes; its SHA-256 beside it):\n"
    "the configuration and its hash, the separation matrices, the ISO/TS 15066 term audit,\n"
    "ssm verify with the compensation-coverage check, the requirements trace with a verdict\n"
    "per requirement from the tests, properties, fuzz targets and proofs verifying it, the\n"
    "test results of BUILD (default: the build of this executable), kernel line and branch\n"
    "coverage (gcovr summary of the coverage build of scripts/test.sh), fuzz campaign logs,\n"
    "proof status, cppcheck and clang-tidy findings on the kernel, the strict warning set,\n"
    "the allocation-free and stack-usage audits, tool versions, the source commit and the\n"
    "scenario plots. Progress on standard error; a summary of what failed at the end\n"
    "(exit 1 when anything failed). --quick runs only the fast tests and a 5 frame/s replay.\n";
}  // namespace

int cmd_evidence(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, {"out", "build", "coverage-build", "fuzz-build"}, {"quick"});
    if (a.help) {
        out << kHelp;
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
    for (const char* k : {"coverage-build", "fuzz-build"})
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
