// The collision geometry of a URDF robot (boxes, cylinders, spheres, STL and
// OBJ meshes), sampled per link in the link frame, with the kinematics of the
// whole link tree below a base link, for `ssm compensate --cell` and the
// compensation-coverage check of `ssm verify` (spec/compensation.md).
// Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ssm/robots/urdf_chain.hpp"
#include "ssm/sim/compensate.hpp"

namespace ssm::sim {

struct LinkGeometry {
    std::string link;
    std::vector<Eigen::Vector3d> samples;  // in the link frame
    double delta = 0;                      // covering radius of these samples
    std::vector<std::string> shapes;       // "mesh meshes/link_1.stl (closed, 1234 triangles)", "box 0.1x0.1x0.1", ...
};

struct RobotGeometry {
    std::string file, base;
    // Links below the base that move with at least one joint, and their
    // collision geometry; links fixed to the base are static and listed apart
    // (spec/compensation.md says why they are left out).
    std::vector<LinkGeometry> links;
    std::vector<std::string> static_links;  // with collision geometry, fixed to the base
    std::vector<std::string> warnings;      // open meshes and the like
    double delta = 0;                       // largest covering radius of any link
    size_t samples = 0;
    // Joints whose values are drawn (moving, not mimic), with their limits
    // (continuous joints: -pi..pi).
    std::vector<std::string> joints;
    std::vector<double> lower, upper;
    std::vector<double> velocity;  // rad/s (m/s) from <limit velocity>, 0 when the URDF gives none

    // Pose of every link below the base (base frame) for the drawn joints'
    // values (same order as `joints`); mimic joints follow their masters.
    std::map<std::string, Eigen::Isometry3d> link_poses(const std::vector<double>& q) const;

    struct Node {  // the link tree below the base, parents before children
        std::string link, joint;
        int parent = -1;  // index into nodes, -1 for the base
        Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
        int type = 0;  // 0 fixed, 1 revolute, 2 prismatic
        Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
        int input = -1;  // index into joints, or -1
        std::string mimic;
        double multiplier = 1, offset = 0;
    };
    std::vector<Node> nodes;
};

// Reads the URDF and every collision element of the links below `base`,
// resolving mesh files (spec/compensation.md: "package://P/a/b.stl" is looked
// up as a/b.stl, then b.stl... below the URDF's folder after dropping the
// leading components one by one; "file://" and plain paths relative to the
// URDF). Throws robots::UrdfError or MeshError naming the file and link.
RobotGeometry load_robot_geometry(const std::string& urdf, const std::string& base, const Density& d);

// The mesh files the collision elements of `urdf` reference, resolved as
// load_robot_geometry resolves them, in link order, without duplicates (the
// evidence bundle copies them). Throws robots::UrdfError naming a missing file.
std::vector<std::string> collision_mesh_files(const std::string& urdf);

// Keypoint positions (base frame) of `kps` at the link poses.
std::vector<Eigen::Vector3d> keypoint_positions(const std::map<std::string, Eigen::Isometry3d>& poses,
                                                const std::vector<robots::UrdfKeypoint>& kps);

// The paper's Section III-D over `poses` joint configurations drawn uniformly
// within the limits (seeded; the first is all zeros clamped to the limits).
Coverage urdf_coverage(const RobotGeometry& g, const std::vector<robots::UrdfKeypoint>& kps, int poses, uint64_t seed);

// Uniform joint values for pose k of a seeded sequence (as urdf_coverage).
std::vector<double> draw_joints(const RobotGeometry& g, uint64_t& state, bool zero);

}  // namespace ssm::sim
