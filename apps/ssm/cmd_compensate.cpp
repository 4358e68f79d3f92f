// `ssm compensate --human | --robot nao_left_arm [options]`
// Implements: REQ-CMP-001, REQ-CMP-002
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "ssm/sim/compensate.hpp"

namespace ssm::cli {
namespace {
const char* kHelp =
    "usage: ssm compensate (--human | --robot nao_left_arm) [--poses N] [--density coarse|default|fine]\n"
    "                      [--seed S] [--out FRAGMENT.json]\n"
    "\n"
    "Compensation coefficients from geometry (the paper's Section III-D, spec/compensation.md):\n"
    "every point of the body, sampled on the surface and inside, is assigned to its\n"
    "nearest keypoint; a keypoint's coefficient is the largest distance to a point\n"
    "assigned to it, maximised over poses, plus the covering radius delta of the\n"
    "sampling (every body point lies within delta of a sample, so the coefficients\n"
    "cover the whole body at the sampled poses).\n"
    "  --human           the default capsule body (spec/simulation.md) in COCO-18, over\n"
    "                    poses of the simulator's random approaches\n"
    "  --robot NAME      nao_left_arm: the arm geometry from the published link lengths,\n"
    "                    over joint values drawn uniformly within the limits\n"
    "  --poses N         poses (default 400 human, 4000 robot)\n"
    "  --density D       sampling density (default: default)\n"
    "  --out FILE        write the configuration fragment there (atomically); else stdout\n"
    "The fragment: {\"human\": {\"offsets\": {NAME: {\"h_compen\": m}}}} or\n"
    "{\"robot\": {\"keypoints\": [{\"name\", \"r_compen\"}]}}, with a \"compensation\" record of\n"
    "the sampling (density, delta, poses, samples, seed, the sampled maxima).\n";
}  // namespace

int cmd_compensate(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, {"robot", "poses", "density", "seed", "out"}, {"human"});
    if (a.help) {
        out << kHelp;
        return 0;
    }
    if (!a.positional.empty()) throw UsageError("unexpected argument '" + a.positional[0] + "' (see --help)");
    const bool human = a.get("human").has_value();
    if (human == a.get("robot").has_value()) throw UsageError("give exactly one of --human and --robot NAME");
    if (!human && *a.get("robot") != "nao_left_arm")
        throw UsageError("--robot: '" + *a.get("robot") + "': only nao_left_arm has a geometry in the repository");
    auto whole = [&](const char* k, long def) {
        const auto v = a.get(k);
        if (!v) return def;
        char* end = nullptr;
        const long x = std::strtol(v->c_str(), &end, 10);
        if (v->empty() || *end != '\0' || x < 1 || x > 10000000)
            throw UsageError(std::string("--") + k + ": '" + *v + "' must be a whole number >= 1");
        return x;
    };
    const int poses = int(whole("poses", human ? 400 : 4000));
    const uint64_t seed = uint64_t(whole("seed", 1));
    const std::string dname = a.get("density").value_or("default");
    sim::Density d;
    try {
        d = sim::density_named(dname);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--density: ") + e.what());
    }
    err << "ssm compensate: " << (human ? "human body model" : "nao_left_arm") << ", " << poses << " poses, density " << dname
        << "\n";
    const sim::Coverage c = human ? sim::human_coverage(poses, d, seed) : sim::nao_arm_coverage(poses, d, seed);
    const std::vector<double> coef = c.coefficient();
    nlohmann::json frag, rec;
    auto round_up = [](double x) { return std::ceil(x * 1000.0 - 1e-9) / 1000.0; };  // mm, never down
    rec = {{"method", "nearest-keypoint assignment of surface and volume samples (paper Section III-D)"},
           {"density", dname},
           {"delta_m", c.delta},
           {"poses", c.poses},
           {"samples", c.samples},
           {"seed", seed},
           {"sampled_max_m", nlohmann::json::object()}};
    for (size_t k = 0; k < c.names.size(); ++k) rec["sampled_max_m"][c.names[k]] = c.sampled[k];
    if (human) {
        nlohmann::json off = nlohmann::json::object();
        for (size_t k = 0; k < c.names.size(); ++k) off[c.names[k]] = {{"h_compen", round_up(coef[k])}};
        frag["human"] = {{"offsets", off}};
    } else {
        nlohmann::json kps = nlohmann::json::array();
        for (size_t k = 0; k < c.names.size(); ++k) kps.push_back({{"name", c.names[k]}, {"r_compen", round_up(coef[k])}});
        frag["robot"] = {{"keypoints", kps}};
    }
    frag["compensation"] = rec;
    err << "ssm compensate: " << c.samples << " samples, covering radius delta = " << c.delta << " m\n";
    for (size_t k = 0; k < c.names.size(); ++k) {
        char line[160];
        std::snprintf(line, sizeof line, "  %-14s sampled %.4f m + delta %.4f m -> %.3f m\n", c.names[k].c_str(), c.sampled[k], c.delta,
                      round_up(coef[k]));
        err << line;
    }
    if (auto o = a.get("out")) {
        const std::string tmp = *o + ".tmp";
        {
            std::ofstream f(tmp);
            if (!f) throw UsageError(tmp + ": cannot write");
            f << frag.dump(2) << "\n";
        }
        if (std::rename(tmp.c_str(), o->c_str()) != 0) throw UsageError(*o + ": cannot rename");
    } else {
        out << frag.dump(2) << "\n";
    }
    return 0;
}

}  // namespace ssm::cli
