// `ssm iso CONFIG`: every ISO/TS 15066 term of the thresholds.
// Implements: REQ-CLI-004
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <iostream>

#include "cli.hpp"

namespace ssm::cli {
namespace {

nlohmann::json terms_json(const config::IsoTerms& t) {
    return {{"v_h", t.v_h}, {"v_h_rule", t.v_h_rule}, {"v_r", t.v_r},
            {"T_r", t.T_r}, {"T_s", t.T_s},           {"stop_rule", t.stop_rule},
            {"S_h", t.S_h}, {"S_r", t.S_r},           {"S_s", t.S_s},
            {"C", t.C},     {"Z_d", t.Z_d},           {"Z_r", t.Z_r},
            {"S_p", t.S_p}};
}
void print_terms(std::ostream& out, const char* title, const config::IsoTerms& t) {
    char b[160];
    out << title << "\n";
    std::snprintf(b, sizeof b, "  v_h = %.4f m/s  (%s)\n", t.v_h, t.v_h_rule.c_str());
    out << b;
    std::snprintf(b, sizeof b, "  v_r = %.4f m/s, T_r = %.4f s (with sensing latency), T_s = %.4f s  (%s)\n", t.v_r,
                  t.T_r, t.T_s, t.stop_rule.c_str());
    out << b;
    std::snprintf(b, sizeof b, "  S_h = v_h (T_r + T_s) = %.4f m\n", t.S_h);
    out << b;
    std::snprintf(b, sizeof b, "  S_r = v_r T_r         = %.4f m\n", t.S_r);
    out << b;
    std::snprintf(b, sizeof b, "  S_s                   = %.4f m\n", t.S_s);
    out << b;
    std::snprintf(b, sizeof b, "  C = %.4f m, Z_d = %.4f m, Z_r = %.4f m\n", t.C, t.Z_d, t.Z_r);
    out << b;
    std::snprintf(b, sizeof b, "  S_p                   = %.4f m\n", t.S_p);
    out << b;
}
}  // namespace

const CommandSpec& iso_spec() {
    static const CommandSpec spec{"iso",
                                  "CONFIG",
                                  "Reports the ISO/TS 15066 protective separation distance\n"
                                  "  S_p = S_h + S_r + S_s + C + Z_d + Z_r\n"
                                  "term by term, at full robot speed (gives S_p_red, the reduced-speed threshold)\n"
                                  "and at reduced speed (gives S_p, the stop threshold); see spec/iso15066.md.\n"
                                  "A configuration that gives s_p and s_p_red directly is reported as such.\n"
                                  "Under \"speed_policy\": \"iso15066\" it also lists the speed levels: each\n"
                                  "level's fraction of full speed and its S_p (REQ-CFG-014).\n"
                                  "",
                                  {{"format", "F", "text (default) or json"},
                                   {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}}};
    return spec;
}

namespace {
// The iso15066 policy's speed table (REQ-CFG-014): fraction and S_p per level.
nlohmann::json levels_json(const ssm_config& k) {
    nlohmann::json a = nlohmann::json::array();
    for (uint32_t i = 0; i < k.n_speed_levels; ++i)
        a.push_back({{"fraction", double(i) / double(k.n_speed_levels - 1)}, {"s_p", k.speed_s_p_m[i]}});
    return a;
}
void print_levels(std::ostream& out, const ssm_config& k) {
    char b[160];
    std::snprintf(b, sizeof b, "Speed policy iso15066: %u levels, S_p per speed fraction (below %.2f: 0)\n",
                  k.n_speed_levels, k.min_speed_fraction);
    out << b;
    for (uint32_t i = 0; i < k.n_speed_levels; ++i) {
        std::snprintf(b, sizeof b, "  %.4f  S_p = %.4f m\n", double(i) / double(k.n_speed_levels - 1),
                      k.speed_s_p_m[i]);
        out << b;
    }
}
}  // namespace

int cmd_iso(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, iso_spec());
    if (a.help) {
        out << help_text(iso_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one CONFIG argument (see --help)");
    const std::string format = a.get("format").value_or("text");
    if (format != "text" && format != "json")
        throw UsageError("--format: '" + format + "': must be text or json");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    const ssm_config& k = *cc.kernel;
    if (format == "json") {
        nlohmann::json j = {{"config_hash", cc.hash}, {"s_p", k.s_p_m}, {"s_p_red", k.s_p_red_m}};
        if (cc.iso) {
            j["source"] = "iso15066";
            j["full_speed"] = terms_json(cc.iso->full);
            j["reduced_speed"] = terms_json(cc.iso->reduced);
            j["slow_time"] = cc.iso->slow_time_s;
            j["transient"] = cc.iso->transient_m;
            j["s_p_red_rule"] = cc.iso->s_p_red_rule;
            if (k.speed_policy == SSM_SPEED_ISO15066)
                j["speed_levels"] = levels_json(k);
        } else {
            j["source"] = "given";
        }
        out << j.dump() << "\n";
        return 0;
    }
    out << "config " << cc.file << " sha256:" << cc.hash << "\n";
    if (!cc.iso) {
        char b[128];
        std::snprintf(b, sizeof b, "S_p = %.4f m and S_p_red = %.4f m are given directly (no ISO/TS 15066 terms).\n",
                      k.s_p_m, k.s_p_red_m);
        out << b;
        return 0;
    }
    print_terms(out, "At full speed (reduced-speed threshold):", cc.iso->full);
    print_terms(out, "At reduced speed (stop threshold):", cc.iso->reduced);
    char b[200];
    std::snprintf(b, sizeof b, "Slowing from full to reduced speed: %.4f s; the person covers %.4f m meanwhile.\n",
                  cc.iso->slow_time_s, cc.iso->transient_m);
    out << b;
    std::snprintf(b, sizeof b, "Kernel thresholds: S_p = %.4f m (stop), S_p_red = %.4f m (%s)\n", k.s_p_m, k.s_p_red_m,
                  cc.iso->s_p_red_rule.c_str());
    out << b;
    if (k.speed_policy == SSM_SPEED_ISO15066)
        print_levels(out, k);
    return 0;
}

}  // namespace ssm::cli
