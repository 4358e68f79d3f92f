// `ssm compensate --human | --robot nao_left_arm | --cell CONFIG [options]`
// Implements: REQ-CMP-001, REQ-CMP-002, REQ-CMP-004
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "ssm/output/atomic.hpp"
#include "ssm/config/cell_config.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/mesh.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace ssm::cli {

const CommandSpec& compensate_spec() {
    static const CommandSpec spec{
        "compensate",
        "(--human | --robot nao_left_arm | --cell CONFIG)",
        "Compensation coefficients from geometry (the paper's Section III-D, spec/compensation.md):\n"
        "every point of the body, sampled on the surface and inside, is assigned to its\n"
        "nearest keypoint; a keypoint's coefficient is the largest distance to a point\n"
        "assigned to it, maximised over poses, plus the covering radius delta of the\n"
        "sampling (every body point lies within delta of a sample, so the coefficients\n"
        "cover the whole body at the sampled poses).\n"
        "The fragment: {\"human\": {\"offsets\": {NAME: {\"h_compen\": m}}}} or\n"
        "{\"robot\": {\"keypoints\": [{\"name\", \"r_compen\"}]}} (for --cell: {\"robot\": {\"urdf\":\n"
        "{\"keypoints\": [{\"name\", \"link\", \"offset\", \"r_s\", \"r_compen\"}]}}}), with a \"compensation\" record "
        "of\n"
        "the sampling (density, delta, poses, samples, seed, the sampled maxima).\n"
        "",
        {{"human", "",
          "the default capsule body (spec/simulation.md) in COCO-18, over\n"
          "poses of the simulator's random approaches"},
         {"robot", "NAME",
          "nao_left_arm: the arm geometry from the published link lengths,\n"
          "over joint values drawn uniformly within the limits"},
         {"cell", "CONFIG",
          "the URDF robot of a cell configuration (robot.urdf): the collision\n"
          "geometry of every moving link (boxes, cylinders, spheres, STL and OBJ\n"
          "meshes, surface and inside), the configuration's keypoints, joint\n"
          "values drawn uniformly within the URDF limits"},
         {"poses", "N", "poses (default 400 human, 4000 robot)"},
         {"density", "D", "sampling density: coarse, default or fine"},
         {"seed", "S", "seed (default 1)"},
         {"out", "FILE", "write the configuration fragment there (atomically); else stdout", true},
         {"expect-hash", "HASH", "with --cell: refuse to run unless the configuration's sha256 is HASH"}}};
    return spec;
}

namespace {
double round_up(double x) { return std::ceil(x * 1000.0 - 1e-9) / 1000.0; }  // mm, never down

// --cell: the configuration and its URDF's collision geometry, reported on `err`.
sim::RobotGeometry cell_geometry(const Args& a, const sim::Density& d, std::optional<config::CellConfig>& cc,
                                 std::ostream& err) {
    // A cell that cannot be read is a failure (exit 1), not a usage error.
    try {
        cc = load_locked(*a.get("cell"), a, err);
    } catch (const config::ConfigError& e) {
        throw std::runtime_error(std::string("--cell: ") + e.what());
    }
    if (!cc->urdf)
        throw UsageError("--cell: " + *a.get("cell") +
                         ": robot is not a URDF (robot.urdf); use --robot for built-in chains");
    err << "ssm compensate: reading the collision geometry of " << cc->urdf->file << " below " << cc->urdf->base_link
        << "\n";
    sim::RobotGeometry geo;
    try {
        geo = sim::load_robot_geometry(cc->urdf->file, cc->urdf->base_link, d);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("--cell: ") + e.what());
    }
    for (const auto& l : geo.links) {
        err << "  " << l.link << ": " << l.samples.size() << " samples, delta " << l.delta << " m";
        for (const auto& sh : l.shapes)
            err << "; " << sh;
        err << "\n";
    }
    for (const auto& l : geo.static_links)
        err << "  " << l << ": fixed to the base, not assigned (static)\n";
    for (const auto& w : geo.warnings)
        err << "  warning: " << w << "\n";
    return geo;
}

// The configuration fragment: the coefficients where the cell file takes them,
// and the record of how they were computed.
nlohmann::json fragment(const sim::Coverage& c, const std::string& dname, uint64_t seed, bool human,
                        const config::CellConfig* cc, const sim::RobotGeometry* geo) {
    const std::vector<double> coef = c.coefficient();
    nlohmann::json frag;
    nlohmann::json rec = {{"method", "nearest-keypoint assignment of surface and volume samples (paper Section III-D)"},
                          {"density", dname},
                          {"delta_m", c.delta},
                          {"poses", c.poses},
                          {"samples", c.samples},
                          {"seed", seed},
                          {"sampled_max_m", nlohmann::json::object()}};
    for (size_t k = 0; k < c.names.size(); ++k)
        rec["sampled_max_m"][c.names[k]] = c.sampled[k];
    if (cc != nullptr) {
        rec["urdf"] = cc->urdf->file;
        rec["static_links"] = geo->static_links;
        rec["warnings"] = geo->warnings;
        nlohmann::json links = nlohmann::json::array();
        for (const auto& l : geo->links)
            links.push_back(
                {{"link", l.link}, {"samples", l.samples.size()}, {"delta_m", l.delta}, {"shapes", l.shapes}});
        rec["links"] = links;
        nlohmann::json kps = nlohmann::json::array();
        for (size_t k = 0; k < c.names.size(); ++k) {
            const auto& sp = cc->urdf->specs[k];
            kps.push_back({{"name", sp.name},
                           {"link", sp.link},
                           {"offset", sp.offset_m},
                           {"r_s", cc->kernel->r_s_m[k]},
                           {"r_compen", round_up(coef[k])}});
        }
        frag["robot"] = {{"urdf", {{"keypoints", kps}}}};
    } else if (human) {
        nlohmann::json off = nlohmann::json::object();
        for (size_t k = 0; k < c.names.size(); ++k)
            off[c.names[k]] = {{"h_compen", round_up(coef[k])}};
        frag["human"] = {{"offsets", off}};
    } else {
        nlohmann::json kps = nlohmann::json::array();
        for (size_t k = 0; k < c.names.size(); ++k)
            kps.push_back({{"name", c.names[k]}, {"r_compen", round_up(coef[k])}});
        frag["robot"] = {{"keypoints", kps}};
    }
    frag["compensation"] = rec;
    return frag;
}
}  // namespace

int cmd_compensate(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, compensate_spec());
    if (a.help) {
        out << help_text(compensate_spec());
        return 0;
    }
    if (!a.positional.empty())
        throw UsageError("unexpected argument '" + a.positional[0] + "' (see --help)");
    const bool human = a.get("human").has_value(), cell = a.get("cell").has_value();
    if (int(human) + int(a.get("robot").has_value()) + int(cell) != 1)
        throw UsageError("give exactly one of --human, --robot NAME and --cell CONFIG");
    if (a.get("robot") && *a.get("robot") != "nao_left_arm")
        throw UsageError("--robot: '" + *a.get("robot") + "': only nao_left_arm has a geometry in the repository");
    const int poses = int(whole_option(a, "poses", human ? 400 : 4000, 1, 10000000));
    const uint64_t seed = uint64_t(whole_option(a, "seed", 1, 1, 10000000));
    const std::string dname = a.get("density").value_or("default");
    sim::Density d;
    try {
        d = sim::density_named(dname);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--density: ") + e.what());
    }
    std::optional<config::CellConfig> cc;
    std::optional<sim::RobotGeometry> geo;
    if (a.get("expect-hash") && !cell)
        throw UsageError("--expect-hash: only with --cell CONFIG");
    if (cell)
        geo = cell_geometry(a, d, cc, err);
    err << "ssm compensate: "
        << (human  ? "human body model"
            : cell ? "URDF robot of " + *a.get("cell")
                   : "nao_left_arm")
        << ", " << poses << " poses, density " << dname << "\n";
    const sim::Coverage c = human  ? sim::human_coverage(poses, d, seed)
                            : cell ? sim::urdf_coverage(*geo, cc->urdf->specs, poses, seed)
                                   : sim::nao_arm_coverage(poses, d, seed);
    const nlohmann::json frag = fragment(c, dname, seed, human, cell ? &*cc : nullptr, cell ? &*geo : nullptr);
    const std::vector<double> coef = c.coefficient();
    err << "ssm compensate: " << c.samples << " samples, covering radius delta = " << c.delta << " m\n";
    for (size_t k = 0; k < c.names.size(); ++k) {
        char line[160];
        std::snprintf(line, sizeof line, "  %-14s sampled %.4f m + delta %.4f m -> %.3f m\n", c.names[k].c_str(),
                      c.sampled[k], c.delta, round_up(coef[k]));
        err << line;
    }
    if (auto o = a.get("out")) {
        if (*o == "-")
            out << frag.dump(2) << "\n";
        else
            output::write_file(*o, frag.dump(2) + "\n");
    } else {
        out << frag.dump(2) << "\n";
    }
    return 0;
}

}  // namespace ssm::cli
