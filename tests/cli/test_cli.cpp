// The `ssm` command, driven in-process through ssm::cli::run.
// Verifies: REQ-CLI-001, REQ-CLI-002, REQ-CLI-003, REQ-CLI-004, REQ-CFG-006
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "cli.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const fs::path kRoot = SSM_SOURCE_DIR;
struct Result {
    int rc;
    std::string out, err;
};
Result run(std::vector<std::string> args, const std::string& input = "") {
    args.insert(args.begin(), "ssm");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::istringstream in(input);
    std::ostringstream out, err;
    const int rc = ssm::cli::run(int(argv.size()), argv.data(), in, out, err);
    return {rc, out.str(), err.str()};
}
std::string scenario(char s) { return (kRoot / "examples/paper" / (std::string("scenario_") + s + ".json")).string(); }
// The decision lines of `ssm monitor`, without the last one, which must be the
// STOP that the end of the input gives.
std::vector<json> lines(const std::string& s) {
    std::vector<json> v;
    std::istringstream in(s);
    std::string l;
    while (std::getline(in, l)) v.push_back(json::parse(l));
    EXPECT_FALSE(v.empty());
    if (!v.empty()) {
        EXPECT_EQ("STOP", v.back()["mode"]) << v.back().dump();
        EXPECT_EQ("end of input", v.back().value("problem", "")) << v.back().dump();
        v.pop_back();
    }
    return v;
}
// A frame with the right wrist at (x, 0, 0) and everything else far away.
std::string frame(double t, double wrist_x, const std::string& extra = "") {
    json kp = json::object();
    for (const char* n : {"nose", "neck", "r_shoulder", "r_elbow", "l_shoulder", "l_elbow", "l_wrist", "r_hip",
                          "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye", "r_ear", "l_ear"})
        kp[n] = {2.0, 2.0, 2.0, 0.9};
    kp["r_elbow"] = {wrist_x + 0.3, 0.0, 0.0, 0.9};
    kp["r_wrist"] = {wrist_x, 0.0, 0.0, 0.9};
    json f = {{"t", t},
              {"persons", json::array({{{"keypoints", kp}}})},
              {"robot", {{"keypoints", {{"end_effector", {0.0, 0.0, 0.0}}, {"wrist", {-1.0, -1.0, -1.0}},
                                        {"elbow", {-1.0, -1.2, -1.0}}}}}}};
    std::string s = f.dump();
    if (!extra.empty()) s = s.substr(0, s.size() - 1) + "," + extra + "}";
    return s;
}
}  // namespace

TEST(Cli, MatrixJsonReproducesTablesIIToIV) {
    struct Row { char s; double sd_nose, sd_wrist, sr_nose, sr_wrist; };
    for (const Row r : {Row{'a', 0.21, 0.26, 0.36, 0.41}, Row{'b', 0.36, 0.26, 0.51, 0.41},
                        Row{'c', 0.46, 0.36, 0.61, 0.51}}) {
        const Result res = run({"matrix", scenario(r.s), "--format", "json"});
        ASSERT_EQ(0, res.rc) << res.err;
        const json j = json::parse(res.out);
        EXPECT_EQ(64u, j["config_hash"].get<std::string>().size());
        const auto& h = j["human"];
        const auto& rb = j["robot"];
        const size_t nose = size_t(std::find(h.begin(), h.end(), "nose") - h.begin());
        const size_t wrist = size_t(std::find(h.begin(), h.end(), "r_wrist") - h.begin());
        const size_t ee = size_t(std::find(rb.begin(), rb.end(), "end_effector") - rb.begin());
        EXPECT_NEAR(r.sd_nose, j["S_d"][nose][ee].get<double>(), 1e-12);
        EXPECT_NEAR(r.sd_wrist, j["S_d"][wrist][ee].get<double>(), 1e-12);
        EXPECT_NEAR(r.sr_nose, j["S_d_red"][nose][ee].get<double>(), 1e-12);
        EXPECT_NEAR(r.sr_wrist, j["S_d_red"][wrist][ee].get<double>(), 1e-12);
        EXPECT_NE(std::string::npos, res.err.find("sha256:" + j["config_hash"].get<std::string>()));
    }
}

TEST(Cli, MatrixOtherFormats) {
    Result t = run({"matrix", scenario('a')});
    ASSERT_EQ(0, t.rc);
    EXPECT_NE(std::string::npos, t.out.find("S_d_red (m)"));
    EXPECT_NE(std::string::npos, t.out.find("r_wrist             0.410"));
    Result m = run({"matrix", scenario('b'), "--format=markdown"});
    ASSERT_EQ(0, m.rc);
    EXPECT_NE(std::string::npos, m.out.find("| nose | 0.360 |"));
    Result c = run({"matrix", scenario('c'), "--format", "csv"});
    ASSERT_EQ(0, c.rc);
    EXPECT_NE(std::string::npos, c.out.find("# config_hash="));
    EXPECT_NE(std::string::npos, c.out.find("S_d,nose,0.46"));
    Result bad = run({"matrix", scenario('a'), "--format", "xml"});
    EXPECT_EQ(2, bad.rc);
    EXPECT_NE(std::string::npos, bad.err.find("--format: 'xml'"));
}

// Names are text of any length (REQ-INP-006) and may hold the formats' own
// separators: each format quotes them, and the text table never cuts a name
// (it cut at 63 bytes, inside a UTF-8 character here, before 2026-12-25).
TEST(Cli, MatrixFormatsQuoteNamesWhole) {
    // é at bytes 61-62: the old 64-byte buffer of " %12s" kept its first byte only.
    const std::string longname = std::string(61, 'x') + "\xc3\xa9" + "end";
    nlohmann::json cell = {{"format", "ssm-cell/1"},
                           {"human", {{"keypoints", {"a,b", "say \"hi\"", "p|q"}}, {"offsets", nlohmann::json::object()}}},
                           {"robot", {{"keypoints", {{{"name", longname}, {"r_compen", 0.06}}, {{"name", "w,x"}}}}}},
                           {"separation", {{"s_p", 0.05}, {"s_p_red", 0.2}}}};
    const fs::path f = fs::temp_directory_path() / "ssm_cli_names.json";
    std::ofstream(f) << cell.dump();
    const Result c = run({"matrix", f.string(), "--format", "csv"});
    ASSERT_EQ(0, c.rc) << c.err;
    EXPECT_NE(std::string::npos, c.out.find("matrix,human," + longname + ",\"w,x\"\n")) << c.out;
    EXPECT_NE(std::string::npos, c.out.find("\nS_g,\"a,b\",")) << c.out;
    EXPECT_NE(std::string::npos, c.out.find("\nS_g,\"say \"\"hi\"\"\",")) << c.out;
    const Result m = run({"matrix", f.string(), "--format", "markdown"});
    ASSERT_EQ(0, m.rc) << m.err;
    EXPECT_NE(std::string::npos, m.out.find("\n| p\\|q | ")) << m.out;
    const Result t = run({"matrix", f.string()});
    ASSERT_EQ(0, t.rc) << t.err;
    EXPECT_NE(std::string::npos, t.out.find(" " + longname + "          w,x\n")) << t.out;
    fs::remove(f);
}

// Verifies: REQ-KER-074
TEST(Cli, HelpOnEveryCommandAndUsageErrors) {
    for (const char* c : {"matrix", "monitor", "iso", "calibrate", "lift", "verify", "simulate", "replay", "compensate", "capture", "evidence"}) {
        const Result r = run({c, "--help"});
        EXPECT_EQ(0, r.rc) << c;
        EXPECT_EQ(0u, r.out.rfind(std::string("usage: ssm ") + c, 0)) << r.out;
    }
    EXPECT_EQ(0, run({"--help"}).rc);
    const Result version = run({"version"});
    EXPECT_EQ(0, version.rc);
    // REQ-KER-074: the version line names the kernel's ISA.
    EXPECT_NE(std::string::npos, version.out.find(std::string(", ") + ssm_kernel_isa() + ")")) << version.out;
    EXPECT_EQ(2, run({"frobnicate"}).rc);
    EXPECT_EQ(2, run({"matrix"}).rc);
    EXPECT_EQ(2, run({"matrix", scenario('a'), "--bogus"}).rc);
    // Errors that name the bad option and value.
    const Result script = run({"simulate", "--script", "cartwheel", "--out", "/tmp/x"});
    EXPECT_EQ(2, script.rc);
    EXPECT_NE(std::string::npos, script.err.find("--script: unknown script 'cartwheel' (wrist, head, workbench, random:SEED)")) << script.err;
    for (const char* seed : {"random:-1", "random: 5", "random:+5", "random:99999999999999999999", "random:"}) {
        const Result r = run({"simulate", "--script", seed, "--out", "/tmp/x"});
        EXPECT_EQ(2, r.rc) << seed;
        EXPECT_NE(std::string::npos, r.err.find("script '" + std::string(seed) + "': SEED must be a number")) << r.err;
    }
    const Result fps = run({"simulate", "--script", "wrist", "--out", "/tmp/x", "--fps", "0"});
    EXPECT_NE(std::string::npos, fps.err.find("--fps: ")) << fps.err;
    const Result errs = run({"simulate", "--script", "wrist", "--out", "/tmp/x", "--errors", "swap=0.1,ghost=3"});
    EXPECT_EQ(2, errs.rc);
    EXPECT_NE(std::string::npos, errs.err.find("--errors: ghost='3': must be a probability per frame in [0, 1]")) << errs.err;
    const Result cam = run({"simulate", "--script", "wrist", "--out", "/tmp/x", "--camera", "sr300", "--width", "320"});
    EXPECT_EQ(2, cam.rc);
    EXPECT_NE(std::string::npos, cam.err.find("--camera: the sr300 camera is 640 x 480 (its calibration), not 320 x 480"))
        << cam.err;
    const Result noconf = run({"replay", "/tmp/nosession", "--out", "/tmp/x"});
    EXPECT_EQ(2, noconf.rc);
    EXPECT_NE(std::string::npos, noconf.err.find("--config CONFIG is required")) << noconf.err;
    const Result nosession = run({"replay", "/nonexistent/session", "--config", scenario('a'), "--out", "/tmp/x"});
    EXPECT_EQ(2, nosession.rc);
    EXPECT_NE(std::string::npos, nosession.err.find("/nonexistent/session/session.json: /: (file): cannot open file")) << nosession.err;
    const Result pairs = run({"replay", "/nonexistent/session", "--config", scenario('a'), "--out", "/tmp/x", "--pairs", "nose"});
    EXPECT_NE(std::string::npos, pairs.err.find("--pairs: 'nose' is not HUMAN:ROBOT")) << pairs.err;
    const Result both = run({"compensate", "--human", "--robot", "nao_left_arm"});
    EXPECT_NE(std::string::npos, both.err.find("give exactly one of --human, --robot NAME and --cell CONFIG")) << both.err;
    const Result notUrdf = run({"compensate", "--cell", scenario('a')});
    EXPECT_EQ(2, notUrdf.rc);
    EXPECT_NE(std::string::npos, notUrdf.err.find("robot is not a URDF (robot.urdf)")) << notUrdf.err;
    const Result dens = run({"compensate", "--human", "--density", "ultra"});
    EXPECT_NE(std::string::npos, dens.err.find("--density: unknown density 'ultra'")) << dens.err;
    const Result missing = run({"matrix", "/nonexistent/cell.json"});
    EXPECT_EQ(1, missing.rc);
    EXPECT_NE(std::string::npos, missing.err.find("/nonexistent/cell.json: /: (file): cannot open file"));
}

// Every command's --help lists exactly the options its parser accepts: the
// options named anywhere in the help text (description included) are the
// parser's table, each is accepted, and an option outside it is refused. The
// top-level usage names only options of the command on its line.
// Verifies: REQ-CLI-007
std::set<std::string> options_named(const std::string& full) {
    // Another program's command line quoted in a help text (OpenPose) is not ours.
    const std::string text = std::regex_replace(full, std::regex("\\n +openpose [^\\n]*"), "\n");
    std::set<std::string> out;
    const std::regex re("(^|[^A-Za-z0-9-])--([a-z][a-z0-9-]*)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
        out.insert((*it)[2]);
    return out;
}
TEST(Cli, HelpListsExactlyTheOptionsTheParserAccepts) {
    std::set<std::string> seen;
    for (const ssm::cli::CommandSpec* spec : ssm::cli::command_specs()) {
        seen.insert(spec->name);
        const Result r = run({spec->name, "--help"});
        ASSERT_EQ(0, r.rc) << spec->name;
        EXPECT_EQ(ssm::cli::help_text(*spec), r.out) << spec->name << ": --help is not generated from its table";
        std::set<std::string> table = {"help"};
        for (const auto& o : spec->options) table.insert(o.name);
        EXPECT_EQ(table, options_named(r.out)) << spec->name;
        for (const auto& o : spec->options) {
            std::vector<std::string> args = {"ssm", spec->name, "--" + o.name};
            if (!o.metavar.empty()) args.push_back("1");
            std::vector<char*> argv;
            for (auto& x : args) argv.push_back(x.data());
            EXPECT_NO_THROW(ssm::cli::parse_args(int(argv.size()), argv.data(), 2, *spec)) << spec->name << " --" << o.name;
        }
        std::string bogus = "--not-an-option";
        std::vector<char*> argv = {bogus.data(), bogus.data(), bogus.data()};
        EXPECT_THROW(ssm::cli::parse_args(3, argv.data(), 2, *spec), ssm::cli::UsageError) << spec->name;
    }
    // Every command of the top-level usage has a table, and its line names only its options.
    const std::string usage = run({"--help"}).out;
    std::istringstream in(usage);
    std::string line;
    size_t commands = 0;
    while (std::getline(in, line)) {
        std::smatch m;
        if (!std::regex_match(line, m, std::regex("^  ([a-z]+) (.*)$"))) continue;
        const std::string name = m[1];
        if (name == "version") continue;
        ++commands;
        const auto specs = ssm::cli::command_specs();
        const auto it = std::find_if(specs.begin(), specs.end(), [&](const auto* s) { return s->name == name; });
        ASSERT_NE(specs.end(), it) << "top-level usage names '" << name << "', which has no option table";
        std::set<std::string> table;
        for (const auto& o : (*it)->options) table.insert(o.name);
        for (const auto& o : options_named(m[2])) EXPECT_TRUE(table.count(o)) << name << ": --" << o << " in the top-level usage";
    }
    EXPECT_EQ(seen.size(), commands);
}

// The parser is strict the same way for every command (REQ-CLI-010).
// Verifies: REQ-CLI-010, REQ-INP-006
TEST(Cli, EveryCommandRefusesRepeatedOptionsShortOptionsAndAStrayDash) {
    auto parse = [](const ssm::cli::CommandSpec& spec, std::vector<std::string> args) {
        args.insert(args.begin(), {"ssm", spec.name});
        std::vector<char*> argv;
        for (auto& x : args) argv.push_back(x.data());
        try {
            (void)ssm::cli::parse_args(int(argv.size()), argv.data(), 2, spec);
            return std::string("(accepted)");
        } catch (const ssm::cli::UsageError& e) {
            return std::string(e.what());
        }
    };
    for (const ssm::cli::CommandSpec* spec : ssm::cli::command_specs()) {
        SCOPED_TRACE(spec->name);
        for (const auto& o : spec->options) {
            const std::vector<std::string> once = o.metavar.empty() ? std::vector<std::string>{"--" + o.name}
                                                                    : std::vector<std::string>{"--" + o.name, "1"};
            std::vector<std::string> twice = once;
            twice.insert(twice.end(), once.begin(), once.end());
            EXPECT_EQ("option --" + o.name + " given twice", parse(*spec, twice));
            if (o.metavar.empty()) continue;
            EXPECT_EQ(o.dash ? std::string("(accepted)") : "option --" + o.name + ": '-' (standard input or output) is not accepted here",
                      parse(*spec, {"--" + o.name, "-"}));
            EXPECT_EQ(o.dash ? std::string("(accepted)") : "option --" + o.name + ": '-' (standard input or output) is not accepted here",
                      parse(*spec, {"--" + o.name + "=-"}));
        }
        EXPECT_EQ("unknown option -x (options are --name; see --help)", parse(*spec, {"-x"}));
        // Every argument must be text, and is quoted as one line of UTF-8 when it is not
        // (spec/inputs.md rule 7): a path, an option, an option's value, after "--" too.
        EXPECT_EQ("argument 1 '-x\\x0ay\\xff' is not text (UTF-8 without control characters)", parse(*spec, {"-x\ny\xff"}));
        EXPECT_EQ("argument 2 '--x\\x0ay' is not text (UTF-8 without control characters)", parse(*spec, {"a", "--x\ny"}));
        EXPECT_EQ("argument 1 'cell\\xff.json' is not text (UTF-8 without control characters)",
                  parse(*spec, {"cell\xff.json"}));
        EXPECT_EQ("argument 3 'a\\x09b' is not text (UTF-8 without control characters)", parse(*spec, {"--", "x", "a\tb"}));
        if (!spec->options.empty() && !spec->options[0].metavar.empty()) {
            const std::string o = "--" + spec->options[0].name;
            EXPECT_EQ("argument 2 'x\\x7f' is not text (UTF-8 without control characters)", parse(*spec, {o, "x\x7f"}));
            EXPECT_EQ("argument 1 '" + o + "=\\xc3' is not text (UTF-8 without control characters)",
                      parse(*spec, {o + "=\xc3"}));
        }
        EXPECT_EQ("(accepted)", parse(*spec, {"--", "z\xc3\xa9.json"}));  // UTF-8 is text
        // After "--" everything is an argument, even what looks like an option.
        EXPECT_EQ("(accepted)", parse(*spec, {"--", "--not-an-option", "-x"}));
        const std::string dash = parse(*spec, {"a", "-"});
        EXPECT_EQ(spec->dash_positional == 1 ? std::string("(accepted)")
                                             : "'-' (standard input) is not accepted as argument 2 (see --help)",
                  dash);
    }
    const Result cmd = run({"no\nsuch"});
    EXPECT_EQ(2, cmd.rc);
    EXPECT_EQ(0u, cmd.err.rfind("ssm: unknown command 'no\\x0asuch'\n", 0)) << cmd.err;
    // "--" really ends the options: a CONFIG named like an option is a file to read.
    const Result named = run({"matrix", "--", "--help"});
    EXPECT_EQ(1, named.rc);
    EXPECT_NE(std::string::npos, named.err.find("--help: /: (file): cannot open file")) << named.err;
    // "-" where it means standard output writes there and never a file named "-".
    const auto cwd = fs::current_path();
    const fs::path tmp = fs::temp_directory_path() / "ssm_cli_dash";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    fs::current_path(tmp);
    const Result frag = run({"compensate", "--robot", "nao_left_arm", "--poses", "3", "--density", "coarse", "--out", "-"});
    const Result bad = run({"calibrate", (kRoot / "tests/robustness/pairs.json").string(), "--out", "-"});
    fs::current_path(cwd);
    EXPECT_EQ(0, frag.rc) << frag.err;
    EXPECT_NE(std::string::npos, frag.out.find("\"r_compen\"")) << frag.out;
    EXPECT_EQ(2, bad.rc);
    EXPECT_FALSE(fs::exists(tmp / "-"));
    fs::remove_all(tmp);
    // monitor's FRAMES "-" is standard input.
    const Result mon = run({"monitor", scenario('a'), "-"}, "{\"t\": 0}\n");
    EXPECT_EQ(0, mon.rc) << mon.err;
    EXPECT_EQ(2u, std::count(mon.out.begin(), mon.out.end(), '\n'));  // the frame's STOP and the end of input
}

// `ssm compensate --cell`: the URDF robot's coefficients as a drop-in
// robot.urdf.keypoints list (names, links, offsets, r_s, r_compen).
// Verifies: REQ-CMP-004
TEST(Cli, CompensateCellWritesAUrdfKeypointFragment) {
    const std::string cell = (kRoot / "examples/urdf/ur5_cell.json").string();
    const Result r = run({"compensate", "--cell", cell, "--poses", "5", "--density", "coarse"});
    ASSERT_EQ(0, r.rc) << r.err;
    const json f = json::parse(r.out);
    const json& kps = f["robot"]["urdf"]["keypoints"];
    ASSERT_EQ(8u, kps.size());
    EXPECT_EQ("shoulder", kps[0]["name"]);
    EXPECT_EQ("shoulder_link", kps[0]["link"]);
    for (const json& k : kps) EXPECT_GT(k["r_compen"].get<double>(), f["compensation"]["delta_m"].get<double>());
    EXPECT_EQ(std::vector<std::string>{"base_link"}, f["compensation"]["static_links"].get<std::vector<std::string>>());
    EXPECT_EQ(7u, f["compensation"]["links"].size());
    EXPECT_NE(std::string::npos, r.err.find("fixed to the base, not assigned (static)")) << r.err;
}

TEST(Cli, ExpectHashIsAConfigurationLock) {
    const Result m = run({"matrix", scenario('a'), "--format", "json"});
    const std::string hash = json::parse(m.out)["config_hash"];
    EXPECT_EQ(0, run({"matrix", scenario('a'), "--expect-hash", hash}).rc);
    EXPECT_EQ(0, run({"iso", scenario('a'), "--expect-hash", "sha256:" + hash}).rc);
    const Result locked = run({"monitor", scenario('b'), "--expect-hash", hash}, frame(1.0, 1.0));
    EXPECT_EQ(2, locked.rc);
    EXPECT_NE(std::string::npos, locked.err.find("configuration lock"));
    EXPECT_TRUE(locked.out.empty());  // nothing ran
}

TEST(Cli, IsoReportsEveryTerm) {
    const fs::path tmp = fs::temp_directory_path() / "ssm_test_iso.json";
    std::ofstream(tmp) << R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_r":0.25,"T_r":0.05,"sensing_latency":0.05,"deceleration":2.5,"Z_d":0.02}}})";
    const Result r = run({"iso", tmp.string(), "--format", "json"});
    ASSERT_EQ(0, r.rc) << r.err;
    const json j = json::parse(r.out);
    EXPECT_NEAR(0.335625, j["s_p"].get<double>(), 1e-12);
    EXPECT_NEAR(0.635625, j["s_p_red"].get<double>(), 1e-12);
    for (const char* k : {"S_h", "S_r", "S_s", "C", "Z_d", "Z_r", "S_p", "v_h", "T_r", "T_s"}) {
        EXPECT_TRUE(j["full_speed"].contains(k)) << k;
        EXPECT_TRUE(j["reduced_speed"].contains(k)) << k;
    }
    const Result text = run({"iso", tmp.string()});
    EXPECT_NE(std::string::npos, text.out.find("S_h = v_h (T_r + T_s)"));
    EXPECT_NE(std::string::npos, text.out.find("Kernel thresholds: S_p = 0.3356 m"));
    const Result given = run({"iso", scenario('a')});
    EXPECT_NE(std::string::npos, given.out.find("given directly"));
    fs::remove(tmp);
}

TEST(Cli, MonitorScenarioAApproachStopAndResume) {
    std::string in;
    const double xs[] = {1.0, 0.5, 0.40, 0.30, 0.25, 0.20, 0.30, 0.45, 1.0};
    for (size_t k = 0; k < 9; ++k) in += frame(1.0 + 0.1 * double(k), xs[k]) + "\n";
    const Result r = run({"monitor", scenario('a')}, in);
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    ASSERT_EQ(9u, d.size());
    const char* want[] = {"NORMAL", "NORMAL", "REDUCED", "REDUCED", "STOP", "STOP", "REDUCED", "NORMAL", "NORMAL"};
    for (size_t k = 0; k < 9; ++k) {
        EXPECT_EQ(want[k], d[k]["mode"].get<std::string>()) << "frame " << k;
        EXPECT_EQ(d[k]["config_hash"], d[0]["config_hash"]);
    }
    EXPECT_EQ("r_wrist", d[4]["pair"]["human"]);
    EXPECT_EQ("end_effector", d[4]["pair"]["robot"]);
    EXPECT_NEAR(0.26, d[4]["threshold"].get<double>(), 1e-12);
    EXPECT_EQ(0.0, d[4]["speed"].get<double>());
    EXPECT_EQ(0.5, d[2]["speed"].get<double>());
}

TEST(Cli, MonitorRecordedFrameFileWithMalformedLines) {
    // tests/data/frames/malformed.jsonl: good frames mixed with broken lines.
    const Result r = run({"monitor", scenario('a'), (kRoot / "tests/data/frames/malformed.jsonl").string()});
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    std::ifstream expect(kRoot / "tests/data/frames/malformed.expect");
    std::string want_line;
    size_t k = 0;
    while (std::getline(expect, want_line)) {
        if (want_line.empty() || want_line[0] == '#') continue;
        std::istringstream w(want_line);
        std::string mode, fault;
        w >> mode >> fault;
        ASSERT_LT(k, d.size());
        EXPECT_EQ(mode, d[k]["mode"].get<std::string>()) << "decision " << k << ": " << d[k].dump();
        const auto& f = d[k]["faults"];
        if (fault == "-") EXPECT_TRUE(f.empty()) << "decision " << k << ": " << d[k].dump();
        else EXPECT_NE(f.end(), std::find(f.begin(), f.end(), fault)) << "decision " << k << ": " << d[k].dump();
        ++k;
    }
    EXPECT_EQ(k, d.size());
    EXPECT_GE(k, 10u);
    EXPECT_NE(std::string::npos, r.err.find("number out of range"));
    EXPECT_NE(std::string::npos, r.err.find("unknown human keypoint"));
}

TEST(Cli, MonitorStaleAndBackwardsTimestamps) {
    std::string in = frame(1.0, 1.0) + "\n" +
                     frame(1.1, 1.0, "\"now\":1.7") + "\n" +   // 0.6 s old > 0.5 s
                     frame(1.8, 1.0) + "\n" +
                     frame(1.5, 1.0) + "\n" +                   // backwards
                     frame(1.9, 1.0) + "\n";
    const Result r = run({"monitor", scenario('a')}, in);
    ASSERT_EQ(0, r.rc);
    const auto d = lines(r.out);
    ASSERT_EQ(5u, d.size());
    EXPECT_EQ("NORMAL", d[0]["mode"]);
    EXPECT_EQ("STOP", d[1]["mode"]);
    EXPECT_EQ("STALE_HUMAN", d[1]["faults"][0]);
    EXPECT_EQ("NORMAL", d[2]["mode"]);  // automatic restart, hold 0
    EXPECT_EQ("STOP", d[3]["mode"]);
    EXPECT_EQ("TIME", d[3]["faults"][0]);
    EXPECT_EQ("NORMAL", d[4]["mode"]);
}

// Regression (found by fuzz_frames): a parse error quoting a cut UTF-8
// sequence must still give a decision line, not an exception.
TEST(Cli, MalformedLineWithCutUtf8StillGivesADecision) {
    const std::string bad = std::string("{\"t\": 1.0, \"persons\": [\xe2\x82");
    const Result r = run({"monitor", scenario('a')}, bad + "\n" + frame(1.1, 1.0) + "\n");
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    ASSERT_EQ(2u, d.size());
    EXPECT_EQ("STOP", d[0]["mode"]);
    EXPECT_EQ("FRAME", d[0]["faults"].back());
    EXPECT_EQ("NORMAL", d[1]["mode"]);
}

// Verifies: REQ-CLI-005, REQ-CFG-020
TEST(Cli, MonitorJointFramesUseTheKernelForwardKinematics) {
    auto jframe = [](double t, double roll, const std::string& extra_joint = "") {
        json kp = json::object();
        for (const char* n : {"nose", "neck", "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist",
                              "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye", "r_ear", "l_ear"})
            kp[n] = {2.0, 2.0, 2.0, 0.9};
        // The end effector at all-zero angles but elbow roll -0.0349 is near (0.2187, 0.113, 0.0877);
        // put the right wrist 0.2 m in front of it.
        kp["r_wrist"] = {0.42, 0.113, 0.088, 0.9};
        json joints = {{"LShoulderPitch", 0.0}, {"LShoulderRoll", roll}, {"LElbowYaw", 0.0},
                       {"LElbowRoll", -0.0349}, {"LWristYaw", 0.0}};
        if (!extra_joint.empty()) joints[extra_joint] = 0.0;
        return json({{"t", t}, {"persons", json::array({{{"keypoints", kp}}})},
                     {"robot", {{"joints", joints}}}}).dump();
    };
    std::string in = jframe(1.0, 0.0) + "\n" +            // wrist 0.20 m from the end effector: STOP
                     jframe(1.1, 1.3) + "\n" +            // arm swung left (roll 1.3 rad): clear
                     jframe(1.2, 2.0) + "\n" +            // roll outside [-0.3142, 1.3265]: JOINT fault
                     jframe(1.3, 0.0, "RShoulderPitch") + "\n";  // unknown joint of the chain
    const Result r = run({"monitor", scenario('a')}, in);
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    ASSERT_EQ(4u, d.size());
    EXPECT_EQ("STOP", d[0]["mode"]);
    EXPECT_EQ("end_effector", d[0]["pair"]["robot"]);
    EXPECT_NEAR(0.2013, d[0]["distance"].get<double>(), 1e-3);
    EXPECT_EQ("NORMAL", d[1]["mode"]);
    EXPECT_EQ("STOP", d[2]["mode"]);
    EXPECT_EQ("JOINT", d[2]["faults"][0]);
    EXPECT_EQ("STOP", d[3]["mode"]);
    EXPECT_EQ("FRAME", d[3]["faults"].back());
    EXPECT_NE(std::string::npos, d[3]["problem"].get<std::string>().find("unknown joint"));
}

// Robot keypoint velocities in frames reach the kernel (a directed cell runs
// faster while the tool moves away, as without velocities while it moves at
// the person); bad velocities are bad frames or range faults.
// Verifies: REQ-CFG-018, REQ-CFG-017, REQ-KER-073
TEST(Cli, MonitorFrameVelocitiesReachTheDirectedCell) {
    const fs::path cell = fs::temp_directory_path() / "ssm_test_directed.json";
    std::ofstream(cell) << R"({"format":"ssm-cell/1","human":{"keypoints":"COCO18"},
      "robot":{"keypoints":[{"name":"tool","r_compen":0.05}]},
      "separation":{"iso15066":{"v_h":1.6,"v_r":1.0,"T_r":0.3,"deceleration":2.0},
                    "speed_policy":"iso15066","speed_levels":11,"directed_speed":true},
      "resume":{"hysteresis":0.0,"hold":0.0,"restart":"automatic"}})";
    auto frame = [](double t, const json& velocities) {
        json kp = json::object();
        int i = 0;
        for (const char* n : {"nose", "neck", "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist",
                              "r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle", "r_eye", "l_eye", "r_ear", "l_ear"})
            kp[n] = {1.5, 0.0, 0.01 * i++, 0.9};
        json robot = {{"keypoints", {{"tool", {0.0, 0.0, 0.0}}}}};
        if (!velocities.is_null()) robot["velocities"] = velocities;
        return json({{"t", t}, {"persons", json::array({{{"keypoints", kp}}})}, {"robot", robot}}).dump() + "\n";
    };
    const std::string in = frame(1.0, nullptr) + frame(1.1, {{"tool", {-0.99, 0.0, 0.0}}}) +
                           frame(1.2, {{"tool", {0.99, 0.0, 0.0}}}) + frame(1.3, {{"tool", {1.0, 0.0, 0.0}}}) +
                           frame(1.4, {{"tool", 1}}) + frame(1.5, {{"elbow", {0.0, 0.0, 0.0}}}) +
                           frame(1.6, json::object());
    const Result r = run({"monitor", cell.string()}, in);
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    ASSERT_EQ(7u, d.size());
    const double none = d[0]["speed"].get<double>();
    EXPECT_GT(none, 0.0);
    EXPECT_GT(d[1]["speed"].get<double>(), none);  // moving away
    EXPECT_EQ(none, d[2]["speed"].get<double>());  // moving at the person: the undirected table
    EXPECT_EQ("RANGE", d[3]["faults"][0]);         // |v| = v_r is not provably below it
    for (size_t k : {4u, 5u, 6u}) {
        EXPECT_EQ("STOP", d[k]["mode"]) << k;
        EXPECT_EQ("FRAME", d[k]["faults"].back()) << k;
    }
    EXPECT_NE(std::string::npos, d[4]["problem"].get<std::string>().find("/robot/velocities/tool"));
    EXPECT_NE(std::string::npos, d[5]["problem"].get<std::string>().find("unknown robot keypoint"));
    EXPECT_NE(std::string::npos, d[6]["problem"].get<std::string>().find("missing"));
    fs::remove(cell);
}

// Verifies: REQ-PER-004
TEST(Cli, CalibrateFromPairs) {
    const fs::path dir = fs::temp_directory_path();
    std::ofstream(dir / "ssm_pairs.csv") << "cx,cy,cz,rx,ry,rz\n"
                                            "0,0,1, 1,0,0\n"
                                            "1,0,1, 1,1,0\n"
                                            "0,1,1, 0,0,0\n"
                                            "1,1,2, 0,1,1\n";  // robot = Rz(90 deg) camera + (1,0,-1)
    const Result r = run({"calibrate", (dir / "ssm_pairs.csv").string(), "--out", (dir / "ssm_cal.json").string()});
    ASSERT_EQ(0, r.rc) << r.err;
    EXPECT_NE(std::string::npos, r.out.find("t = 1.000000 0.000000 -1.000000 m"));
    EXPECT_NE(std::string::npos, r.out.find("max residual 0.000000 m"));
    const json cal = json::parse(std::ifstream(dir / "ssm_cal.json"));
    EXPECT_NEAR(-1.0, cal["rotation"][1].get<double>(), 1e-12);
    std::ofstream(dir / "ssm_pairs2.json") << R"([{"camera":[0,0,1],"robot":[0,0,0]},{"camera":[1,0,1],"robot":[1,0,0]}])";
    const Result few = run({"calibrate", (dir / "ssm_pairs2.json").string()});
    EXPECT_EQ(1, few.rc);
    EXPECT_NE(std::string::npos, few.err.find("at least 3 non-collinear pairs"));
}

#include "../support/make_session.hpp"

// Verifies: REQ-PER-005, REQ-PER-010, REQ-PER-013, REQ-CLI-005
TEST(Cli, LiftThenMonitorEndToEnd) {
    const auto syn = ssm_test::make_session((fs::temp_directory_path() / "ssm_session_cli").string(),
                                            (kRoot / "tests/data/joints/nao_left_arm.csv").string());
    const std::string frames = syn.dir + "/frames.jsonl";
    const Result lift = run({"lift", syn.dir, "--out", frames});
    ASSERT_EQ(0, lift.rc) << lift.err;
    EXPECT_NE(std::string::npos, lift.err.find("keypoints: 16 lifted, 1 not detected, 0 outside the image, 1 without trustworthy depth, "
                                               "0 not deprojectable, 0 dropped by the skeleton check, 0 on the robot"))
        << lift.err;
    std::ifstream in(frames);
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    const json f = json::parse(line);
    EXPECT_NEAR(syn.truth[0].x(), f["persons"][0]["keypoints"]["nose"][0].get<double>(), 1e-9);
    EXPECT_FALSE(f["persons"][0]["keypoints"].contains("r_wrist"));
    EXPECT_DOUBLE_EQ(0.02, f["robot"]["t"].get<double>());  // latest joint sample at or before t = 0.03
    const Result mon = run({"monitor", scenario('a'), frames});
    ASSERT_EQ(0, mon.rc) << mon.err;
    const auto d = lines(mon.out);
    ASSERT_EQ(1u, d.size());
    EXPECT_TRUE(d[0]["faults"].empty()) << d[0].dump();
    EXPECT_NE(d[0]["flags"].end(), std::find(d[0]["flags"].begin(), d[0]["flags"].end(), "MISSING_BOUNDED"));
    // --robot-mask masks the arm at the logged joint values (REQ-PER-013): this
    // session's points are away from it, so the same frame line; without a joint
    // log the robot's pose is not known, which is refused.
    const Result masked = run({"lift", syn.dir, "--robot-mask"});
    ASSERT_EQ(0, masked.rc) << masked.err;
    EXPECT_EQ(line, masked.out.substr(0, masked.out.find('\n')));
    const auto nolog = ssm_test::make_session((fs::temp_directory_path() / "ssm_session_cli_nolog").string());
    const Result refused = run({"lift", nolog.dir, "--robot-mask"});
    EXPECT_EQ(2, refused.rc);
    EXPECT_NE(std::string::npos, refused.err.find("--robot-mask: " + nolog.dir + " has no joint log")) << refused.err;
    // A detection outside the image is named and counted, not dropped silently (REQ-PER-010).
    const std::string kpf = syn.dir + "/keypoints/000000_keypoints.json";
    json op = json::parse(std::ifstream(kpf));
    op["people"][0]["pose_keypoints_2d"][0] = 5000.0;  // the nose, far right of the image
    std::ofstream(kpf) << op.dump();
    const Result out = run({"lift", syn.dir});
    ASSERT_EQ(0, out.rc) << out.err;
    EXPECT_NE(std::string::npos, out.err.find(kpf + ": person 0: nose at (5000.0, ")) << out.err;
    EXPECT_NE(std::string::npos, out.err.find(") is outside the ")) << out.err;
    EXPECT_NE(std::string::npos, out.err.find("keypoints: 15 lifted, 1 not detected, 1 outside the image")) << out.err;
    EXPECT_FALSE(json::parse(out.out.substr(0, out.out.find('\n')))["persons"][0]["keypoints"].contains("nose"));
    fs::remove_all(syn.dir);
}

// Verifies: REQ-CFG-021, REQ-CLI-005
TEST(Cli, UrdfArmCellMonitorsJointFrames) {
    const std::string cell = (kRoot / "examples/urdf/panda_cell.json").string();
    const auto cc = ssm::config::load_cell_config(cell);
    ASSERT_TRUE(cc.urdf != nullptr);
    EXPECT_EQ(7u, cc.robot.size());
    EXPECT_EQ(1u, cc.urdf->mimics.size());  // panda_finger_joint2 follows panda_finger_joint1
    auto jframe = [&](double t, const std::string& extra) {
        json joints = json::object();
        for (const auto& n : cc.urdf->input_joints) joints[n] = 0.0;
        joints["panda_joint4"] = -1.5;  // within [-3.0718, -0.0698]
        joints["panda_finger_joint1"] = 0.02;
        if (!extra.empty()) joints[extra] = 0.0;
        json kp = {{"nose", {2.0, 0.0, 1.2, 0.9}}, {"neck", {2.0, 0.0, 1.1, 0.9}}};
        return json({{"t", t}, {"persons", json::array({{{"keypoints", kp}}})}, {"robot", {{"joints", joints}}}}).dump();
    };
    const Result r = run({"monitor", cell}, jframe(1.0, "") + "\n" + jframe(1.1, "panda_finger_joint2") + "\n");
    ASSERT_EQ(0, r.rc) << r.err;
    const auto d = lines(r.out);
    ASSERT_EQ(2u, d.size());
    EXPECT_TRUE(d[0]["faults"].empty()) << d[0].dump();  // manual restart starts in STOP (hold 0.5 s), no fault
    EXPECT_EQ("FRAME", d[1]["faults"].back());            // a mimic joint is not an input
    const Result bad = run({"matrix", (kRoot / "tests/data/bad_configs/46_urdf_missing_file.json").string()});
    EXPECT_EQ(1, bad.rc);
}

// Verifies: REQ-PER-008
TEST(Cli, CaptureSaysWhetherThisBuildHasTheSdk) {
    // Without the SDK, capture says how to get it and refuses (never a silent
    // no-op); with it, --help says so (test_capture verifies the capture).
    const Result help = run({"capture", "--help"});
    EXPECT_EQ(0, help.rc);
#ifdef SSM_TEST_WITH_REALSENSE
    EXPECT_NE(std::string::npos, help.out.find("This build: with librealsense")) << help.out;
    // The command line of a live capture with the SDK and no camera (this
    // machine; librealsense gives up after about 15 s): the source's error is
    // named and nothing is left.
    const std::string dest = (fs::temp_directory_path() / ("ssm_capture_none_" + std::to_string(::getpid()))).string();
    const fs::path cal = fs::temp_directory_path() / ("ssm_capture_cal_" + std::to_string(::getpid()) + ".json");
    std::ofstream(cal) << "{\"rotation\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"translation_m\": [0, 0, 0]}\n";
    const Result both = run({"capture", "--out", dest, "--calibration", cal.string(), "--frames", "1", "--seconds", "1"});
    EXPECT_EQ(2, both.rc);
    EXPECT_NE(std::string::npos, both.err.find("give at most one of --frames N and --seconds S")) << both.err;
    const Result none = run({"capture", "--out", dest, "--calibration", cal.string(), "--live"});
    EXPECT_EQ(1, none.rc) << none.err;
    EXPECT_NE(std::string::npos, none.err.find(" until SIGINT (Ctrl-C) or SIGTERM")) << none.err;
    EXPECT_NE(std::string::npos, none.err.find("librealsense: ")) << none.err;
    EXPECT_FALSE(fs::exists(dest)) << "a failed capture left its destination";
    fs::remove(cal);
#else
    EXPECT_NE(std::string::npos, help.out.find("This build: without librealsense")) << help.out;
    const std::string dest = (fs::temp_directory_path() / ("ssm_capture_refused_" + std::to_string(::getpid()))).string();
    const Result cap = run({"capture", "--out", dest, "--calibration", "/tmp/c.json", "--frames", "1"});
    EXPECT_EQ(2, cap.rc);
    EXPECT_NE(std::string::npos, cap.err.find("this build has no RealSense support: configure with -DSSM_WITH_REALSENSE=ON")) << cap.err;
    EXPECT_FALSE(fs::exists(dest)) << "a refused capture left its destination";
    EXPECT_FALSE(fs::exists(dest + ".partial")) << "a refused capture left its destination";
#endif
}

// Verifies: REQ-CLI-007, REQ-INP-005
TEST(Cli, NumericOptionsAreRangeChecked) {
    for (const char* bad : {"-1", "0", "2.5", "1e3", "", "99999999999", " 5", "+5", "5 "}) {
        const Result r = run({"verify", scenario('a'), "--cases", bad});
        EXPECT_EQ(2, r.rc) << bad;
        EXPECT_NE(std::string::npos, r.err.find("--cases: '" + std::string(bad) + "' must be a whole number in 1..10000000"))
            << r.err;
    }
    const Result seed = run({"verify", scenario('a'), "--seed", "-3"});
    EXPECT_EQ(2, seed.rc);
    EXPECT_NE(std::string::npos, seed.err.find("--seed: '-3' must be a whole number in 0..2147483647")) << seed.err;
    const Result dl = run({"monitor", scenario('a'), "--deadline", "1.5"});
    EXPECT_EQ(2, dl.rc);
    EXPECT_NE(std::string::npos, dl.err.find("--deadline: '1.5' is not a whole number of milliseconds")) << dl.err;
    // A decimal option is the whole value as json::decimal reads it: no
    // hexadecimal, no white space (strtod read "0x10" as 16 and " 20" as 20).
    for (const char* bad : {"0x10", "20ms", " 20"}) {
        const Result d = run({"monitor", scenario('a'), "--deadline", bad});
        EXPECT_EQ(2, d.rc) << bad;
        EXPECT_NE(std::string::npos, d.err.find("--deadline: '" + std::string(bad) + "' is not a whole number")) << d.err;
    }
    const fs::path out = fs::temp_directory_path() / ("ssm_sim_fps_" + std::to_string(::getpid()));
    const Result fps = run({"simulate", "--script", "wrist", "--out", out.string(), "--fps", "0x10"});
    EXPECT_EQ(2, fps.rc);
    EXPECT_NE(std::string::npos, fps.err.find("--fps: '0x10' is not a number")) << fps.err;
    EXPECT_FALSE(fs::exists(out));
}

// ssm simulate puts the Nao arm in the picture and says so in simulation.json;
// --no-robot leaves it out (REQ-SIM-010).
// Verifies: REQ-SIM-010
TEST(Cli, SimulateRendersTheArmUnlessToldNotTo) {
    const fs::path base = fs::temp_directory_path() / "ssm_cli_sim_robot";
    fs::remove_all(base);
    const std::string with = (base / "with").string(), without = (base / "without").string();
    for (const auto& [dir, flag] : {std::pair<std::string, bool>{with, false}, {without, true}}) {
        std::vector<std::string> args = {"simulate", "--script", "wrist", "--fps", "1", "--width", "160", "--height", "120",
                                         "--no-color", "--out", dir};
        if (flag) args.push_back("--no-robot");
        const Result r = run(args);
        ASSERT_EQ(0, r.rc) << r.err;
    }
    EXPECT_TRUE(json::parse(std::ifstream(with + "/simulation.json"))["robot_rendered"].get<bool>());
    EXPECT_FALSE(json::parse(std::ifstream(without + "/simulation.json"))["robot_rendered"].get<bool>());
    auto bytes = [](const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    size_t differ = 0, frames = 0;
    for (; fs::exists(with + "/depth/" + std::string(6 - std::to_string(frames).size(), '0') + std::to_string(frames) + ".png");
         ++frames) {
        const std::string name = std::string(6 - std::to_string(frames).size(), '0') + std::to_string(frames) + ".png";
        differ += bytes(with + "/depth/" + name) != bytes(without + "/depth/" + name);
    }
    EXPECT_EQ(21u, frames);
    EXPECT_GE(differ, 18u);  // the arm is seen in 20 of the 21 frames here (at t = 14 s not a pixel of it)
    // The robot reported as a person needs the robot in the picture.
    const Result rp = run({"simulate", "--script", "wrist", "--fps", "1", "--errors", "robot-person=0.5", "--no-robot",
                           "--out", (base / "rp").string()});
    EXPECT_EQ(2, rp.rc);
    EXPECT_NE(std::string::npos, rp.err.find("needs the robot in the picture (not with --no-robot)")) << rp.err;
    EXPECT_FALSE(fs::exists(base / "rp"));
    fs::remove_all(base);
}

// The industrial scenario from the command line: the UR5 cell's arm simulated
// and replayed in closed loop like the Nao, the default plot pairs on its last
// keypoint; the robot-as-person model and a cell without joints are refused, and
// so are plots that cannot be written as one file each.
// Verifies: REQ-SIM-011, REQ-SIM-004
TEST(Cli, SimulateAndReplayTheUr5Workbench) {
    const fs::path base = fs::temp_directory_path() / "ssm_cli_sim_ur5";
    fs::remove_all(base);
    const std::string cell = (kRoot / "examples/urdf/ur5_cell.json").string(), session = (base / "s").string(),
                      out = (base / "r").string();
    const Result sr = run({"simulate", "--script", "workbench", "--cell", cell, "--fps", "3", "--width", "320",
                           "--height", "240", "--no-color", "--out", session});
    ASSERT_EQ(0, sr.rc) << sr.err;
    EXPECT_NE(std::string::npos, sr.err.find("URDF arm")) << sr.err;
    const json sj = json::parse(std::ifstream(session + "/simulation.json"));
    EXPECT_NE(std::string::npos, sj["robot"].get<std::string>().find("ur5.urdf"));
    std::ifstream joints(session + "/joints.csv");
    std::string header;
    std::getline(joints, header);
    EXPECT_EQ(0u, header.find("t,shoulder_pan_joint,shoulder_lift_joint,elbow_joint,")) << header;
    const Result rr = run({"replay", session, "--config", cell, "--out", out});
    ASSERT_EQ(0, rr.rc) << rr.err << rr.out;
    EXPECT_NE(std::string::npos, rr.out.find("ground truth: PASS")) << rr.out;
    EXPECT_TRUE(fs::exists(out + "/distance_r_wrist_tool.svg"));
    EXPECT_TRUE(fs::exists(out + "/distance_nose_tool.svg"));
    const json sm = json::parse(std::ifstream(out + "/summary.json"));
    EXPECT_GT(sm["time_in_mode_s"]["STOP"].get<double>(), 3.0);
    EXPECT_GT(sm["time_in_mode_s"]["NORMAL"].get<double>(), 1.0);
    // A plot that cannot be written as one file, or twice into the same file, is
    // refused before the first frame (REQ-SIM-004), not after the whole run.
    json slash = json::parse(std::ifstream(cell));
    slash["robot"]["urdf"]["file"] = (kRoot / "tests/data/urdf/ur5.urdf").string();
    slash["robot"]["urdf"]["keypoints"].back()["name"] = "tool/tcp";
    std::ofstream(base / "slash.json") << slash.dump();
    const Result sl = run({"replay", session, "--config", (base / "slash.json").string(), "--out", (base / "sl").string()});
    EXPECT_EQ(2, sl.rc);
    EXPECT_NE(std::string::npos,
              sl.err.find("--pair r_wrist:tool/tcp: its plot's file name 'distance_r_wrist_tool/tcp.svg' cannot hold '/'"))
        << sl.err;
    EXPECT_EQ(std::string::npos, sl.err.find(" frames\n")) << sl.err;  // no progress: refused before the first frame
    EXPECT_FALSE(fs::exists(base / "sl"));
    const Result twice =
        run({"replay", session, "--config", cell, "--out", (base / "tw").string(), "--pairs", "nose:tool,r_wrist:elbow,nose:tool"});
    EXPECT_EQ(2, twice.rc);
    EXPECT_NE(std::string::npos,
              twice.err.find("--pairs: nose:tool and nose:tool would both be plotted into 'distance_nose_tool.svg'"))
        << twice.err;
    EXPECT_FALSE(fs::exists(base / "tw"));
    slash["robot"]["urdf"]["keypoints"].back()["name"] = std::string(238, 'x');  // distance_nose_ (14) + 238 + .svg: 256 bytes
    std::ofstream(base / "long.json") << slash.dump();
    const Result lg = run({"replay", session, "--config", (base / "long.json").string(), "--out", (base / "lg").string(),
                           "--pairs", "nose:" + std::string(238, 'x')});
    EXPECT_EQ(2, lg.rc);
    EXPECT_NE(std::string::npos, lg.err.find("its plot's file name is 256 bytes, longer than a file name can be (255)"))
        << lg.err;
    EXPECT_FALSE(fs::exists(base / "lg"));
    // The Nao's scenario cell does not fit this session's joint log.
    const Result nao = run({"replay", session, "--config", (kRoot / "examples/paper/scenario_a.json").string(), "--out",
                            (base / "nao").string()});
    EXPECT_NE(0, nao.rc);
    EXPECT_NE(std::string::npos, nao.err.find("no column for joint LShoulderPitch")) << nao.err;
    const Result rp = run({"simulate", "--script", "workbench", "--cell", cell, "--errors", "robot-person=0.5", "--out",
                           (base / "rp").string()});
    EXPECT_EQ(2, rp.rc);
    EXPECT_NE(std::string::npos, rp.err.find("modelled for the Nao arm only")) << rp.err;
    EXPECT_FALSE(fs::exists(base / "rp"));
    fs::remove_all(base);
}
