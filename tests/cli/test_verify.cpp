// `ssm verify`: passes on the shipped examples; fails, with a counterexample,
// on a planted violation (a kernel built from thresholds 2 cm too small).
// Verifies: REQ-CLI-006
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cli.hpp"
#include "ssm/verify/verify.hpp"

namespace fs = std::filesystem;
using namespace ssm::verify;
using ssm::cli::run;

namespace {
const fs::path kRoot = SSM_SOURCE_DIR;
std::string scenario(char s) { return (kRoot / "examples/paper" / (std::string("scenario_") + s + ".json")).string(); }
}  // namespace

// Verifies: REQ-CMP-003
TEST(Verify, PassesOnTheComputedCellAndFindsThePapersCompensationShort) {
    for (char s : {'a', 'b', 'c'}) {
        const auto cc = ssm::config::load_cell_config(scenario(s));
        std::ostringstream progress;
        const auto r = run_verify(cc, 400, 7, kernel_decide, progress);
        ASSERT_EQ(5u, r.size());
        EXPECT_EQ("PASS", r[0].status) << r[0].message;
        EXPECT_EQ("PASS", r[1].status) << r[1].message;
        EXPECT_EQ("PASS", r[2].status) << r[2].message;  // the Nao chain
        EXPECT_EQ("SKIP", r[3].status);                   // thresholds given directly
        // The paper's hand-measured Table I values do not cover the capsule body
        // under its own nearest-keypoint rule (hips, knees and ankles are 0):
        // a finding, reported with the uncovered point.
        EXPECT_EQ("FAIL", r[4].status) << r[4].message;
        EXPECT_NE(std::string::npos, r[4].counterexample.find("no keypoint covers it")) << r[4].counterexample;
        EXPECT_NE(std::string::npos, progress.str().find("kernel-reference 400/400"));
    }
    // The cell with computed compensation passes every check.
    const auto cc = ssm::config::load_cell_config((kRoot / "examples/sim/computed_cell.json").string());
    std::ostringstream progress;
    const auto r = run_verify(cc, 400, 7, kernel_decide, progress);
    for (const auto& c : r) EXPECT_EQ("PASS", c.status) << c.name << ": " << c.message;
    EXPECT_NE(std::string::npos, progress.str().find("compensation-coverage (robot) 300/300"));
}

// Verifies: REQ-CMP-003
TEST(Verify, CatchesPlantedCompensationViolations) {
    const std::string text = [] {
        std::ifstream f(kRoot / "examples/sim/computed_cell.json");
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }();
    auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
        nlohmann::json j = nlohmann::json::parse(text);
        edit(j);
        return ssm::config::parse_cell_config(j.dump(), "planted.json");
    };
    // A robot compensation too small for its link: the elbow's 0.06 m of the
    // paper does not reach the shoulder end of the upper arm.
    const auto robot = with([](nlohmann::json& j) { j["robot"]["keypoints"][2]["r_compen"] = 0.06; });
    std::ostringstream p1;
    const auto r1 = run_verify(robot, 200, 5, kernel_decide, p1);
    EXPECT_EQ("FAIL", r1[4].status);
    EXPECT_NE(std::string::npos, r1[4].counterexample.find("nao_left_arm at LShoulderPitch=")) << r1[4].counterexample;
    EXPECT_NE(std::string::npos, r1[4].counterexample.find("upper_arm")) << r1[4].counterexample;
    // A human compensation too small for the body model: wrists at the paper's
    // 0.15 m leave the hands uncovered.
    const auto human = with([](nlohmann::json& j) {
        j["human"]["offsets"]["r_wrist"]["h_compen"] = 0.15;
        j["human"]["offsets"]["l_wrist"]["h_compen"] = 0.15;
    });
    std::ostringstream p2;
    const auto r2 = run_verify(human, 200, 5, kernel_decide, p2);
    EXPECT_EQ("FAIL", r2[4].status);
    EXPECT_NE(std::string::npos, r2[4].counterexample.find("human body model at pose random:")) << r2[4].counterexample;
    EXPECT_NE(std::string::npos, r2[4].counterexample.find("hand")) << r2[4].counterexample;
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
    EXPECT_NE(std::string::npos, xml.find("failures=\"2\""));  // and the paper's compensation (above)
    EXPECT_NE(std::string::npos, xml.find("<failure message="));
    EXPECT_NE(std::string::npos, xml.find("<skipped message=\"S_p and S_p_red are given directly"));
}

// The iso15066 speed policy: the kernel's level against the reference's;
// a kernel whose speed table is 2 cm too small is caught.
// Verifies: REQ-CLI-006, REQ-KER-071
TEST(Verify, IsoSpeedPolicyPassesAndALessSevereTableFails) {
    const auto cc = ssm::config::load_cell_config((kRoot / "examples/paper/scenario_a_iso15066.json").string());
    std::ostringstream progress;
    const auto ok = run_verify(cc, 400, 7, kernel_decide, progress);
    EXPECT_EQ("kernel-reference", ok[0].name);
    EXPECT_EQ("PASS", ok[0].status) << ok[0].message;
    const DecideFn shrunk = [](const ssm_config& c, const ssm_human_input& h, const ssm_robot_input& r) {
        ssm_config bad = c;
        for (uint32_t k = 0; k < c.n_speed_levels; ++k) bad.speed_s_p_m[k] = std::max(0.0, c.speed_s_p_m[k] - 0.02);
        return kernel_decide(bad, h, r);
    };
    const auto r = run_verify(cc, 400, 7, shrunk, progress);
    EXPECT_EQ("FAIL", r[0].status);
    EXPECT_NE(std::string::npos, r[0].message.find("kernel speed level"));
    EXPECT_NE(std::string::npos, r[0].message.find("LESS severe"));
}

// Verifies: REQ-CLI-006, REQ-CFG-022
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
    // h_compen 0.1 everywhere does not cover the body model: exit 1.
    EXPECT_EQ(1, run(int(argv.size()), argv.data(), in, out, err)) << out.str() << err.str();
    EXPECT_NE(std::string::npos, out.str().find("compensation-coverage  FAIL"));
    EXPECT_NE(std::string::npos, out.str().find("iso15066-thresholds    PASS"));
    EXPECT_NE(std::string::npos, out.str().find("kernel-reference       PASS cases 200"));
    std::ifstream x(fs::temp_directory_path() / "ssm_verify.xml");
    std::stringstream xs;
    xs << x.rdbuf();
    EXPECT_NE(std::string::npos, xs.str().find("<testsuite name=\"ssm verify\" tests=\"5\" failures=\"1\" skipped=\"0\">"));
    // The report and the JUnit file name the configuration's hash (REQ-CFG-022).
    const std::string hash = ssm::config::load_cell_config(tmp.string()).hash;
    EXPECT_NE(std::string::npos, xs.str().find("<property name=\"config_hash\" value=\"" + hash + "\"/>")) << xs.str();
    EXPECT_NE(std::string::npos, out.str().find("ssm verify: configuration " + tmp.string() + " sha256:" + hash)) << out.str();
    args[4] = "x";
    argv.clear();
    for (auto& s : args) argv.push_back(s.data());
    EXPECT_EQ(2, run(int(argv.size()), argv.data(), in, out, err));
    fs::remove(tmp);
}

// The URDF cells: the shipped Panda, iiwa and UR5 cells (compensation from
// their collision meshes) pass; an elbow coefficient too small for the UR5's
// forearm fails with the link, the point and the joint values.
// Verifies: REQ-CMP-003, REQ-CMP-004
TEST(Verify, UrdfCellsPassAndAPlantedLinkViolationFails) {
    const std::pair<const char*, const char*> cells[] = {
        {"panda_cell", "10 moving links"}, {"iiwa_cell", "7 moving links"}, {"ur5_cell", "7 moving links"}};
    for (const auto& [cell, links] : cells) {
        const auto cc = ssm::config::load_cell_config((kRoot / "examples/urdf" / (std::string(cell) + ".json")).string());
        std::ostringstream progress;
        const auto r = run_verify(cc, 200, 7, kernel_decide, progress);
        for (const auto& c : r) EXPECT_EQ("PASS", c.status) << cell << " " << c.name << ": " << c.message;
        EXPECT_NE(std::string::npos, r[4].message.find(std::string("URDF collision geometry of ") + links)) << r[4].message;
    }
    std::ifstream f(kRoot / "examples/urdf/ur5_cell.json");
    std::stringstream ss;
    ss << f.rdbuf();
    nlohmann::json j = nlohmann::json::parse(ss.str());
    j["robot"]["urdf"]["file"] = (kRoot / "tests/data/urdf/ur5.urdf").string();
    for (auto& k : j["robot"]["urdf"]["keypoints"])
        if (k["name"] == "elbow") k["r_compen"] = 0.05;
    const auto cc = ssm::config::parse_cell_config(j.dump(), "planted_ur5.json");
    std::ostringstream progress;
    const auto r = run_verify(cc, 200, 7, kernel_decide, progress);
    EXPECT_EQ("FAIL", r[4].status) << r[4].message;
    EXPECT_NE(std::string::npos, r[4].counterexample.find("of link ")) << r[4].counterexample;
    EXPECT_NE(std::string::npos, r[4].counterexample.find("no keypoint covers it")) << r[4].counterexample;
    EXPECT_NE(std::string::npos, r[4].counterexample.find("elbow_joint=")) << r[4].counterexample;
    // Geometry that cannot be read (a mesh that is not there) is refused when the
    // cell loads (the hash covers every mesh, REQ-CFG-022), naming the link and the mesh.
    const fs::path urdf = fs::temp_directory_path() / ("ssm_verify_lost_mesh_" + std::to_string(::getpid()) + ".urdf");
    std::ofstream(urdf) << "<robot name='r'><link name='a'/><link name='b'><collision><geometry><mesh filename='gone.stl'/>"
                           "</geometry></collision></link><joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
                           "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
    nlohmann::json lost = nlohmann::json::parse(ss.str());
    lost["robot"]["urdf"] = {{"file", urdf.string()}, {"base", "a"}, {"keypoints", {{{"name", "k"}, {"link", "b"}, {"r_compen", 0.1}}}}};
    try {
        (void)ssm::config::parse_cell_config(lost.dump(), "lost_mesh.json");
        ADD_FAILURE() << "a cell whose mesh is missing loaded";
    } catch (const ssm::config::ConfigError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("lost_mesh.json: /robot/urdf/file: ")) << e.what();
        EXPECT_NE(std::string::npos, std::string(e.what()).find("link 'b': mesh 'gone.stl' not found")) << e.what();
    }
    fs::remove(urdf);
}
