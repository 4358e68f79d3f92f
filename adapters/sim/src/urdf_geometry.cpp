// Implements: REQ-CMP-004, REQ-CMP-005
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/urdf_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <urdf_model/model.h>

#include "ssm/robots/urdf_model.hpp"
#include "ssm/sim/mesh.hpp"
#include "ssm/sim/splitmix.hpp"

namespace ssm::sim {
using V = Eigen::Vector3d;
namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
    T.translation() = V(p.position.x, p.position.y, p.position.z);
    return T;
}

std::string fmt(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", x);
    return b;
}

double uni(uint64_t& s) { return splitmix_uniform(s); }

}  // namespace

std::map<std::string, Eigen::Isometry3d> RobotGeometry::link_poses(const std::vector<double>& q) const {
    if (q.size() != joints.size())
        throw std::invalid_argument("link_poses: " + std::to_string(q.size()) + " values for " +
                                    std::to_string(joints.size()) + " joints");
    std::map<std::string, double> value;
    for (size_t k = 0; k < joints.size(); ++k)
        value[joints[k]] = q[k];
    std::vector<Eigen::Isometry3d> T(nodes.size());
    std::map<std::string, Eigen::Isometry3d> out;
    for (size_t k = 0; k < nodes.size(); ++k) {
        const Node& n = nodes[k];
        Eigen::Isometry3d parent = n.parent < 0 ? Eigen::Isometry3d::Identity() : T[size_t(n.parent)];
        Eigen::Isometry3d m = parent * n.origin;
        if (n.type != 0) {
            double v = 0;
            if (n.input >= 0)
                v = q[size_t(n.input)];
            else if (!n.mimic.empty()) {
                auto it = value.find(n.mimic);
                v = n.multiplier * (it == value.end() ? 0.0 : it->second) + n.offset;
            }
            if (n.type == 1)
                m.rotate(Eigen::AngleAxisd(v, n.axis));
            else
                m.translate(v * n.axis);
        }
        T[k] = m;
        out[n.link] = m;
    }
    return out;
}

std::vector<std::string> collision_mesh_files(const std::string& path) {
    std::vector<std::string> files;
    for (const auto& m : robots::collision_meshes(path))
        files.push_back(m.path);
    return files;
}

namespace {

// The node of link `l` below `parent`, its joint's type, axis, mimic or input
// slot and limits (an input joint is appended to g.joints); `moves` says
// whether some joint between it and the base moves.
RobotGeometry::Node tree_node(const std::string& path, const urdf::LinkConstSharedPtr& l, int parent, bool& moves,
                              RobotGeometry& g) {
    const urdf::JointConstSharedPtr j = l->parent_joint;
    RobotGeometry::Node n;
    n.link = l->name;
    n.joint = j->name;
    n.parent = parent;
    n.origin = to_iso(j->parent_to_joint_origin_transform);
    switch (j->type) {
        case urdf::Joint::FIXED:
            n.type = 0;
            break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
            n.type = 1;
            break;
        case urdf::Joint::PRISMATIC:
            n.type = 2;
            break;
        default:
            throw robots::UrdfError(path + ": joint '" + j->name +
                                    "': unsupported type (floating and planar joints have no limits to sample)");
    }
    if (n.type == 0)
        return n;
    V axis(j->axis.x, j->axis.y, j->axis.z);
    if (axis.norm() < 1e-12)
        throw robots::UrdfError(path + ": joint '" + j->name + "': zero axis");
    n.axis = axis.normalized();
    moves = true;
    if (j->mimic) {
        n.mimic = j->mimic->joint_name;
        n.multiplier = j->mimic->multiplier;
        n.offset = j->mimic->offset;
        return n;
    }
    n.input = int(g.joints.size());
    g.joints.push_back(j->name);
    g.velocity.push_back(j->limits && j->limits->velocity > 0 ? j->limits->velocity : 0.0);
    if (j->type == urdf::Joint::CONTINUOUS) {
        g.lower.push_back(-kPi);
        g.upper.push_back(kPi);
    } else {
        if (!j->limits)
            throw robots::UrdfError(path + ": joint '" + j->name + "': no <limit>");
        g.lower.push_back(j->limits->lower);
        g.upper.push_back(j->limits->upper);
    }
    return n;
}

// Breadth-first over the tree below the base (parents first): g.nodes, and per
// node its link and whether it moves.
void walk_tree(const std::string& path, const urdf::LinkConstSharedPtr& root, RobotGeometry& g,
               std::vector<urdf::LinkConstSharedPtr>& link_of, std::vector<bool>& moves) {
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> queue;
    for (const auto& c : root->child_links)
        queue.emplace_back(c, -1);
    for (size_t qi = 0; qi < queue.size(); ++qi) {
        const auto [l, parent] = queue[qi];
        bool m = parent >= 0 && moves[size_t(parent)];
        g.nodes.push_back(tree_node(path, l, parent, m, g));
        moves.push_back(m);
        link_of.push_back(l);
        for (const auto& c : l->child_links)
            queue.emplace_back(c, int(g.nodes.size() - 1));
    }
}

// Sample points of a collision mesh (scaled), with a warning for an open one.
std::vector<V> mesh_samples(const std::string& path, const std::string& link, const urdf::Mesh& me, const Density& d,
                            double& delta, std::string& what, std::vector<std::string>& warnings) {
    const std::string file = robots::resolve_mesh(path, me.filename, link);
    Mesh mesh;
    try {
        mesh = load_mesh(file);
    } catch (const MeshError& e) {
        throw MeshError(path + ": link '" + link + "': " + e.what());
    }
    for (V& x : mesh.v)
        x = x.cwiseProduct(V(me.scale.x, me.scale.y, me.scale.z));
    const MeshCheck chk = check_mesh(mesh);
    if (!chk.closed())
        warnings.push_back(link + ": mesh " + file + " is not closed (" + std::to_string(chk.open_edges) + " open, " +
                           std::to_string(chk.nonmanifold_edges) +
                           " non-manifold edges): its inside is the winding-number solid");
    std::vector<V> pts;
    try {
        pts = sample_mesh(mesh, d.mesh_surface, d.mesh_volume, delta);
    } catch (const MeshError& e) {
        throw MeshError(file + " (link '" + link + "'): " + e.what());
    }
    what = "mesh " + file + " (" + std::to_string(mesh.f.size()) + " triangles, " + (chk.closed() ? "closed" : "open") +
           ")";
    return pts;
}

// Sample points of one collision shape in its own frame; `what` describes it.
std::vector<V> shape_samples(const std::string& path, const std::string& link, const urdf::Geometry& geo,
                             const Density& d, double& delta, std::string& what, std::vector<std::string>& warnings) {
    switch (geo.type) {
        case urdf::Geometry::SPHERE: {
            const double r = static_cast<const urdf::Sphere&>(geo).radius;
            what = "sphere r " + fmt(r);
            return sample_capsule(Capsule{V::Zero(), V::Zero(), r}, d, delta);
        }
        case urdf::Geometry::BOX: {
            const urdf::Vector3 s = static_cast<const urdf::Box&>(geo).dim;
            what = "box " + fmt(s.x) + "x" + fmt(s.y) + "x" + fmt(s.z);
            return sample_box(V::Zero(), V(s.x, s.y, s.z) / 2, d, delta);
        }
        case urdf::Geometry::CYLINDER: {
            const auto& c = static_cast<const urdf::Cylinder&>(geo);
            what = "cylinder r " + fmt(c.radius) + " length " + fmt(c.length);
            return sample_cylinder(c.radius, c.length, d, delta);
        }
        case urdf::Geometry::MESH:
            return mesh_samples(path, link, static_cast<const urdf::Mesh&>(geo), d, delta, what, warnings);
        default:
            throw robots::UrdfError(path + ": link '" + link + "': a collision shape of unknown type");
    }
}

// The samples of every collision shape of a moving link, in the link frame.
LinkGeometry link_geometry(const std::string& path, const urdf::LinkConstSharedPtr& l,
                           const std::vector<urdf::CollisionSharedPtr>& cols, const Density& d,
                           std::vector<std::string>& warnings) {
    LinkGeometry lg;
    lg.link = l->name;
    for (const auto& col : cols) {
        if (!col->geometry)
            throw robots::UrdfError(path + ": link '" + l->name + "': a <collision> without geometry");
        const Eigen::Isometry3d T = to_iso(col->origin);
        double delta = 0;
        std::string what;
        std::vector<V> pts = shape_samples(path, l->name, *col->geometry, d, delta, what, warnings);
        if (pts.empty())
            throw robots::UrdfError(path + ": link '" + l->name + "': its " + what + " gives no sample points");
        for (V& x : pts)
            x = T * x;
        lg.samples.insert(lg.samples.end(), pts.begin(), pts.end());
        lg.delta = std::max(lg.delta, delta);
        lg.shapes.push_back(what);
    }
    return lg;
}

}  // namespace

RobotGeometry load_robot_geometry(const std::string& path, const std::string& base, const Density& d) {
    const urdf::ModelInterfaceSharedPtr model = robots::load_urdf(path);
    const urdf::LinkConstSharedPtr root = model->getLink(base);
    if (!root)
        throw robots::UrdfError(path + ": base link '" + base + "' not in the model");
    RobotGeometry g;
    g.file = path;
    g.base = base;
    std::vector<urdf::LinkConstSharedPtr> link_of;
    std::vector<bool> moves;  // per node: some joint between it and the base moves
    walk_tree(path, root, g, link_of, moves);
    // Collision geometry per link (the base itself is static).
    auto add_static = [&](const urdf::LinkConstSharedPtr& l) {
        if (!l->collision_array.empty() || l->collision)
            g.static_links.push_back(l->name);
    };
    add_static(root);
    for (size_t k = 0; k < g.nodes.size(); ++k) {
        const urdf::LinkConstSharedPtr& l = link_of[k];
        std::vector<urdf::CollisionSharedPtr> cols = l->collision_array;
        if (cols.empty() && l->collision)
            cols.push_back(l->collision);
        if (!moves[k]) {
            if (!cols.empty())
                add_static(l);
            continue;
        }
        // A moving link with a body (visual geometry) must have collision
        // geometry, or the coefficients would silently leave it out; a link
        // with neither is a frame (spec/urdf.md).
        if (cols.empty()) {
            if (!l->visual_array.empty() || l->visual)
                throw robots::UrdfError(path + ": link '" + l->name + "' moves with joint '" + g.nodes[k].joint +
                                        "' and has visual geometry but no <collision>: its body cannot be covered");
            continue;
        }
        LinkGeometry lg = link_geometry(path, l, cols, d, g.warnings);
        g.delta = std::max(g.delta, lg.delta);
        g.samples += lg.samples.size();
        g.links.push_back(std::move(lg));
    }
    if (g.links.empty())
        throw robots::UrdfError(path + ": no moving link below '" + base + "' has collision geometry");
    return g;
}

std::vector<V> keypoint_positions(const std::map<std::string, Eigen::Isometry3d>& poses,
                                  const std::vector<robots::UrdfKeypoint>& kps) {
    std::vector<V> out;
    for (const auto& k : kps) {
        auto it = poses.find(k.link);
        if (it == poses.end())
            throw robots::UrdfError("keypoint " + k.name + ": link '" + k.link + "' is not below the base");
        out.push_back(it->second * V(k.offset_m[0], k.offset_m[1], k.offset_m[2]));
    }
    return out;
}

std::vector<double> draw_joints(const RobotGeometry& g, uint64_t& s, bool zero) {
    std::vector<double> q(g.joints.size());
    for (size_t j = 0; j < q.size(); ++j)
        q[j] = zero ? std::clamp(0.0, g.lower[j], g.upper[j]) : g.lower[j] + (g.upper[j] - g.lower[j]) * uni(s);
    return q;
}

Coverage urdf_coverage(const RobotGeometry& g, const std::vector<robots::UrdfKeypoint>& kps, int poses, uint64_t seed) {
    if (poses < 1)
        throw std::invalid_argument("poses must be >= 1");
    Coverage c;
    for (const auto& k : kps)
        c.names.push_back(k.name);
    uint64_t s = seed * 0x2545F4914F6CDD1Dull + 7;
    for (int p = 0; p < poses; ++p) {
        const auto T = g.link_poses(draw_joints(g, s, p == 0));
        const std::vector<V> world = keypoint_positions(T, kps);
        for (const LinkGeometry& lg : g.links) {
            // Distances in the link frame: move the keypoints there.
            const Eigen::Isometry3d inv = T.at(lg.link).inverse();
            std::vector<V> local;
            for (const V& x : world)
                local.push_back(inv * x);
            accumulate(lg.samples, local, lg.delta, double(p), c);
        }
        ++c.poses;
    }
    return c;
}

}  // namespace ssm::sim
