// Triangle meshes of collision geometry: STL (binary and ASCII) and Wavefront
// OBJ readers, a closedness check, the generalised winding number as the
// inside test, and surface-and-volume sampling with a covering radius
// (spec/compensation.md). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ssm::sim {

struct MeshError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Mesh {
    std::vector<Eigen::Vector3d> v;
    std::vector<std::array<uint32_t, 3>> f;  // indices into v
};

// Binary STL (84-byte header and count, 50 bytes per facet; chosen when the
// file size matches the count, whatever the header says) or ASCII STL
// ("solid", "facet", "vertex x y z"). Throws MeshError naming the file and
// what is wrong (size, line, field).
Mesh load_stl(const std::string& path);
// OBJ: "v x y z [w]" and "f" with indices "i", "i/t", "i//n", "i/t/n"
// (1-based, negative = relative); polygons are fanned into triangles; other
// statements (vn, vt, l, o, g, s, mtllib, usemtl) are ignored. Throws
// MeshError naming file, line and token.
Mesh load_obj(const std::string& path);
// By extension (.stl or .obj, any case); other formats are refused by name.
Mesh load_mesh(const std::string& path);

struct MeshCheck {
    size_t triangles = 0, vertices_welded = 0;
    size_t open_edges = 0;         // edges with one triangle (holes)
    size_t nonmanifold_edges = 0;  // edges with three or more
    size_t degenerate = 0;         // zero-area triangles
    bool closed() const { return open_edges == 0 && nonmanifold_edges == 0; }
};
// Vertices welded by exact position (STL repeats them per facet).
MeshCheck check_mesh(const Mesh& m);

// Generalised winding number (sum of signed solid angles / 4 pi): 1 inside a
// closed outward-oriented mesh, 0 outside; the sign of the orientation is
// ignored by the inside test below.
double winding_number(const Mesh& m, const Eigen::Vector3d& p);
bool inside(const Mesh& m, const Eigen::Vector3d& p);  // |winding| >= 0.5

// Samples of the solid the mesh bounds: every triangle split into n^2
// similar triangles (n = ceil(longest edge / h_surface)), their vertices; and
// the points of a grid of spacing h_volume over the bounding box that lie
// inside. Covering radius (every point of the solid within delta of a
// sample): delta = h_surface / sqrt(3) + h_volume * sqrt(3) / 2
// (spec/compensation.md). Throws MeshError on an empty mesh or bad spacing.
std::vector<Eigen::Vector3d> sample_mesh(const Mesh& m, double h_surface, double h_volume, double& delta);

// A box of `size` (full edge lengths) centred at the origin, as 12 outward
// triangles; used by tests and for URDF boxes' closed-form checks.
Mesh box_mesh(const Eigen::Vector3d& size);

}  // namespace ssm::sim
