// `ssm evidence CONFIG --out DIR [--quick] [--build DIR]`: runs the evidence
// collector (tools/evidence.py) of the source tree that BUILD was configured
// from (its CMakeCache.txt), with this executable and that build. BUILD
// defaults to the build tree this executable lies in; nothing of the source
// or build location is compiled into the binary.
// Implements: REQ-EVD-001, REQ-CLI-011
// SPDX-License-Identifier: Apache-2.0
#include <sys/wait.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli.hpp"

namespace ssm::cli {

const CommandSpec& evidence_spec() {
    static const CommandSpec spec{
        "evidence",
        "CONFIG --out DIR",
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
        {{"out", "DIR", "output folder (replaced whole at the end)"},
         {"build", "BUILD",
          "the build whose tests run (default: the build tree this executable lies in; an\n"
          "installed ssm has none and needs --build)"},
         {"coverage-build", "DIR", "the coverage build of scripts/test.sh (default build/coverage)"},
         {"fuzz-build", "DIR", "the fuzz build of scripts/test.sh (default build/fuzz)"},
         {"quick", "", "only the fast tests and a 5 frame/s replay (never PASS)"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}},
        "0 PASS, 1 FAIL, 2 usage error, 3 INCOMPLETE"};
    return spec;
}

namespace {

namespace fs = std::filesystem;

// The build tree `exe` lies in: the nearest folder above it with a CMakeCache.txt.
std::optional<fs::path> enclosing_build(const fs::path& exe) {
    for (fs::path d = exe.parent_path(); !d.empty(); d = d.parent_path()) {
        if (fs::is_regular_file(d / "CMakeCache.txt"))
            return d;
        if (d == d.root_path())
            break;
    }
    return std::nullopt;
}

// The source tree BUILD was configured from (CMAKE_HOME_DIRECTORY in its cache).
fs::path source_of(const fs::path& build) {
    if (!fs::is_directory(build))
        throw UsageError("--build " + build.string() + ": no such build directory");
    std::ifstream in(build / "CMakeCache.txt");
    if (!in)
        throw UsageError("--build " + build.string() + ": not a CMake build tree (no readable CMakeCache.txt)");
    const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
    for (std::string line; std::getline(in, line);)
        if (line.rfind(key, 0) == 0)
            return line.substr(key.size());
    throw UsageError(build.string() + "/CMakeCache.txt: no CMAKE_HOME_DIRECTORY (not a CMake build tree)");
}

}  // namespace

int cmd_evidence(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, evidence_spec());
    if (a.help) {
        out << help_text(evidence_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one CONFIG argument (see --help)");
    if (!a.get("out"))
        throw UsageError("--out DIR is required");
    char self[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0)
        throw UsageError("cannot find this executable (/proc/self/exe)");
    self[n] = '\0';
    std::optional<fs::path> build = a.get("build") ? std::optional<fs::path>(*a.get("build")) : enclosing_build(self);
    if (!build)
        throw UsageError(std::string(self) +
                         " lies in no build tree (an installed ssm): name the test build with --build BUILD");
    const fs::path tool = source_of(*build) / "tools" / "evidence.py";
    if (!fs::is_regular_file(tool))
        throw UsageError("the source of " + build->string() + " has no " + tool.string());
    std::vector<std::string> args = {"python3", tool.string(), a.positional[0], "--out",        *a.get("out"),
                                     "--ssm",   self,          "--build",       build->string()};
    for (const char* k : {"coverage-build", "fuzz-build", "expect-hash"})
        if (auto v = a.get(k))
            args.insert(args.end(), {std::string("--") + k, *v});
    if (a.get("quick"))
        args.push_back("--quick");
    out.flush();
    err.flush();
    const pid_t pid = fork();
    if (pid < 0)
        throw UsageError("cannot start python3");
    if (pid == 0) {
        std::vector<char*> av;
        for (auto& s : args)
            av.push_back(s.data());
        av.push_back(nullptr);
        execvp("python3", av.data());
        std::cerr << "ssm evidence: cannot run python3\n";
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0)
        throw UsageError("lost the evidence collector");
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace ssm::cli
