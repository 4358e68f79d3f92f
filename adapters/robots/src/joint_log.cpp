// Implements: REQ-ROB-004
// SPDX-License-Identifier: Apache-2.0
#include "ssm/robots/joint_log.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"
#include <set>
#include <sstream>

namespace ssm::robots {
namespace {
bool ends_with(const std::string& s, const std::string& e) {
    return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}
double parse_number(const std::string& cell, const std::string& where) {
    const std::optional<double> v = ssm::json::decimal(cell);  // the whole cell (REQ-INP-005)
    if (!v)
        throw JointLogError(where + ": '" + ssm::json::show_text(cell) + "' is not a finite number");
    return *v;
}
void check_time(const JointLog& log, double t, const std::string& where) {
    if (!log.t.empty() && t < log.t.back())
        throw JointLogError(where + ": time " + std::to_string(t) + " s goes backwards");
}
}  // namespace

namespace {
// CSV: a header t,<joint>,... then one row per sample.
void read_csv_log(std::istringstream& in, const std::string& path, JointLog& log) {
    std::string line;
    size_t lineno = 0;
    if (!std::getline(in, line))
        throw JointLogError(path + ":1: empty file (needs a header t,<joint>,...)");
    ++lineno;
    const auto head = ssm::json::csv_cells(line);
    if (head[0] != "t")
        throw JointLogError(path + ":1: the first column must be t");
    if (head.size() < 2)
        throw JointLogError(path + ":1: no joint column after t");
    std::set<std::string> seen;
    for (size_t k = 1; k < head.size(); ++k) {
        if (head[k].empty() || !seen.insert(head[k]).second)
            throw JointLogError(path + ":1: column " + std::to_string(k + 1) + ": empty or duplicate joint name");
        if (!ssm::json::is_text(head[k]))
            throw JointLogError(path + ":1: column " + std::to_string(k + 1) + ": joint name '" +
                                ssm::json::show_text(head[k]) + "' is not UTF-8 text without control characters");
        log.joints.push_back(head[k]);
    }
    while (std::getline(in, line)) {
        ++lineno;
        if (line.find_first_not_of(" \r") == std::string::npos)
            continue;
        const std::string where = path + ":" + std::to_string(lineno);
        const auto cells = ssm::json::csv_cells(line);
        if (cells.size() != head.size())
            throw JointLogError(where + ": " + std::to_string(cells.size()) + " columns, header has " +
                                std::to_string(head.size()));
        const double t = parse_number(cells[0], where + ": t");
        check_time(log, t, where);
        std::vector<double> q;
        for (size_t k = 1; k < cells.size(); ++k)
            q.push_back(parse_number(cells[k], where + ": " + head[k]));  // a name checked as text above
        log.t.push_back(t);
        log.q.push_back(q);
    }
}

// JSON lines: {"t": T, "joints": {...}}; the first line's order names the columns.
void read_jsonl_log(std::istringstream& in, const std::string& path, JointLog& log) {
    std::string line;
    size_t lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.find_first_not_of(" \r") == std::string::npos)
            continue;
        const std::string where = path + ":" + std::to_string(lineno);
        nlohmann::ordered_json j;
        try {
            // The strict reader first (a duplicate joint is refused, never last-wins),
            // then the same text in file order (the first line's order names the columns).
            const nlohmann::json strict = ssm::json::parse(line, where, ssm::json::Limits{1u << 20, 8});
            ssm::json::Obj o(where, strict, "");
            (void)o.number("t");
            ssm::json::Obj joints = o.object("joints");
            for (auto it = strict["joints"].begin(); it != strict["joints"].end(); ++it)
                (void)joints.number(it.key());
            joints.finish();
            o.finish();
            j = nlohmann::ordered_json::parse(line);
        } catch (const ssm::json::InputError& e) {
            throw JointLogError(e.what());
        }
        if (log.t.empty()) {
            for (auto it = j["joints"].begin(); it != j["joints"].end(); ++it) {
                if (it.key().empty())
                    throw JointLogError(where + ": /joints: \"\": empty joint name");
                if (!ssm::json::is_text(it.key()))
                    throw JointLogError(where + ": /joints: joint name '" + ssm::json::show_text(it.key()) +
                                        "' is not UTF-8 text without control characters");
                log.joints.push_back(it.key());
            }
            if (log.joints.empty())  // the first sample names the columns: at least one
                throw JointLogError(where + ": /joints: {}: names no joint");
        }
        if (j["joints"].size() != log.joints.size())
            throw JointLogError(where + ": " + std::to_string(j["joints"].size()) + " joints, the first line has " +
                                std::to_string(log.joints.size()));
        std::vector<double> q;
        for (const auto& n : log.joints) {
            if (!j["joints"].contains(n) || !j["joints"][n].is_number())
                throw JointLogError(where + ": joint " + n + ": missing or not a number");
            q.push_back(j["joints"][n].get<double>());
        }
        const double t = j["t"].get<double>();
        check_time(log, t, where);
        log.t.push_back(t);
        log.q.push_back(q);
    }
}
}  // namespace

JointLog read_joint_log(const std::string& path) {
    // A regular file of bounded size (REQ-INP-003): never a FIFO or /dev/zero.
    std::istringstream in;
    try {
        in.str(ssm::json::read_file(path, std::size_t(1) << 30));
    } catch (const ssm::json::InputError& e) {
        throw JointLogError(e.what());
    }
    JointLog log;
    if (ends_with(path, ".csv"))
        read_csv_log(in, path, log);
    else if (ends_with(path, ".jsonl") || ends_with(path, ".ndjson"))
        read_jsonl_log(in, path, log);
    else
        throw JointLogError(path + ": unknown format (use .csv or .jsonl)");
    if (log.t.empty())
        throw JointLogError(path + ": no samples");
    return log;
}

std::string joint_line(const JointLog& log, size_t k) {
    nlohmann::ordered_json j = {{"t", log.t.at(k)}, {"joints", nlohmann::ordered_json::object()}};
    for (size_t n = 0; n < log.joints.size(); ++n)
        j["joints"][log.joints[n]] = log.q.at(k).at(n);
    return j.dump();
}

void write_joint_log(const std::string& path, const JointLog& log) {
    std::ostringstream out;
    if (ends_with(path, ".csv")) {
        out << "t";
        for (const auto& n : log.joints) {
            if (ssm::json::csv_cells(n) != std::vector<std::string>{n})
                throw JointLogError(path + ": joint name '" + ssm::json::show_text(n) +
                                    "' cannot be a CSV column (a comma, or white space at an end); write .jsonl");
            out << "," << n;
        }
        out << "\n";
        char b[64];
        for (size_t k = 0; k < log.t.size(); ++k) {
            std::snprintf(b, sizeof b, "%.9f", log.t[k]);
            out << b;
            for (double v : log.q[k]) {
                std::snprintf(b, sizeof b, ",%.17g", v);
                out << b;
            }
            out << "\n";
        }
    } else {
        for (size_t k = 0; k < log.t.size(); ++k)
            out << joint_line(log, k) << "\n";
    }
    ssm::output::write_file(path, out.str());  // whole or not at all (REQ-OUT-001)
}

}  // namespace ssm::robots
