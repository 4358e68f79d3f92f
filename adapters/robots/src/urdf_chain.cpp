// Implements: REQ-ROB-003, REQ-ROB-007
// SPDX-License-Identifier: Apache-2.0
#include "ssm/robots/urdf_chain.hpp"
#include "ssm/robots/urdf_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <set>
#include <urdf_parser/urdf_parser.h>

namespace ssm::robots {
namespace {

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    return T;
}

struct Anchor {
    uint32_t joint;       // kernel joint, or SSM_NO_INDEX for the base
    Eigen::Isometry3d T;  // anchor frame -> link frame
};

}  // namespace

std::vector<double> UrdfChain::joint_values(const std::map<std::string, double>& named) const {
    std::vector<double> q(joint_names.size(), 0.0);
    for (size_t k = 0; k < joint_names.size(); ++k) {
        const bool mimic = std::any_of(mimics.begin(), mimics.end(), [&](const Mimic& m) { return m.joint == k; });
        if (mimic)
            continue;
        auto it = named.find(joint_names[k]);
        if (it == named.end())
            throw UrdfError("joint " + joint_names[k] + ": no value given");
        q[k] = it->second;
    }
    for (const Mimic& m : mimics) {
        auto it = named.find(m.master);
        if (it == named.end())
            throw UrdfError("joint " + m.master + " (mimicked by " + joint_names[m.joint] + "): no value given");
        q[m.joint] = m.multiplier * it->second + m.offset;
    }
    return q;
}

namespace {

// The joints from the base down to each keypoint's link, one path per keypoint.
std::vector<std::vector<urdf::JointConstSharedPtr>> keypoint_paths(const urdf::ModelInterfaceSharedPtr& model,
                                                                   const std::string& path,
                                                                   const std::string& base_link,
                                                                   const std::vector<UrdfKeypoint>& kps) {
    std::vector<std::vector<urdf::JointConstSharedPtr>> paths;
    for (const UrdfKeypoint& kp : kps) {
        urdf::LinkConstSharedPtr l = model->getLink(kp.link);
        if (!l)
            throw UrdfError(path + ": keypoint " + kp.name + ": link '" + kp.link + "' not in the model");
        std::vector<urdf::JointConstSharedPtr> up;
        while (l && l->name != base_link) {
            if (!l->parent_joint)
                throw UrdfError(path + ": keypoint " + kp.name + ": link '" + kp.link + "' is not below base link '" +
                                base_link + "'");
            up.push_back(l->parent_joint);
            l = model->getLink(l->parent_joint->parent_link_name);
        }
        std::reverse(up.begin(), up.end());
        paths.push_back(up);
    }
    return paths;
}

// Appends moving joint `j` (origin relative to `a`'s frame) as kernel joint k.
void add_joint(const std::string& path, const urdf::JointConstSharedPtr& j, const Anchor& a,
               const Eigen::Isometry3d& origin, UrdfChain& out) {
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS && j->type != urdf::Joint::PRISMATIC)
        throw UrdfError(path + ": joint '" + j->name +
                        "': unsupported type (floating and planar joints cannot be monitored)");
    if (out.chain.n_joints >= SSM_MAX_JOINTS)
        throw UrdfError(path + ": more than " + std::to_string(SSM_MAX_JOINTS) +
                        " moving joints on the keypoint paths");
    const uint32_t k = out.chain.n_joints++;
    ssm_joint& kj = out.chain.joints[k];
    kj.parent = a.joint;
    kj.type = j->type == urdf::Joint::PRISMATIC ? SSM_JOINT_PRISMATIC : SSM_JOINT_REVOLUTE;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            kj.origin_rot[3 * r + c] = origin.linear()(r, c);
        kj.origin_xyz_m[r] = origin.translation()(r);
    }
    Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
    if (axis.norm() < 1e-12)
        throw UrdfError(path + ": joint '" + j->name + "': zero axis");
    axis.normalize();
    for (int r = 0; r < 3; ++r)
        kj.axis[r] = axis(r);
    if (j->type == urdf::Joint::CONTINUOUS) {
        kj.lower = -SSM_MAX_JOINT_ANGLE_RAD;
        kj.upper = SSM_MAX_JOINT_ANGLE_RAD;
    } else {
        if (!j->limits)
            throw UrdfError(path + ": joint '" + j->name + "': no <limit>");
        kj.lower = j->limits->lower;
        kj.upper = j->limits->upper;
    }
    out.joint_names.push_back(j->name);
    if (j->mimic)
        out.mimics.push_back({k, j->mimic->joint_name, j->mimic->multiplier, j->mimic->offset});
}

// The joints a caller gives: every non-mimic joint, and a mimic master off the paths.
void set_input_joints(UrdfChain& out) {
    for (const std::string& n : out.joint_names) {
        const bool mimic = std::any_of(out.mimics.begin(), out.mimics.end(),
                                       [&](const UrdfChain::Mimic& m) { return out.joint_names[m.joint] == n; });
        if (!mimic)
            out.input_joints.push_back(n);
    }
    for (const auto& m : out.mimics)
        if (std::find(out.input_joints.begin(), out.input_joints.end(), m.master) == out.input_joints.end())
            out.input_joints.push_back(m.master);  // a master off the paths is still an input
}

void kernel_validates(const std::string& path, const UrdfChain& out) {
    ssm_config_error e;
    ssm_config_error_init(&e);
    if (ssm_chain_validate(&out.chain, &e) != SSM_OK) {
        const std::string which = e.index != SSM_NO_INDEX && e.index < out.joint_names.size() &&
                                          e.field >= SSM_FIELD_JOINT_PARENT && e.field <= SSM_FIELD_JOINT_LIMITS
                                      ? " (joint " + out.joint_names[e.index] + ")"
                                      : "";
        throw UrdfError(path + ": the kernel refuses the chain: " + ssm_field_name(e.field) + which + ": " +
                        ssm_reason_text(e.reason));
    }
}

}  // namespace

UrdfChain chain_from_urdf(const std::string& path, const std::string& base_link, const std::vector<UrdfKeypoint>& kps) {
    const urdf::ModelInterfaceSharedPtr model = load_urdf(path);
    if (!model->getLink(base_link))
        throw UrdfError(path + ": base link '" + base_link + "' not in the model");
    if (kps.empty() || kps.size() > SSM_MAX_ROBOT_KEYPOINTS)
        throw UrdfError(path + ": need 1..64 keypoints");
    // Links from each keypoint up to the base; the union is the tree to model.
    const auto paths = keypoint_paths(model, path, base_link, kps);
    UrdfChain out{};
    std::memset(&out.chain, 0, sizeof out.chain);
    out.file = path;
    out.base_link = base_link;
    out.specs = kps;
    out.chain.struct_size = sizeof(ssm_chain);
    out.chain.base_rot[0] = out.chain.base_rot[4] = out.chain.base_rot[8] = 1.0;
    std::map<std::string, Anchor> anchor = {{base_link, Anchor{SSM_NO_INDEX, Eigen::Isometry3d::Identity()}}};
    for (const auto& up : paths) {
        for (const urdf::JointConstSharedPtr& j : up) {
            if (anchor.count(j->child_link_name))
                continue;  // shared with an earlier path
            const Anchor& a = anchor.at(j->parent_link_name);
            const Eigen::Isometry3d origin = a.T * to_iso(j->parent_to_joint_origin_transform);
            if (j->type == urdf::Joint::FIXED) {
                anchor[j->child_link_name] = Anchor{a.joint, origin};
                continue;
            }
            add_joint(path, j, a, origin, out);
            anchor[j->child_link_name] = Anchor{out.chain.n_joints - 1, Eigen::Isometry3d::Identity()};
        }
    }
    for (size_t k = 0; k < kps.size(); ++k) {
        const Anchor& a = anchor.at(kps[k].link);
        const Eigen::Vector3d p = a.T * Eigen::Vector3d(kps[k].offset_m[0], kps[k].offset_m[1], kps[k].offset_m[2]);
        ssm_chain_keypoint& ck = out.chain.keypoints[out.chain.n_keypoints++];
        ck.joint = a.joint;
        for (int r = 0; r < 3; ++r)
            ck.offset_m[r] = p(r);
        out.keypoint_names.push_back(kps[k].name);
    }
    set_input_joints(out);
    if (out.chain.n_joints == 0)
        throw UrdfError(path + ": no moving joint between the base and the keypoints");
    kernel_validates(path, out);
    return out;
}

namespace {
// Exists (following links), judged without opening it: opening a FIFO would
// block until a writer comes. What it is, the bounded reader decides later
// (a FIFO, device or directory is refused there, naming the file).
bool readable(const std::string& p) {
    std::error_code ec;
    return std::filesystem::exists(p, ec);
}
std::string folder_of(const std::string& p) {
    const size_t s = p.find_last_of('/');
    return s == std::string::npos ? std::string(".") : p.substr(0, s);
}
}  // namespace

// spec/compensation.md, "Mesh files".
std::string resolve_mesh(const std::string& urdf, const std::string& uri, const std::string& link) {
    const std::string dir = folder_of(urdf);
    if (uri.rfind("file://", 0) == 0) {
        const std::string p = uri.substr(7);
        if (readable(p))
            return p;
        throw robots::UrdfError(urdf + ": link '" + link + "': mesh '" + uri + "' not found");
    }
    if (uri.rfind("package://", 0) == 0) {
        std::string rest = uri.substr(10);
        std::vector<std::string> tried;
        while (!rest.empty()) {
            const std::string p = dir + "/" + rest;
            if (readable(p))
                return p;
            tried.push_back(p);
            const size_t s = rest.find('/');
            if (s == std::string::npos)
                break;
            rest = rest.substr(s + 1);
        }
        std::string t;
        for (const auto& x : tried)
            t += (t.empty() ? "" : ", ") + x;
        throw robots::UrdfError(urdf + ": link '" + link + "': mesh '" + uri + "' not found (tried " + t + ")");
    }
    const std::string p = !uri.empty() && uri[0] == '/' ? uri : dir + "/" + uri;
    if (readable(p))
        return p;
    throw robots::UrdfError(urdf + ": link '" + link + "': mesh '" + uri + "' not found (" + p + ")");
}

std::vector<MeshRef> collision_meshes(const std::string& path) {
    const urdf::ModelInterfaceSharedPtr model = load_urdf(path);
    std::vector<urdf::LinkSharedPtr> links;
    model->getLinks(links);
    std::vector<MeshRef> out;
    for (const auto& l : links)
        for (const auto& col : l->collision_array)
            if (col && col->geometry && col->geometry->type == urdf::Geometry::MESH) {
                const std::string uri = static_cast<const urdf::Mesh&>(*col->geometry).filename;
                const std::string f = resolve_mesh(path, uri, l->name);
                if (std::none_of(out.begin(), out.end(), [&](const MeshRef& m) { return m.path == f; }))
                    out.push_back({uri, f});
            }
    return out;
}

}  // namespace ssm::robots
