// Cell configuration files: loading, groups, precedence, hash, errors.
// Verifies: REQ-CFG-001, REQ-CFG-002, REQ-CFG-003, REQ-CFG-004, REQ-CFG-005, REQ-CFG-013, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "ssm/config/cell_config.hpp"
#include "ssm/config/sha256.hpp"

using namespace ssm::config;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    return s;
}
const fs::path kRoot = SSM_SOURCE_DIR;
}  // namespace

TEST(Sha256, FipsVectors) {
    EXPECT_EQ("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855", sha256_hex(""));
    EXPECT_EQ("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad", sha256_hex("abc"));
    EXPECT_EQ("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1",
              sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"));
    EXPECT_EQ("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0",
              sha256_hex(std::string(1000000, 'a')));
}

TEST(CellConfig, PaperScenariosLoadAndMatchTheKernelTables) {
    for (const char* s : {"a", "b", "c"}) {
        const CellConfig cc = load_cell_config((kRoot / "examples/paper" / (std::string("scenario_") + s + ".json")).string());
        EXPECT_EQ("COCO18", cc.keypoint_set);
        ASSERT_EQ(18u, cc.human.size());
        ASSERT_EQ(3u, cc.robot.size());
        const ssm_config& k = *cc.kernel;
        EXPECT_DOUBLE_EQ(0.25, k.h_compen_m[cc.human_index("neck")]);
        EXPECT_DOUBLE_EQ(0.10, k.h_compen_m[cc.human_index("l_eye")]);
        EXPECT_DOUBLE_EQ(0.15, k.h_compen_m[cc.human_index("r_wrist")]);
        EXPECT_DOUBLE_EQ(0.0, k.h_compen_m[cc.human_index("l_ankle")]);
        EXPECT_DOUBLE_EQ(0.06, k.r_compen_m[cc.robot_index("end_effector")]);
        EXPECT_DOUBLE_EQ(s[0] == 'a' ? 0.0 : 0.15, k.h_s_m[cc.human_index("r_ear")]);
        EXPECT_DOUBLE_EQ(0.0, k.h_s_m[cc.human_index("r_wrist")]);
        EXPECT_DOUBLE_EQ(s[0] == 'c' ? 0.10 : 0.0, k.r_s_m[cc.robot_index("end_effector")]);
        EXPECT_EQ(17u, k.n_limbs);
        EXPECT_EQ(64u, cc.hash.size());
        ASSERT_TRUE(cc.chain != nullptr);  // Nao left arm by the kernel's FK
        EXPECT_EQ("nao_left_arm", cc.chain_name);
        EXPECT_EQ(5u, cc.joint_names.size());
        EXPECT_EQ((std::vector<std::string>{"end_effector", "wrist", "elbow"}), cc.robot);
    }
}

TEST(CellConfig, HashIgnoresKeyOrderWhiteSpaceAndNumberSpelling) {
    const std::string a = R"({"format":"ssm-cell/1","human":{"keypoints":["a","b"]},
        "robot":{"keypoints":[{"name":"ee","r_compen":0.06}]},"separation":{"s_p":0.05,"s_p_red":0.2}})";
    const std::string b = R"({ "separation": {"s_p_red": 2e-1, "s_p": 0.050},
        "robot": {"keypoints": [{"r_compen": 6.0e-2, "name": "ee"}]},
        "human": {"keypoints": ["a", "b"]}, "format": "ssm-cell/1" })";
    const std::string c = R"({"format":"ssm-cell/1","human":{"keypoints":["a","b"]},
        "robot":{"keypoints":[{"name":"ee","r_compen":0.07}]},"separation":{"s_p":0.05,"s_p_red":0.2}})";
    const std::string d = R"({"format":"ssm-cell/1","human":{"keypoints":["b","a"]},
        "robot":{"keypoints":[{"name":"ee","r_compen":0.06}]},"separation":{"s_p":0.05,"s_p_red":0.2}})";
    EXPECT_EQ(parse_cell_config(a, "a").hash, parse_cell_config(b, "b").hash);
    EXPECT_NE(parse_cell_config(a, "a").hash, parse_cell_config(c, "c").hash);
    EXPECT_NE(parse_cell_config(a, "a").hash, parse_cell_config(d, "d").hash);  // array order matters
    EXPECT_EQ(canonical_json(nlohmann::json::parse("[1, 1.0, 0.10]")), "[1.0,1.0,0.1]");
}

TEST(CellConfig, MoreSpecificOffsetWins) {
    const std::string t = R"({"format":"ssm-cell/1",
      "human":{"keypoints":"BODY25","groups":{"face":["nose","r_eye","l_eye"]},
               "offsets":{"all":{"h_s":0.01,"h_compen":0.02},"head":{"h_s":0.2},"face":{"h_s":0.3},
                          "nose":{"h_s":0.4},"feet":{"h_compen":0.05}}},
      "robot":{"keypoints":[{"name":"tool"}]},"separation":{"s_p":0.1,"s_p_red":0.3},
      "pairs":[{"human":"wrists","robot":"tool","extra":0.05}]})";
    const CellConfig cc = parse_cell_config(t, "t.json");
    const ssm_config& k = *cc.kernel;
    EXPECT_EQ(25u, k.n_human);
    EXPECT_DOUBLE_EQ(0.4, k.h_s_m[cc.human_index("nose")]);    // keypoint
    EXPECT_DOUBLE_EQ(0.3, k.h_s_m[cc.human_index("l_eye")]);   // face (3) beats head (6)
    EXPECT_DOUBLE_EQ(0.2, k.h_s_m[cc.human_index("l_ear")]);   // head beats all
    EXPECT_DOUBLE_EQ(0.01, k.h_s_m[cc.human_index("r_knee")]); // all
    EXPECT_DOUBLE_EQ(0.05, k.h_compen_m[cc.human_index("l_heel")]);
    EXPECT_DOUBLE_EQ(0.02, k.h_compen_m[cc.human_index("nose")]);
    EXPECT_EQ(2u, k.n_pair_offsets);  // the group expands to both wrists
    EXPECT_EQ(24u, k.n_limbs);        // BODY_25 default limbs
    EXPECT_DOUBLE_EQ(0.2, k.max_human_age_s);  // defaults
    EXPECT_EQ(uint32_t(SSM_RESTART_MANUAL), k.restart);
}

// BODY_25B is built in: its 25 names, the head group with the top of the head,
// and the body model's 24 default limbs. A custom list gets the body model's
// limbs among its names for "default", and none when absent.
// Verifies: REQ-CFG-003, REQ-PER-012
TEST(CellConfig, Body25BIsBuiltInAndACustomSubsetTakesTheModelsLimbs) {
    const std::string t = R"({"format":"ssm-cell/1",
      "human":{"keypoints":"BODY25B","offsets":{"head":{"h_s":0.2},"feet":{"h_compen":0.05}}},
      "robot":{"keypoints":[{"name":"tool"}]},"separation":{"s_p":0.1,"s_p_red":0.3}})";
    const CellConfig cc = parse_cell_config(t, "b.json");
    EXPECT_EQ("BODY25B", cc.keypoint_set);
    EXPECT_EQ(25u, cc.kernel->n_human);
    EXPECT_EQ("head_top", cc.human[18]);
    EXPECT_DOUBLE_EQ(0.2, cc.kernel->h_s_m[cc.human_index("head_top")]);
    EXPECT_DOUBLE_EQ(0.05, cc.kernel->h_compen_m[cc.human_index("r_heel")]);
    EXPECT_EQ(24u, cc.kernel->n_limbs);
    const std::string sub = R"({"format":"ssm-cell/1","human":{"keypoints":["neck","r_shoulder","r_elbow","r_wrist"],
      "limbs":"default"},"robot":{"keypoints":[{"name":"tool"}]},"separation":{"s_p":0.1,"s_p_red":0.3}})";
    const CellConfig s = parse_cell_config(sub, "s.json");
    EXPECT_EQ("custom", s.keypoint_set);
    ASSERT_EQ(3u, s.kernel->n_limbs);  // neck-r_shoulder 0.30, r_shoulder-r_elbow 0.40, r_elbow-r_wrist 0.35
    EXPECT_DOUBLE_EQ(0.30, s.kernel->limbs[0].max_length_m);
    EXPECT_DOUBLE_EQ(0.40, s.kernel->limbs[1].max_length_m);
    EXPECT_DOUBLE_EQ(0.35, s.kernel->limbs[2].max_length_m);
    const std::string absent = R"({"format":"ssm-cell/1","human":{"keypoints":["neck","r_shoulder","r_elbow","r_wrist"]},
      "robot":{"keypoints":[{"name":"tool"}]},"separation":{"s_p":0.1,"s_p_red":0.3}})";
    EXPECT_EQ(0u, parse_cell_config(absent, "a.json").kernel->n_limbs);
}

TEST(CellConfig, IsoSeparationFeedsTheKernel) {
    const std::string t = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_h":1.6,"v_r":1.0,"T_r":0.1,"sensing_latency":0.05,"deceleration":2.0,
                                "Z_d":0.05,"Z_r":0.01}}})";
    const CellConfig cc = parse_cell_config(t, "iso.json");
    ASSERT_TRUE(cc.iso.has_value());
    EXPECT_NEAR(0.8375, cc.kernel->s_p_m, 1e-12);
    EXPECT_NEAR(1.50, cc.kernel->s_p_red_m, 1e-12);
}

// Verifies: REQ-CFG-014
TEST(CellConfig, IsoSpeedPolicyFillsTheSpeedTable) {
    const std::string t = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_h":1.6,"v_r":1.0,"T_r":0.1,"sensing_latency":0.05,"deceleration":2.0,
                                "Z_d":0.05,"Z_r":0.01},
                    "speed_policy":"iso15066","speed_levels":5,"min_speed_fraction":0.2}})";
    const CellConfig cc = parse_cell_config(t, "iso.json");
    EXPECT_EQ(uint32_t(SSM_SPEED_ISO15066), cc.kernel->speed_policy);
    EXPECT_EQ(5u, cc.kernel->n_speed_levels);
    EXPECT_EQ(0.2, cc.kernel->min_speed_fraction);
    EXPECT_NEAR(0.30 + 1e-9, cc.kernel->speed_s_p_m[0], 1e-12);
    EXPECT_NEAR(0.8375 + 1e-9, cc.kernel->speed_s_p_m[2], 1e-12);
    EXPECT_NEAR(1.50 + 1e-9, cc.kernel->speed_s_p_m[4], 1e-12);
    // The default: the paper's policy, the level fields 0 (and the hash unchanged by omission).
    const std::string paper = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},"separation":{"s_p":0.2,"s_p_red":0.4}})";
    const CellConfig pc = parse_cell_config(paper, "paper.json");
    EXPECT_EQ(uint32_t(SSM_SPEED_PAPER), pc.kernel->speed_policy);
    EXPECT_EQ(0u, pc.kernel->n_speed_levels);
}

// Verifies: REQ-CFG-017, REQ-KER-073
TEST(CellConfig, DirectedSpeedFillsTheDirectedColumns) {
    const std::string t = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_h":1.6,"v_r":1.0,"T_r":0.1,"sensing_latency":0.05,"deceleration":2.0,
                                "Z_d":0.05,"Z_r":0.01},
                    "speed_policy":"iso15066","speed_levels":5,"directed_speed":true}})";
    const CellConfig cc = parse_cell_config(t, "iso.json");
    const ssm_config& k = *cc.kernel;
    EXPECT_EQ(1u, k.directed_speed);
    EXPECT_EQ(1.0, k.speed_v_r_m_s);
    // Column q at level 4 (s = 1): 1.6 * 0.65 + 0.15 q/8 + 0.25 + 0.06.
    for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q)
        EXPECT_NEAR(1.35 + 0.15 * q / 8.0 + 1e-9, k.speed_s_p_dir_m[q][4], 1e-12) << q;
    EXPECT_EQ(SSM_OK, ssm_config_validate(&k, nullptr));
    // Without the key: no directed columns.
    const std::string off = std::string(t).replace(t.find(R"(,"directed_speed":true)"), 22, "");
    EXPECT_EQ(0u, parse_cell_config(off, "off.json").kernel->directed_speed);
}

// Verifies: REQ-CFG-016
TEST(CellConfig, ManufacturersStoppingTableAndItsRefusals) {
    const std::string base = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_h":2.0,"v_r":1.0,"T_r":0.1,TABLE},
                    "speed_policy":"iso15066","speed_levels":5}})";
    auto with = [&](const std::string& t) { return std::string(base).replace(base.find("TABLE"), 5, t); };
    const CellConfig cc = parse_cell_config(with(R"("stopping_table":[{"speed":0.25,"T_s":0.1,"distance":0.0125},
        {"speed":0.5,"T_s":0.2,"distance":0.05},{"speed":1.0,"T_s":0.45,"distance":0.22}])"), "t.json");
    EXPECT_NEAR(0.4125 + 1e-9, cc.kernel->speed_s_p_m[0], 1e-12);  // S_p(0): the first sample
    EXPECT_NEAR(1.395 + 1e-9, cc.kernel->speed_s_p_m[3], 1e-12);   // 0.75 m/s: the 1.0 m/s sample
    EXPECT_NEAR(1.42, cc.kernel->s_p_red_m, 1e-12);
    auto refusal = [&](const std::string& t) {
        try {
            (void)parse_cell_config(with(t), "t.json");
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ("t.json: /separation/iso15066/stopping_table/1: {\"T_s\":0.1,\"distance\":0.22,\"speed\":1.0}: "
              "T_s decreases with speed (a table that does not bound the speeds between its samples)",
              refusal(R"("stopping_table":[{"speed":0.5,"T_s":0.2,"distance":0.05},{"speed":1.0,"T_s":0.1,"distance":0.22}])"));
    EXPECT_EQ("t.json: /separation/iso15066/stopping_table: [{\"T_s\":0.2,\"distance\":0.05,\"speed\":0.5}]: "
              "the last sample's speed is below v_r (the table must cover full speed)",
              refusal(R"("stopping_table":[{"speed":0.5,"T_s":0.2,"distance":0.05}])"));
    EXPECT_EQ("t.json: /separation/iso15066/stopping_table/0/time: 0.2: unknown key",
              refusal(R"("stopping_table":[{"speed":1.0,"time":0.2,"T_s":0.2,"distance":0.05}])"));
    EXPECT_EQ("t.json: /separation/iso15066/stopping_table: []: needs at least one sample",
              refusal(R"("stopping_table":[])"));
    EXPECT_NE(std::string::npos, refusal(R"("deceleration":1.0,"stopping_table":[{"speed":1.0,"T_s":0.2,"distance":0.05}])")
                                     .find("give either a stopping table, or a deceleration"));
}

// Verifies: REQ-CFG-015
TEST(CellConfig, ReachBoundWithTheDataAgeAsDefaultGap) {
    const std::string base = R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18",REACH},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},"separation":{"s_p":0.2,"s_p_red":0.4},
      "data":{"max_human_age":0.15,"max_robot_age":0.2}})";
    auto with = [&](const std::string& reach) { return std::string(base).replace(base.find("REACH"), 5, reach); };
    const CellConfig a = parse_cell_config(with(R"("reach":{"speed":1.6})"), "a.json");
    EXPECT_EQ(1.6, a.kernel->reach_speed_m_s);
    EXPECT_EQ(0.15, a.kernel->reach_gap_s);
    const CellConfig b = parse_cell_config(with(R"("reach":{"speed":2.0,"gap":0.5})"), "b.json");
    EXPECT_EQ(0.5, b.kernel->reach_gap_s);
    const CellConfig off = parse_cell_config(with(R"("min_confidence":0.1)"), "off.json");
    EXPECT_EQ(0.0, off.kernel->reach_speed_m_s);
    EXPECT_EQ(0.0, off.kernel->reach_gap_s);
    auto refusal = [&](const std::string& reach) {
        try {
            parse_cell_config(with(reach), "bad.json");
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ("bad.json: /human/reach/speed: 4.0: must be <= 3.0", refusal(R"("reach":{"speed":4,"gap":0.2})"));
    EXPECT_EQ("bad.json: /human/reach/gap: 0.0: must be > 0", refusal(R"("reach":{"speed":1.6,"gap":0})"));
    EXPECT_EQ("bad.json: /human/reach/gap: 0.2: must be 0 (under the paper speed policy, or with the reachability bound off)",
              refusal(R"("reach":{"speed":0,"gap":0.2})"));
    EXPECT_NE(std::string::npos, refusal(R"("reach":{"speed":1.6,"window":1})").find("/human/reach/window"));
}

// tests/data/bad_configs/: every file must fail with exactly its .expect message.
TEST(CellConfig, BadConfigurationsGiveTheirErrors) {
    const fs::path dir = kRoot / "tests/data/bad_configs";
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        ++n;
        const std::string name = e.path().filename().string();
        fs::path expect = e.path();
        expect.replace_extension(".expect");
        ASSERT_TRUE(fs::exists(expect)) << name << " has no .expect file";
        const std::string want = trim(slurp(expect));
        try {
            parse_cell_config(slurp(e.path()), name);
            ADD_FAILURE() << name << ": accepted, expected: " << want;
        } catch (const ConfigError& err) {
            EXPECT_EQ(want, std::string(err.what())) << name;
        }
    }
    EXPECT_GE(n, 30);
}

// The hash covers the URDF and its meshes (spec/config-hash.md): a copy
// elsewhere keeps it; a changed joint origin or mesh byte changes it.
// Verifies: REQ-CFG-022
TEST(CellConfig, HashCoversTheUrdfAndItsMeshes) {
    const CellConfig orig = load_cell_config((kRoot / "examples/urdf/ur5_cell.json").string());
    ASSERT_FALSE(orig.referenced.empty());
    EXPECT_EQ(0u, orig.referenced.rfind("file ../../tests/data/urdf/ur5.urdf sha256:", 0)) << orig.referenced;
    EXPECT_NE(std::string::npos, orig.referenced.find("\nmesh ")) << orig.referenced;
    EXPECT_EQ(sha256_hex(orig.canonical + "\n" + orig.referenced), orig.hash);
    // The paper's cells reference nothing: the hash of the canonical text alone.
    const CellConfig paper = load_cell_config((kRoot / "examples/paper/scenario_a.json").string());
    EXPECT_TRUE(paper.referenced.empty());
    EXPECT_EQ(sha256_hex(paper.canonical), paper.hash);

    // A copy of the tree's relevant part elsewhere: same hash.
    const fs::path d = fs::temp_directory_path() / ("ssm_test_hash_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d / "examples/urdf");
    fs::create_directories(d / "tests/data");
    fs::copy(kRoot / "examples/urdf/ur5_cell.json", d / "examples/urdf/ur5_cell.json");
    fs::copy(kRoot / "tests/data/urdf", d / "tests/data/urdf", fs::copy_options::recursive);
    const std::string cell = (d / "examples/urdf/ur5_cell.json").string();
    EXPECT_EQ(orig.hash, load_cell_config(cell).hash);
    // A joint origin changed in the URDF: another hash.
    const fs::path urdf = d / "tests/data/urdf/ur5.urdf";
    std::string text = slurp(urdf);
    const std::string from = "<origin rpy=\"0.0 0.0 0.0\" xyz=\"0.0 0.0 0.089159\"/>";
    const size_t at = text.find(from);
    ASSERT_NE(std::string::npos, at) << "the UR5 shoulder origin moved in the fixture";
    text.replace(at, from.size(), "<origin rpy=\"0.0 0.0 0.0\" xyz=\"0.0 0.0 0.089160\"/>");
    std::ofstream(urdf) << text;
    const std::string h1 = load_cell_config(cell).hash;
    EXPECT_NE(orig.hash, h1);
    // A byte of a mesh changed: another hash again.
    fs::path mesh;
    for (const auto& e : fs::recursive_directory_iterator(d / "tests/data/urdf/meshes"))
        if (e.is_regular_file() && orig.referenced.find(e.path().filename().string()) != std::string::npos) {
            mesh = e.path();
            break;
        }
    ASSERT_FALSE(mesh.empty());
    { std::ofstream(mesh, std::ios::app) << " "; }
    EXPECT_NE(h1, load_cell_config(cell).hash);
    fs::remove_all(d);
}
