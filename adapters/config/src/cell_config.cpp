// Cell configuration loader.
// Implements: REQ-CFG-001, REQ-CFG-002, REQ-CFG-003, REQ-CFG-004, REQ-CFG-013, REQ-CFG-020, REQ-CFG-021
// Implements: REQ-CFG-022, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include "ssm/config/cell_config.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "ssm/config/keypoint_sets.hpp"
#include "ssm/config/sha256.hpp"
#include "ssm/robots/robots.hpp"

namespace ssm::config {

using nlohmann::json;

int CellConfig::human_index(const std::string& n) const {
    auto it = std::find(human.begin(), human.end(), n);
    return it == human.end() ? -1 : int(it - human.begin());
}
int CellConfig::robot_index(const std::string& n) const {
    auto it = std::find(robot.begin(), robot.end(), n);
    return it == robot.end() ? -1 : int(it - robot.begin());
}
int CellConfig::joint_index(const std::string& n) const {
    auto it = std::find(joint_names.begin(), joint_names.end(), n);
    return it == joint_names.end() ? -1 : int(it - joint_names.begin());
}

namespace {

using ssm::json::escape_pointer;
using ssm::json::show;

// A JSON object read strictly (the one strict reader, adapters/json).
class Obj : public ssm::json::Obj {
public:
    using ssm::json::Obj::Obj;
    Obj object(const std::string& key) { return Obj(file(), get(key), at(key)); }
};

// Where each kernel value came from, to name it when the kernel refuses it.
struct Provenance {
    std::map<std::pair<uint32_t, uint32_t>, std::pair<std::string, std::string>>
        at;  // (field,index) -> (pointer, value)
    void set(uint32_t field, uint32_t index, const std::string& ptr, const std::string& value) {
        at[{field, index}] = {ptr, value};
    }
};

std::string num_str(double v) { return json(v).dump(); }

// A file the cell references, read for the hash (regular, at most 256 MiB).
// The refusal shows the value at `ptr` as written and names the file read in
// full in its reason (a shortened value could hide which file it was).
std::string read_referenced(const std::string& path, const std::string& cell, const std::string& ptr,
                            const std::string& written) {
    try {
        return ssm::json::read_file(path, std::size_t(256) << 20);
    } catch (const ssm::json::InputError& e) {
        throw ConfigError(cell, ptr, show(json(written)), path + ": " + e.reason());
    }
}

struct Offsets {
    std::optional<double> h_s, h_compen;
    std::string ptr_h_s, ptr_h_compen;
};

}  // namespace

namespace {
CellConfig parse_cell_config_impl(const std::string& text, const std::string& file);
}

// Every error of the strict reader is a ConfigError of the file.
CellConfig parse_cell_config(const std::string& text, const std::string& file) {
    try {
        return parse_cell_config_impl(text, file);
    } catch (const ConfigError&) {
        throw;
    } catch (const ssm::json::InputError& e) {
        throw ConfigError(e.file(), e.pointer(), e.value(), e.reason());
    }
}

namespace {
// The cell file, section by section, in the order the file is read (which
// decides which error a file with several is refused for).
class CellParser {
public:
    CellParser(const std::string& text, const std::string& file)
        : file_(file), root_(ssm::json::parse(text, file, ssm::json::Limits{}, "(file)")), top_(file, root_, "") {
        cc_.file = file;
        cc_.canonical = canonical_json(root_);
        cc_.hash = sha256_hex(cc_.canonical);
        cc_.kernel = std::make_shared<ssm_config>();
        ssm_config_init(cc_.kernel.get());
    }
    CellConfig run() {
        const std::string format = top_.string("format");
        if (format != "ssm-cell/1")
            top_.fail("format", show(json(format)), "must be \"ssm-cell/1\"");
        cc_.name = top_.has("name") ? top_.string("name") : std::string();
        if (top_.has("description"))
            (void)top_.prose("description");
        human_section();
        robot_section();
        pairs_section();
        separation_section();
        resume_and_data();
        top_.finish();
        validate();
        return cc_;
    }

private:
    std::optional<double> reach_gap_;
    struct Setting {
        double v;
        size_t specificity;
        std::string ptr;
    };

    ssm_config& k() { return *cc_.kernel; }
    int human_idx(const std::string& n) const { return cc_.human_index(n); }

    // ---- human keypoints and groups
    void human_section() {
        Obj human = top_.object("human");
        keypoint_set(human);
        groups(human);
        offsets(human);
        limbs(human);
        k().min_confidence = human.number_or("min_confidence", 0.1);
        prov_.set(SSM_FIELD_MIN_CONFIDENCE, SSM_NO_INDEX, human.at("min_confidence"), num_str(k().min_confidence));
        k().missing_policy = human.choice("missing", {"skeleton", "stop"}, "skeleton") == "stop" ? SSM_MISSING_STOP
                                                                                                 : SSM_MISSING_SKELETON;
        if (human.has("reach"))
            reach(human);
        human.finish();
    }

    // Implements: REQ-CFG-015
    // The reachability bound: {"speed": v_h, "gap": s}; the gap
    // defaults to the maximum human data age (set in resume_and_data).
    void reach(Obj& human) {
        Obj r = human.object("reach");
        k().reach_speed_m_s = r.number("speed");
        prov_.set(SSM_FIELD_REACH_SPEED, SSM_NO_INDEX, r.at("speed"), num_str(k().reach_speed_m_s));
        if (r.has("gap")) {
            reach_gap_ = r.number("gap");
            prov_.set(SSM_FIELD_REACH_GAP, SSM_NO_INDEX, r.at("gap"), num_str(*reach_gap_));
        } else {
            prov_.set(SSM_FIELD_REACH_GAP, SSM_NO_INDEX, r.at("gap") + " (default: /data/max_human_age)", "(absent)");
        }
        r.finish();
    }

    void keypoint_set(Obj& human) {
        const json& kp = human.get("keypoints");
        if (kp.is_string()) {
            if (!builtin_keypoint_set(kp.get<std::string>(), set_)) {
                human.fail("keypoints", show(kp), "unknown keypoint set (COCO18, BODY25, BODY25B, or a list of names)");
            }
        } else if (kp.is_array()) {
            std::vector<std::string> names;
            std::set<std::string> seen;
            for (size_t i = 0; i < kp.size(); ++i) {
                const std::string p = human.at("keypoints") + "/" + std::to_string(i);
                if (!kp[i].is_string() || kp[i].get<std::string>().empty() ||
                    !ssm::json::is_text(kp[i].get<std::string>()))
                    throw ConfigError(file_, p, show(kp[i]), "must be a non-empty name without control characters");
                if (!seen.insert(kp[i].get<std::string>()).second)
                    throw ConfigError(file_, p, show(kp[i]), "duplicate keypoint name");
                names.push_back(kp[i].get<std::string>());
            }
            set_ = custom_keypoint_set(names);
        } else {
            human.fail("keypoints", show(kp), "must be a keypoint set name or a list of names");
        }
        if (set_.names.empty() || set_.names.size() > SSM_MAX_HUMAN_TYPES) {
            human.fail("keypoints", std::to_string(set_.names.size()) + " keypoints",
                       "must have 1.." + std::to_string(SSM_MAX_HUMAN_TYPES) + " keypoints");
        }
        cc_.keypoint_set = set_.name;
        cc_.human = set_.names;
        k().n_human = uint32_t(set_.names.size());
    }

    // Built-in groups of the set, "all", and the file's own groups.
    void groups(Obj& human) {
        for (const auto& [g, members] : set_.groups) {
            for (const auto& m : members)
                groups_[g].push_back(human_idx(m));
        }
        std::vector<int> all(set_.names.size());
        for (size_t i = 0; i < all.size(); ++i)
            all[i] = int(i);
        groups_["all"] = all;
        if (!human.has("groups"))
            return;
        Obj ug = human.object("groups");
        for (auto it = ug.raw().begin(); it != ug.raw().end(); ++it) {
            const std::string g = it.key();
            ug.mark(g);
            const std::string gp = ug.at(g);
            if (human_idx(g) >= 0)
                throw ConfigError(file_, gp, show(json(g)), "group name is a keypoint name");
            if (groups_.count(g))
                throw ConfigError(file_, gp, show(json(g)), "group name is already defined (built-in)");
            if (!it.value().is_array() || it.value().empty())
                throw ConfigError(file_, gp, show(it.value()), "must be a non-empty list of keypoint names");
            std::set<int> seen;
            for (size_t i = 0; i < it.value().size(); ++i) {
                const json& m = it.value()[i];
                const std::string mp = gp + "/" + std::to_string(i);
                if (!m.is_string())
                    throw ConfigError(file_, mp, show(m), "must be a keypoint name");
                const int idx = human_idx(m.get<std::string>());
                if (idx < 0)
                    throw ConfigError(file_, mp, show(m), "unknown keypoint name");
                if (!seen.insert(idx).second)
                    throw ConfigError(file_, mp, show(m), "duplicate member");
                groups_[g].push_back(idx);
            }
        }
        ug.finish();
    }

    // Per-keypoint offsets: a keypoint beats a group, a smaller group beats a larger one.
    void offsets(Obj& human) {
        std::vector<std::optional<Setting>> hs(k().n_human), hc(k().n_human);
        if (human.has("offsets")) {
            Obj off = human.object("offsets");
            for (auto it = off.raw().begin(); it != off.raw().end(); ++it)
                offset_entry(off, it.key(), hs, hc);
            off.finish();
        }
        for (uint32_t i = 0; i < k().n_human; ++i) {
            k().h_s_m[i] = hs[i] ? hs[i]->v : 0.0;
            k().h_compen_m[i] = hc[i] ? hc[i]->v : 0.0;
            if (hs[i])
                prov_.set(SSM_FIELD_H_S, i, hs[i]->ptr, num_str(hs[i]->v));
            if (hc[i])
                prov_.set(SSM_FIELD_H_COMPEN, i, hc[i]->ptr, num_str(hc[i]->v));
        }
    }

    void offset_entry(Obj& off, const std::string& key, std::vector<std::optional<Setting>>& hs,
                      std::vector<std::optional<Setting>>& hc) {
        off.mark(key);
        std::vector<int> members;
        size_t spec;
        if (human_idx(key) >= 0) {
            members = {human_idx(key)};
            spec = 0;  // most specific
        } else if (groups_.count(key)) {
            members = groups_[key];
            spec = members.size();
        } else {
            throw ConfigError(file_, off.at(key), show(json(key)), "unknown keypoint or group name");
        }
        Obj entry = off.object(key);
        for (const char* field : {"h_s", "h_compen"}) {
            if (!entry.has(field))
                continue;
            const double v = entry.number(field);
            auto& slot = std::string(field) == "h_s" ? hs : hc;
            for (int m : members) {
                auto& cur = slot[size_t(m)];
                if (!cur || spec < cur->specificity) {
                    cur = Setting{v, spec, entry.at(field)};
                } else if (spec == cur->specificity && cur->v != v) {
                    throw ConfigError(
                        file_, entry.at(field), num_str(v),
                        "conflicts with " + cur->ptr + " for keypoint " + cc_.human[size_t(m)] + " (same specificity)");
                }
            }
        }
        entry.finish();
    }

    void limbs(Obj& human) {
        std::vector<LimbSpec> limbs;
        std::vector<std::string> limb_ptr;
        const bool custom = set_.name == "custom";
        if (human.has("limbs")) {
            const json& l = human.get("limbs");
            if (l.is_string()) {
                const std::string s = l.get<std::string>();
                if (s == "default") {
                    if (custom && set_.default_limbs.empty())
                        human.fail("limbs", show(l),
                                   "no limb of the body model joins two keypoints of this custom set (give the limbs)");
                    limbs = set_.default_limbs;
                    limb_ptr.assign(limbs.size(), human.at("limbs"));
                } else if (s != "none") {
                    human.fail("limbs", show(l), "must be \"default\", \"none\" or a list of limbs");
                }
            } else if (l.is_array()) {
                for (size_t i = 0; i < l.size(); ++i) {
                    Obj e(file_, l[i], human.at("limbs") + "/" + std::to_string(i));
                    LimbSpec s{e.string("a"), e.string("b"), e.number("max_length")};
                    if (human_idx(s.a) < 0)
                        e.fail("a", show(json(s.a)), "unknown keypoint name");
                    if (human_idx(s.b) < 0)
                        e.fail("b", show(json(s.b)), "unknown keypoint name");
                    e.finish();
                    limbs.push_back(s);
                    limb_ptr.push_back(e.ptr());
                }
            } else {
                human.fail("limbs", show(l), "must be \"default\", \"none\" or a list of limbs");
            }
        } else if (!custom) {
            limbs = set_.default_limbs;
            limb_ptr.assign(limbs.size(), human.at("limbs") + " (default)");
        }
        if (limbs.size() > SSM_MAX_LIMBS)
            human.fail("limbs", std::to_string(limbs.size()) + " limbs", "too many limbs");
        k().n_limbs = uint32_t(limbs.size());
        for (size_t i = 0; i < limbs.size(); ++i) {
            k().limbs[i] =
                ssm_limb{uint32_t(human_idx(limbs[i].a)), uint32_t(human_idx(limbs[i].b)), limbs[i].max_length_m};
            const uint32_t ui = uint32_t(i);
            prov_.set(SSM_FIELD_LIMB_A, ui, limb_ptr[i] + "/a", show(json(limbs[i].a)));
            prov_.set(SSM_FIELD_LIMB_B, ui, limb_ptr[i] + "/b", show(json(limbs[i].b)));
            prov_.set(SSM_FIELD_LIMB_LENGTH, ui, limb_ptr[i] + "/max_length", num_str(limbs[i].max_length_m));
        }
    }

    // ---- robot keypoints: a URDF arm, a built-in chain, or listed (REQ-CFG-020, REQ-CFG-021)
    void robot_section() {
        Obj robot = top_.object("robot");
        if (robot.has("urdf")) {
            if (robot.has("chain"))
                robot.fail("urdf", "{...}", "give either chain or urdf, not both");
            robot_urdf(robot);
        } else if (robot.has("chain")) {
            robot_chain(robot);
        } else {
            robot_listed(robot);
        }
        robot.finish();
    }

    // A URDF arm (REQ-CFG-021): file (relative to this configuration), base
    // link, and keypoints on links with offsets and r_s / r_compen.
    void robot_urdf(Obj& robot) {
        Obj u = robot.object("urdf");
        const std::string ufile = u.string("file");
        const std::string base = u.string("base");
        const json& kps = u.get("keypoints");
        if (!kps.is_array() || kps.empty())
            u.fail("keypoints", show(kps), "must be a non-empty list of {name, link, offset, r_s, r_compen}");
        std::vector<robots::UrdfKeypoint> specs;
        std::vector<std::pair<double, double>> offs;
        for (size_t q = 0; q < kps.size(); ++q) {
            Obj e(file_, kps[q], u.at("keypoints") + "/" + std::to_string(q));
            robots::UrdfKeypoint s{e.string("name"), e.string("link"), {0, 0, 0}};
            if (e.has("offset")) {
                const json& o = e.get("offset");
                if (!o.is_array() || o.size() != 3 || !o[0].is_number() || !o[1].is_number() || !o[2].is_number())
                    e.fail("offset", show(o), "must be [x, y, z] (m)");
                for (int a = 0; a < 3; ++a)
                    s.offset_m[size_t(a)] = o[size_t(a)].get<double>();
            }
            for (const auto& prev : specs)
                if (prev.name == s.name)
                    e.fail("name", show(json(s.name)), "duplicate robot keypoint name");
            offs.emplace_back(e.number_or("r_s", 0.0), e.number_or("r_compen", 0.0));
            e.finish();
            specs.push_back(s);
        }
        u.finish();
        std::string upath = ufile;
        if (!ufile.empty() && ufile[0] != '/') {
            const size_t slash = file_.find_last_of('/');
            upath = (slash == std::string::npos ? std::string(".") : file_.substr(0, slash)) + "/" + ufile;
        }
        try {
            cc_.urdf = std::make_shared<robots::UrdfChain>(robots::chain_from_urdf(upath, base, specs));
        } catch (const robots::UrdfError& e) {
            throw ConfigError(file_, u.at("file"), show(json(ufile)), e.what());
        }
        cc_.urdf_path = upath;
        urdf_references(u, ufile, upath);
        cc_.chain = std::make_shared<ssm_chain>(cc_.urdf->chain);
        cc_.chain_name = "urdf:" + ufile;
        cc_.joint_names = cc_.urdf->joint_names;
        cc_.robot = cc_.urdf->keypoint_names;
        k().n_robot = uint32_t(cc_.robot.size());
        for (size_t j = 0; j < specs.size(); ++j) {
            k().r_s_m[j] = offs[j].first;
            k().r_compen_m[j] = offs[j].second;
            const std::string at = u.at("keypoints") + "/" + std::to_string(j);
            prov_.set(SSM_FIELD_R_S, uint32_t(j), at + "/r_s", num_str(offs[j].first));
            prov_.set(SSM_FIELD_R_COMPEN, uint32_t(j), at + "/r_compen", num_str(offs[j].second));
        }
    }

    // The hash covers what the decision depends on beyond the cell text: the
    // URDF and every collision mesh it references (spec/config-hash.md).
    void urdf_references(const Obj& u, const std::string& ufile, const std::string& upath) {
        std::string refs =
            "file " + ufile + " sha256:" + sha256_hex(read_referenced(upath, file_, u.at("file"), ufile)) + "\n";
        try {
            for (const auto& m : robots::collision_meshes(upath))
                refs += "mesh " + m.uri + " sha256:" + sha256_hex(read_referenced(m.path, file_, u.at("file"), ufile)) +
                        "\n";
        } catch (const robots::UrdfError& e) {
            throw ConfigError(file_, u.at("file"), show(json(ufile)), e.what());
        }
        cc_.referenced = refs;
        cc_.hash = sha256_hex(cc_.canonical + "\n" + refs);  // a cell without references: sha256(canonical)
    }

    void robot_chain(Obj& robot) {
        const std::string cname = robot.string("chain");
        robots::BuiltinChain b;
        try {
            b = robots::builtin_chain(cname);
        } catch (const std::invalid_argument&) {
            std::string list;
            for (const auto& n : robots::builtin_chain_names())
                list += (list.empty() ? "" : ", ") + n;
            robot.fail("chain", show(json(cname)), "unknown chain (" + list + ")");
        }
        if (robot.has("base"))
            chain_base(robot, b.chain);
        cc_.chain = std::make_shared<ssm_chain>(b.chain);
        cc_.chain_name = cname;
        cc_.joint_names = b.joint_names;
        cc_.robot = b.keypoint_names;
        k().n_robot = uint32_t(cc_.robot.size());
        for (size_t j = 0; j < cc_.robot.size(); ++j) {
            k().r_s_m[j] = 0.0;
            k().r_compen_m[j] = b.r_compen_m[j];
            prov_.set(SSM_FIELD_R_COMPEN, uint32_t(j), robot.at("chain") + " (built-in r_compen)",
                      num_str(b.r_compen_m[j]));
        }
        if (robot.has("keypoints"))
            chain_overrides(robot, cname);
    }

    // The chain's base pose in the robot frame: xyz and roll-pitch-yaw.
    void chain_base(Obj& robot, ssm_chain& chain) {
        Obj base = robot.object("base");
        double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
        for (const char* key : {"xyz", "rpy"}) {
            if (!base.has(key))
                continue;
            const json& v = base.get(key);
            double* dst = std::string(key) == "xyz" ? xyz : rpy;
            if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
                base.fail(key, show(v), "must be [x, y, z] numbers");
            for (int i = 0; i < 3; ++i)
                dst[i] = v[size_t(i)].get<double>();
        }
        base.finish();
        const Eigen::Matrix3d R =
            (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                chain.base_rot[3 * i + j] = R(i, j);
            chain.base_xyz_m[i] = xyz[i];
        }
        ssm_config_error ce;
        ssm_config_error_init(&ce);
        if (ssm_chain_validate(&chain, &ce) != SSM_OK)
            throw ConfigError(file_, robot.at("base"), "{...}", ssm_reason_text(ce.reason));
    }

    // Overrides of a built-in chain's r_s / r_compen by keypoint name.
    void chain_overrides(Obj& robot, const std::string& cname) {
        const json& kps = robot.get("keypoints");
        if (!kps.is_array())
            robot.fail("keypoints", show(kps), "must be a list of robot keypoints");
        std::set<std::string> seen;
        for (size_t q = 0; q < kps.size(); ++q) {
            Obj e(file_, kps[q], robot.at("keypoints") + "/" + std::to_string(q));
            const std::string n = e.string("name");
            const int j = cc_.robot_index(n);
            if (j < 0)
                e.fail("name", show(json(n)), "not a keypoint of chain " + cname);
            if (!seen.insert(n).second)
                e.fail("name", show(json(n)), "duplicate robot keypoint name");
            if (e.has("r_s")) {
                k().r_s_m[j] = e.number("r_s");
                prov_.set(SSM_FIELD_R_S, uint32_t(j), e.at("r_s"), num_str(k().r_s_m[j]));
            }
            if (e.has("r_compen")) {
                k().r_compen_m[j] = e.number("r_compen");
                prov_.set(SSM_FIELD_R_COMPEN, uint32_t(j), e.at("r_compen"), num_str(k().r_compen_m[j]));
            }
            e.finish();
        }
    }

    void robot_listed(Obj& robot) {
        const json& kps = robot.get("keypoints");
        if (!kps.is_array() || kps.empty())
            robot.fail("keypoints", show(kps), "must be a non-empty list of robot keypoints");
        if (kps.size() > SSM_MAX_ROBOT_KEYPOINTS)
            robot.fail("keypoints", std::to_string(kps.size()) + " keypoints",
                       "at most " + std::to_string(SSM_MAX_ROBOT_KEYPOINTS) + " robot keypoints");
        for (size_t j = 0; j < kps.size(); ++j) {
            Obj e(file_, kps[j], robot.at("keypoints") + "/" + std::to_string(j));
            const std::string n = e.string("name");
            if (n.empty())
                e.fail("name", "\"\"", "must be a non-empty string");
            if (cc_.robot_index(n) >= 0)
                e.fail("name", show(json(n)), "duplicate robot keypoint name");
            cc_.robot.push_back(n);
            const uint32_t uj = uint32_t(j);
            k().r_s_m[j] = e.number_or("r_s", 0.0);
            k().r_compen_m[j] = e.number_or("r_compen", 0.0);
            prov_.set(SSM_FIELD_R_S, uj, e.at("r_s"), num_str(k().r_s_m[j]));
            prov_.set(SSM_FIELD_R_COMPEN, uj, e.at("r_compen"), num_str(k().r_compen_m[j]));
            e.finish();
        }
        k().n_robot = uint32_t(cc_.robot.size());
    }

    // ---- selectively modified pairs (a group expands to its members)
    void pairs_section() {
        if (!top_.has("pairs"))
            return;
        const json& pairs = top_.get("pairs");
        if (!pairs.is_array())
            top_.fail("pairs", show(pairs), "must be a list");
        std::map<std::pair<int, int>, std::string> seen;
        for (size_t q = 0; q < pairs.size(); ++q) {
            Obj e(file_, pairs[q], "/pairs/" + std::to_string(q));
            const std::string hn = e.string("human"), rn = e.string("robot");
            std::vector<int> hm;
            if (human_idx(hn) >= 0)
                hm = {human_idx(hn)};
            else if (groups_.count(hn))
                hm = groups_[hn];
            else
                e.fail("human", show(json(hn)), "unknown keypoint or group name");
            const int rj = cc_.robot_index(rn);
            if (rj < 0)
                e.fail("robot", show(json(rn)), "unknown robot keypoint name");
            const double extra = e.number("extra");
            e.finish();
            for (int h : hm) {
                auto key = std::make_pair(h, rj);
                if (seen.count(key))
                    e.fail("human", show(json(hn)),
                           "pair " + cc_.human[size_t(h)] + "/" + rn + " already given at " + seen[key]);
                seen[key] = e.ptr();
                if (k().n_pair_offsets >= SSM_MAX_PAIR_OFFSETS)
                    e.fail("human", show(json(hn)), "more than " + std::to_string(SSM_MAX_PAIR_OFFSETS) + " pairs");
                const uint32_t n = k().n_pair_offsets++;
                k().pair_offsets[n] = ssm_pair_offset{uint32_t(h), uint32_t(rj), extra};
                prov_.set(SSM_FIELD_PAIR_EXTRA, n, e.at("extra"), num_str(extra));
            }
        }
    }

    // ---- separation: given, or from ISO/TS 15066
    void separation_section() {
        Obj sep = top_.object("separation");
        if (sep.has("iso15066")) {
            if (sep.has("s_p") || sep.has("s_p_red"))
                sep.fail("iso15066", "{...}", "give either s_p and s_p_red, or iso15066, not both");
            iso15066(sep);
        } else {
            k().s_p_m = sep.number("s_p");
            k().s_p_red_m = sep.number("s_p_red");
            prov_.set(SSM_FIELD_S_P, SSM_NO_INDEX, sep.at("s_p"), num_str(k().s_p_m));
            prov_.set(SSM_FIELD_S_P_RED, SSM_NO_INDEX, sep.at("s_p_red"), num_str(k().s_p_red_m));
        }
        speed_policy(sep);
        sep.finish();
    }

    // The speed policy (REQ-CFG-014): "paper" (default) or "iso15066", whose
    // table of S_p per speed level comes from the iso15066 terms.
    void speed_policy(Obj& sep) {
        const bool iso = sep.choice("speed_policy", {"paper", "iso15066"}, "paper") == "iso15066";
        if (!iso) {
            for (const char* key : {"speed_levels", "min_speed_fraction", "directed_speed"})
                if (sep.has(key))
                    sep.fail(key, show(sep.raw()[key]), "only with \"speed_policy\": \"iso15066\"");
            return;
        }
        if (!cc_.iso_params)
            sep.fail("speed_policy", "\"iso15066\"", "needs the iso15066 terms (the speed levels' S_p come from them)");
        const auto n = unsigned(sep.integer_or("speed_levels", 2, SSM_MAX_SPEED_LEVELS, 21));
        k().speed_policy = SSM_SPEED_ISO15066;
        k().n_speed_levels = n;
        k().min_speed_fraction = sep.number_or("min_speed_fraction", 0.0);
        prov_.set(SSM_FIELD_MIN_SPEED_FRACTION, SSM_NO_INDEX, sep.at("min_speed_fraction"),
                  num_str(k().min_speed_fraction));
        const std::vector<double> table = iso_speed_table(*cc_.iso_params, n);
        for (unsigned i = 0; i < n; ++i) {
            k().speed_s_p_m[i] = table[i];
            prov_.set(SSM_FIELD_SPEED_S_P, i,
                      sep.at("iso15066") + " (derived S_p at speed level " + std::to_string(i) + ")",
                      num_str(table[i]));
        }
        if (sep.boolean_or("directed_speed", false))
            directed_speed(sep, n);
    }

    // The robot's speed toward the person (REQ-CFG-017, REQ-KER-073): column q
    // of the table with S_r at (q/8) of the speed; the kernel's v_r is the
    // table's.
    void directed_speed(Obj& sep, unsigned n) {
        k().directed_speed = 1;
        k().speed_v_r_m_s = cc_.iso_params->v_r;
        for (unsigned q = 0; q < SSM_SPEED_DIRECTIONS; ++q) {
            const std::vector<double> col = iso_speed_table(*cc_.iso_params, n, q / 8.0);
            for (unsigned i = 0; i < n; ++i) {
                k().speed_s_p_dir_m[q][i] = col[i];
                prov_.set(SSM_FIELD_SPEED_S_P_DIR, q * SSM_MAX_SPEED_LEVELS + i,
                          sep.at("directed_speed") + " (derived S_p at speed level " + std::to_string(i) +
                              ", speed toward the person " + std::to_string(q) + "/8 of v_r)",
                          num_str(col[i]));
            }
        }
    }

    // The manufacturer's stopping data: [{"speed": m/s, "T_s": s, "distance": m}, ...]
    // (REQ-CFG-016); its order and monotonicity are checked by derive_iso15066.
    void stopping_table(Obj& iso, IsoParams& p) {
        const json& t = iso.array("stopping_table");
        if (t.empty())
            iso.fail("stopping_table", "[]", "needs at least one sample");
        if (t.size() > 64)
            iso.fail("stopping_table", show(t), "more than 64 samples");
        for (size_t k = 0; k < t.size(); ++k) {
            Obj s(file_, t[k], iso.at("stopping_table") + "/" + std::to_string(k));
            p.stopping_table.push_back(StopSample{s.number("speed"), s.number("T_s"), s.number("distance")});
            s.finish();
        }
    }

    void iso15066(Obj& sep) {
        Obj iso = sep.object("iso15066");
        IsoParams p;
        p.v_h = iso.opt_number("v_h");
        p.v_r = iso.number("v_r");
        p.v_r_reduced = iso.opt_number("v_r_reduced");
        p.T_r = iso.number("T_r");
        p.sensing_latency = iso.number_or("sensing_latency", 0.0);
        p.deceleration = iso.opt_number("deceleration");
        p.T_s = iso.opt_number("T_s");
        p.stopping_distance = iso.opt_number("stopping_distance");
        p.T_s_reduced = iso.opt_number("T_s_reduced");
        p.stopping_distance_reduced = iso.opt_number("stopping_distance_reduced");
        if (iso.has("stopping_table"))
            stopping_table(iso, p);
        p.C = iso.number_or("C", 0.0);
        p.Z_d = iso.number_or("Z_d", 0.0);
        p.Z_r = iso.number_or("Z_r", 0.0);
        iso.finish();
        try {
            cc_.iso = derive_iso15066(p);
        } catch (const std::invalid_argument& e) {
            const std::string msg = e.what();
            const std::string param = msg.substr(0, msg.find(':'));
            std::string why = msg.substr(msg.find(':') + 2);
            std::string ptr = iso.at(param);
            std::string value = iso.raw().contains(param) ? show(iso.raw()[param]) : "(absent)";
            // "stopping_table: sample K: ..." names the sample.
            if (param == "stopping_table" && why.rfind("sample ", 0) == 0) {
                const size_t k = std::stoul(why.substr(7));
                ptr += "/" + std::to_string(k);
                value = show(iso.raw()[param][k]);
                why = why.substr(why.find(':') + 2);
            }
            throw ConfigError(file_, ptr, value, why);
        }
        cc_.iso_params = p;
        k().s_p_m = cc_.iso->s_p_m;
        k().s_p_red_m = cc_.iso->s_p_red_m;
        prov_.set(SSM_FIELD_S_P, SSM_NO_INDEX, sep.at("iso15066") + " (derived S_p)", num_str(k().s_p_m));
        prov_.set(SSM_FIELD_S_P_RED, SSM_NO_INDEX, sep.at("iso15066") + " (derived S_p_red)", num_str(k().s_p_red_m));
    }

    // ---- resume policy and data ages
    void resume_and_data() {
        if (top_.has("resume")) {
            Obj res = top_.object("resume");
            k().hysteresis_m = res.number_or("hysteresis", 0.0);
            k().hold_s = res.number_or("hold", 0.0);
            k().restart = res.choice("restart", {"manual", "automatic"}, "manual") == "automatic"
                              ? SSM_RESTART_AUTOMATIC
                              : SSM_RESTART_MANUAL;
            prov_.set(SSM_FIELD_HYSTERESIS, SSM_NO_INDEX, res.at("hysteresis"), num_str(k().hysteresis_m));
            prov_.set(SSM_FIELD_HOLD, SSM_NO_INDEX, res.at("hold"), num_str(k().hold_s));
            res.finish();
        } else {
            k().hysteresis_m = 0.0;
            k().hold_s = 0.0;
            k().restart = SSM_RESTART_MANUAL;
        }
        if (top_.has("data")) {
            Obj d = top_.object("data");
            k().max_human_age_s = d.number_or("max_human_age", 0.2);
            k().max_robot_age_s = d.number_or("max_robot_age", 0.2);
            prov_.set(SSM_FIELD_MAX_HUMAN_AGE, SSM_NO_INDEX, d.at("max_human_age"), num_str(k().max_human_age_s));
            prov_.set(SSM_FIELD_MAX_ROBOT_AGE, SSM_NO_INDEX, d.at("max_robot_age"), num_str(k().max_robot_age_s));
            d.finish();
        }
        if (k().reach_speed_m_s > 0.0)
            k().reach_gap_s = reach_gap_.value_or(k().max_human_age_s);
        else if (reach_gap_)
            k().reach_gap_s = *reach_gap_;  // refused by the kernel: a gap without a speed
    }

    // ---- the kernel validates; its verdict is mapped back to the JSON (REQ-CFG-004).
    void validate() {
        ssm_config_error err;
        ssm_config_error_init(&err);
        if (ssm_config_validate(&k(), &err) == SSM_OK)
            return;
        auto it = prov_.at.find({err.field, err.index});
        if (it == prov_.at.end())
            it = prov_.at.find({err.field, SSM_NO_INDEX});
        std::string ptr = it != prov_.at.end() ? it->second.first : std::string("/");
        std::string value = it != prov_.at.end() ? it->second.second : num_str(err.value);
        std::string why = ssm_reason_text(err.reason);
        if (err.reason == SSM_REASON_TOO_LARGE)
            why = "must be <= " + num_str(ssm_field_max(err.field));
        if (err.reason == SSM_REASON_DUPLICATE && err.field == SSM_FIELD_LIMB_A)
            why = "duplicate limb";
        if (err.reason == SSM_REASON_BELOW_S_P)
            why = "must be >= s_p (" + num_str(k().s_p_m) + ")";
        if (err.field == SSM_FIELD_H_S || err.field == SSM_FIELD_H_COMPEN) {
            // Set through a group: say which keypoint the value reached.
            const std::string own = "/offsets/" + escape_pointer(cc_.human[err.index]) + "/";
            if (it == prov_.at.end())
                ptr = "/human/offsets";
            if (ptr.find(own) == std::string::npos)
                why += " (keypoint " + cc_.human[err.index] + ")";
        }
        throw ConfigError(file_, ptr, value, why);
    }

    const std::string file_;
    const json root_;
    Obj top_;
    CellConfig cc_;
    Provenance prov_;
    KeypointSet set_;
    std::map<std::string, std::vector<int>> groups_;  // name -> members
};

CellConfig parse_cell_config_impl(const std::string& text, const std::string& file) {
    return CellParser(text, file).run();
}
}  // namespace

CellConfig load_cell_config(const std::string& path) {
    std::string text;
    try {
        text = ssm::json::read_file(path);
    } catch (const ssm::json::InputError& e) {
        throw ConfigError(e.file(), e.pointer(), e.value(), e.reason());
    }
    return parse_cell_config(text, path);
}

}  // namespace ssm::config
