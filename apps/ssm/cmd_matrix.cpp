// `ssm matrix CONFIG [--format table|json|csv|markdown]`
// Implements: REQ-CLI-001
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <iostream>
#include <vector>

#include "cli.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace ssm::cli {
namespace {

std::string fixed(double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

// A name as a CSV field (RFC 4180): quoted, its quotes doubled, when it holds a comma or a quote.
std::string csv_field(const std::string& name) {
    if (name.find_first_of(",\"") == std::string::npos)
        return name;
    std::string q = "\"";
    for (char c : name)
        q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// A name as a markdown table cell: a '|' would end the cell, a '\\' escape what follows.
std::string md_cell(const std::string& name) {
    std::string o;
    for (char c : name)
        o += c == '|' || c == '\\' ? std::string("\\") + c : std::string(1, c);
    return o;
}

// A name padded to `width` bytes (left- or right-aligned), never cut: names are
// text of any length (REQ-INP-006), and a cut could split a UTF-8 character.
std::string padded(const std::string& name, size_t width, bool left) {
    const std::string pad(name.size() < width ? width - name.size() : 0, ' ');
    return left ? name + pad : pad + name;
}
}  // namespace

const CommandSpec& matrix_spec() {
    static const CommandSpec spec{
        "matrix",
        "CONFIG",
        "Prints the separation matrices of a cell configuration, rows human keypoints,\n"
        "columns robot keypoints, in metres:\n"
        "  S_g     = h_s + S_p + r_s (+ pair extra)       guaranteed minimal separation\n"
        "  S_d     = h_compen + S_g + r_compen            keypoint separation distance (stop)\n"
        "  S_d_red = S_d with S_p_red in place of S_p     reduced-speed distance\n"
        "JSON: {\"config_hash\", \"human\", \"robot\", \"inputs\", \"S_g\", \"S_d\", \"S_d_red\"};\n"
        "\"inputs\" lists every file the decision depends on (the configuration, a URDF and its\n"
        "collision meshes) as resolved by this command.\n"
        "",
        {{"format", "F", "table (default), json, csv or markdown"},
         {"expect-hash", "HASH", "refuse to run unless the configuration's sha256 is HASH"}}};
    return spec;
}

namespace {
using Mats = std::vector<std::pair<const char*, const std::vector<double>*>>;

void print_json(const config::CellConfig& cc, const Mats& mats, std::ostream& out) {
    const size_t nh = cc.human.size(), nr = cc.robot.size();
    nlohmann::json j;
    j["config_hash"] = cc.hash;
    j["human"] = cc.human;
    j["robot"] = cc.robot;
    // Every file the decision depends on, as this command resolved it.
    nlohmann::json inputs = nlohmann::json::array();
    inputs.push_back({{"role", "config"}, {"path", cc.file}});
    if (cc.urdf) {
        inputs.push_back({{"role", "urdf"}, {"path", cc.urdf_path}});
        for (const auto& f : sim::collision_mesh_files(cc.urdf_path))
            inputs.push_back({{"role", "mesh"}, {"path", f}});
    }
    j["inputs"] = inputs;
    for (const auto& [name, m] : mats) {
        nlohmann::json rows = nlohmann::json::array();
        for (size_t i = 0; i < nh; ++i) {
            nlohmann::json row = nlohmann::json::array();
            for (size_t k = 0; k < nr; ++k)
                row.push_back((*m)[i * nr + k]);
            rows.push_back(row);
        }
        j[name] = rows;
    }
    out << j.dump() << "\n";
}

void print_csv(const config::CellConfig& cc, const Mats& mats, std::ostream& out) {
    const size_t nh = cc.human.size(), nr = cc.robot.size();
    out << "# config_hash=" << cc.hash << "\n";
    out << "matrix,human";
    for (const auto& rn : cc.robot)
        out << "," << csv_field(rn);
    out << "\n";
    for (const auto& [name, m] : mats)
        for (size_t i = 0; i < nh; ++i) {
            out << name << "," << csv_field(cc.human[i]);
            for (size_t k = 0; k < nr; ++k)
                out << "," << nlohmann::json((*m)[i * nr + k]).dump();
            out << "\n";
        }
}

// One matrix as an aligned text table or a markdown table.
void print_table(const config::CellConfig& cc, const std::vector<double>& m, bool md, std::ostream& out) {
    const size_t nh = cc.human.size(), nr = cc.robot.size();
    char b[64];
    if (md) {
        out << "\n| human \\ robot |";
        for (const auto& rn : cc.robot)
            out << " " << md_cell(rn) << " |";
        out << "\n|---|";
        for (size_t k = 0; k < nr; ++k)
            out << "---|";
        out << "\n";
    } else {
        out << std::string(12, ' ');
        for (const auto& rn : cc.robot)
            out << " " << padded(rn, 12, false);
        out << "\n";
    }
    for (size_t i = 0; i < nh; ++i) {
        if (md) {
            out << "| " << md_cell(cc.human[i]) << " |";
            for (size_t k = 0; k < nr; ++k)
                out << " " << fixed(m[i * nr + k], 3) << " |";
        } else {
            out << padded(cc.human[i], 12, true);
            for (size_t k = 0; k < nr; ++k) {
                std::snprintf(b, sizeof b, " %12.3f", m[i * nr + k]);
                out << b;
            }
        }
        out << "\n";
    }
}
}  // namespace

int cmd_matrix(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, matrix_spec());
    if (a.help) {
        out << help_text(matrix_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one CONFIG argument (see --help)");
    const std::string format = a.get("format").value_or("table");
    if (format != "table" && format != "json" && format != "csv" && format != "markdown")
        throw UsageError("--format: '" + format + "': must be table, json, csv or markdown");
    const config::CellConfig cc = load_locked(a.positional[0], a, err);
    const size_t nh = cc.human.size(), nr = cc.robot.size();
    std::vector<double> g(nh * nr), d(nh * nr), r(nh * nr);
    if (ssm_separation_matrices(cc.kernel.get(), g.data(), d.data(), r.data(), g.size(), nullptr) != SSM_OK)
        throw std::runtime_error("kernel refused a validated configuration");
    const Mats mats = {{"S_g", &g}, {"S_d", &d}, {"S_d_red", &r}};
    if (format == "json") {
        print_json(cc, mats, out);
        return 0;
    }
    if (format == "csv") {
        print_csv(cc, mats, out);
        return 0;
    }
    const bool md = format == "markdown";
    out << (md ? "Configuration `" : "config ") << cc.file << (md ? "`, sha256 `" : " sha256:") << cc.hash
        << (md ? "`\n" : "\n");
    for (const auto& [name, m] : mats) {
        out << "\n" << (md ? "### " : "") << name << " (m)\n";
        print_table(cc, *m, md, out);
    }
    return 0;
}

}  // namespace ssm::cli
