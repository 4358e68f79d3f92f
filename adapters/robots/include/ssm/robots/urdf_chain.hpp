// URDF (liburdfdom) to a kernel kinematic chain. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ssm/ssm.h"

namespace ssm::robots {

struct UrdfError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct UrdfKeypoint {
    std::string name;                  // robot keypoint name in the cell
    std::string link;                  // URDF link it moves with
    std::array<double, 3> offset_m{};  // in that link's frame
};

struct UrdfChain {
    ssm_chain chain;                       // validated by the kernel
    std::vector<std::string> joint_names;  // kernel joint order
    std::vector<std::string> keypoint_names;
    // Mimic joints (q = multiplier * q_master + offset) are kernel joints whose
    // values the adapter fills in; the encoder input names only the others.
    struct Mimic {
        size_t joint;
        std::string master;
        double multiplier, offset;
    };
    std::vector<Mimic> mimics;
    std::vector<std::string> input_joints;  // joints whose values the caller gives
    std::string file, base_link;            // as loaded
    std::vector<UrdfKeypoint> specs;        // the keypoints as given (link and offset)
    // Joint values in kernel order from named input values (fills mimic
    // joints); throws UrdfError naming a missing joint.
    std::vector<double> joint_values(const std::map<std::string, double>& named) const;
};

// From a URDF file: the joints on the paths from `base_link` to the links of
// the keypoints. Fixed joints fold into the next joint's origin (or the
// keypoint offset); continuous joints get the kernel's widest range
// (+-SSM_MAX_JOINT_ANGLE_RAD); mimic joints are kept as described above;
// floating and planar joints are refused. Mesh paths, gazebo and transmission
// blocks are ignored (they do not affect kinematics). Throws UrdfError with
// the file and the offending link or joint.
UrdfChain chain_from_urdf(const std::string& path, const std::string& base_link,
                          const std::vector<UrdfKeypoint>& keypoints);

// A collision mesh reference of a URDF: the filename as written and the file
// it resolves to ("package://a/b.stl" is looked up as a/b.stl, then b.stl...
// below the URDF's folder after dropping the leading components one by one;
// "file://" and plain paths relative to the URDF). Throws UrdfError naming the
// URDF, the link and the paths tried.
std::string resolve_mesh(const std::string& urdf, const std::string& uri, const std::string& link);
struct MeshRef {
    std::string uri;   // as written in the URDF
    std::string path;  // resolved
};
// The collision meshes of a URDF in link order, without duplicates.
std::vector<MeshRef> collision_meshes(const std::string& urdf);

}  // namespace ssm::robots
