// libFuzzer target: the tables written as text, on arbitrary file contents:
// joint logs (CSV and JSON lines, adapters/robots) and calibration point
// pairs (CSV and JSON, adapters/perception). The first byte picks the format.
// Invariants: a joint log that loads names at least one joint, each once, has
// at least one sample, every sample a finite time (non-decreasing) and one
// finite value per joint, and it reads back the same after being written as
// JSON lines, and as CSV unless a name cannot be a CSV column (then that
// write is refused); each joint name is non-empty; loaded pairs are as many camera as robot points, all finite; a
// refusal is the reader's own error type, names the file first and is one
// line of UTF-8 text (spec/inputs.md rule 7). No other exception, no crash.
// Verifies: REQ-ROB-004, REQ-INP-005
// SPDX-License-Identifier: Apache-2.0
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "ssm/perception/lift.hpp"
#include "ssm/robots/joint_log.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {

void check_log(const ssm::robots::JointLog& log, const std::string& base) {
    FUZZ_CHECK(!log.joints.empty());
    FUZZ_CHECK(std::set<std::string>(log.joints.begin(), log.joints.end()).size() == log.joints.size());
    FUZZ_CHECK(!log.t.empty() && log.t.size() == log.q.size());
    for (size_t k = 0; k < log.t.size(); ++k) {
        FUZZ_CHECK(std::isfinite(log.t[k]));
        FUZZ_CHECK(k == 0 || log.t[k] >= log.t[k - 1]);
        FUZZ_CHECK(log.q[k].size() == log.joints.size());
        for (double v : log.q[k]) FUZZ_CHECK(std::isfinite(v));
    }
    // Written as JSON lines (the robot side's own format) and read back: the same log.
    const std::string again = base + "_again.jsonl";
    ssm::robots::write_joint_log(again, log);
    const ssm::robots::JointLog back = ssm::robots::read_joint_log(again);
    std::remove(again.c_str());
    FUZZ_CHECK(back.joints == log.joints && back.t == log.t && back.q == log.q);
    // Written as CSV: refused exactly when a name cannot be a column (a comma, a space at an
    // end), else the same names and values (the times are written to 1 ns).
    bool column_names = true;
    for (const std::string& n : log.joints) {
        FUZZ_CHECK(!n.empty());
        column_names = column_names && n.find(',') == std::string::npos && n.front() != ' ' && n.back() != ' ';
    }
    const std::string csv = base + "_again.csv";
    bool written = true;
    try {
        ssm::robots::write_joint_log(csv, log);
    } catch (const ssm::robots::JointLogError&) {
        written = false;
    }
    FUZZ_CHECK(written == column_names);
    if (written) {
        const ssm::robots::JointLog c = ssm::robots::read_joint_log(csv);
        FUZZ_CHECK(c.joints == log.joints && c.q == log.q);
    }
    std::remove(csv.c_str());
}

void check_message(const std::string& what, const std::string& path) {
    FUZZ_CHECK(what.rfind(path, 0) == 0);
    FUZZ_CHECK(ssm_fuzz::utf8_text(what));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const char* kExt[] = {".csv", ".jsonl", ".csv", ".json"};
    const int which = data[0] % 4;
    const std::string base = "/tmp/ssm_fuzz_tables_" + std::to_string(getpid());
    const std::string path = base + kExt[which];
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        if (which < 2) {
            check_log(ssm::robots::read_joint_log(path), base);
        } else {
            std::vector<Eigen::Vector3d> cam, rob;
            ssm::perception::load_pairs(path, cam, rob);
            FUZZ_CHECK(cam.size() == rob.size());
            for (size_t k = 0; k < cam.size(); ++k) FUZZ_CHECK(cam[k].allFinite() && rob[k].allFinite());
        }
    } catch (const ssm::robots::JointLogError& e) {
        FUZZ_CHECK(which < 2);
        check_message(e.what(), path);
    } catch (const ssm::perception::CalibrationError& e) {
        FUZZ_CHECK(which >= 2);
        check_message(e.what(), path);
    }
    std::remove(path.c_str());
    return 0;
}
