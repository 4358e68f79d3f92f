// `ssm verify`: passes on the shipped examples; fails, with a counterexample,
// on a planted violation (a kernel built from thresholds 2 cm too small).
// Verifies: REQ-CLI-006
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "verify.hpp"

namespace fs = std::filesystem;
using namespace ssm::cli;

namespace {
const fs::path kRoot = SSM_SOURCE_DIR;
std::string scenario(char s) { return (kRoot / "examples/paper" / (std::string("scenario_") + s + ".json")).string(); }
}  // namespace

TEST(Verify, PassesOnTheShippedExamples) {
    for (char s : {'a', 'b', 'c'}) {
        const auto cc = ssm::config::load_cell_config(scenario(s));
        std::ostringstream progress;
        const auto r = run_verify(cc, 400, 7, kernel_decide, progress);
        ASSERT_EQ(5u, r.size());
        EXPECT_EQ("PASS", r[0].status) << r[0].message;
        EXPECT_EQ("PASS", r[1].status) << r[1].message;
        EXPECT_EQ("PASS", r[2].status) << r[2].message;  // the Nao chain
        EXPECT_EQ("SKIP", r[3].status);                   // thresholds given directly
        EXPECT_EQ("SKIP", r[4].status);                   // not implemented, said so
        EXPECT_NE(std::string::npos, progress.str().find("kernel-reference 400/400"));
    }
}

TEST(Verify, CatchesAKernelThatIsLessSevere) {
    const auto cc = ssm::config::load_cell_config(scenario('a'));
    const DecideFn shrunk = [](const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
        ssm_config bad = c;
        bad.s_p_m = std::max(0.0, c.s_p_m - 0.02);
        bad.s_p_red_m = std::max(bad.s_p_m, c.s_p_red_m - 0.02);
        return kernel_decide(bad, h, r);
    };
    std::ostringstream progress;
    const auto r = run_verify(cc, 400, 7, shrunk, progress);
    EXPECT_EQ("FAIL", r[0].status);
    EXPECT_NE(std::string::npos, r[0].message.find("LESS severe"));
    const auto frame = nlohmann::json::parse(r[0].counterexample);  // replayable with ssm monitor
    EXPECT_TRUE(frame.contains("persons"));
    EXPECT_EQ("PASS", r[1].status);
    const std::string xml = junit_xml(r);
    EXPECT_NE(std::string::npos, xml.find("failures=\"1\""));
    EXPECT_NE(std::string::npos, xml.find("<failure message="));
    EXPECT_NE(std::string::npos, xml.find("<skipped message=\"not implemented"));
}

TEST(Verify, CommandLineAndIsoCheck) {
    const fs::path tmp = fs::temp_directory_path() / "ssm_verify_iso.json";
    std::ofstream(tmp) << R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18","offsets":{"all":{"h_compen":0.1}}},
      "robot":{"chain":"nao_right_arm"},
      "separation":{"iso15066":{"v_r":0.25,"T_r":0.05,"sensing_latency":0.05,"deceleration":2.5,"Z_d":0.02}}})";
    std::vector<std::string> args = {"ssm", "verify", tmp.string(), "--cases", "200", "--seed", "3", "--junit",
                                     (fs::temp_directory_path() / "ssm_verify.xml").string()};
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    std::istringstream in;
    std::ostringstream out, err;
    EXPECT_EQ(0, run(int(argv.size()), argv.data(), in, out, err)) << out.str() << err.str();
    EXPECT_NE(std::string::npos, out.str().find("iso15066-thresholds    PASS"));
    EXPECT_NE(std::string::npos, out.str().find("kernel-reference       PASS cases 200"));
    std::ifstream x(fs::temp_directory_path() / "ssm_verify.xml");
    std::stringstream xs;
    xs << x.rdbuf();
    EXPECT_NE(std::string::npos, xs.str().find("<testsuite name=\"ssm verify\" tests=\"5\" failures=\"0\" skipped=\"1\">"));
    args[4] = "x";
    argv.clear();
    for (auto& s : args) argv.push_back(s.data());
    EXPECT_EQ(2, run(int(argv.size()), argv.data(), in, out, err));
    fs::remove(tmp);
}
