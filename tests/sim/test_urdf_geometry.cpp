// Collision meshes, URDF collision geometry and the compensation of URDF arms.
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <unistd.h>

#include "ssm/config/cell_config.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/sim/compensate.hpp"
#include "ssm/sim/mesh.hpp"
#include "ssm/sim/urdf_geometry.hpp"

namespace fs = std::filesystem;
using namespace ssm;
using Eigen::Vector3d;

namespace {
std::string src(const std::string& rel) { return std::string(SSM_SOURCE_DIR) + "/" + rel; }

fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("ssm_test_urdf_geometry_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d / name;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string error_of(const std::string& path) {
    try {
        sim::load_mesh(path);
    } catch (const sim::MeshError& e) {
        return e.what();
    }
    return "";
}

double nearest(const std::vector<Vector3d>& pts, const Vector3d& x) {
    double best = std::numeric_limits<double>::infinity();
    for (const Vector3d& p : pts) best = std::min(best, (p - x).squaredNorm());
    return std::sqrt(best);
}
}  // namespace

// Verifies: REQ-CMP-004
TEST(Mesh, ReadsTheFixtureMeshesBinaryStlAndObj) {
    const sim::Mesh ur5 = sim::load_mesh(src("tests/data/urdf/meshes/ur5/collision/base.stl"));
    EXPECT_EQ(ur5.f.size(), 578u);  // (28984 - 84) / 50
    EXPECT_TRUE(sim::check_mesh(ur5).closed());
    const sim::Mesh iiwa = sim::load_mesh(src("tests/data/urdf/meshes/link_0.stl"));
    EXPECT_EQ(iiwa.f.size(), 3038u);
    const sim::Mesh panda = sim::load_mesh(src("tests/data/urdf/meshes/collision/link1.obj"));
    EXPECT_EQ(panda.f.size(), 300u);
    const sim::MeshCheck pc = sim::check_mesh(panda);
    EXPECT_TRUE(pc.closed());
    EXPECT_EQ(pc.degenerate, 0u);
    // link6.obj is open (586 edges with one face): reported, not hidden.
    EXPECT_EQ(sim::check_mesh(sim::load_mesh(src("tests/data/urdf/meshes/collision/link6.obj"))).open_edges, 586u);
}

// Verifies: REQ-CMP-004
TEST(Mesh, ReadsAsciiStlAndObjPolygonsAndNegativeIndices) {
    const fs::path stl = scratch("tri.STL");
    write(stl, "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n");
    const sim::Mesh a = sim::load_mesh(stl.string());
    ASSERT_EQ(a.f.size(), 1u);
    EXPECT_EQ(a.v[1], Vector3d(1, 0, 0));
    const fs::path obj = scratch("quad.obj");
    write(obj, "# a quad\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nl 1 2\nf -4/1 -3/1 -2/1\n");
    const sim::Mesh q = sim::load_mesh(obj.string());
    ASSERT_EQ(q.f.size(), 3u);  // the quad fanned into two, plus one
    EXPECT_EQ(q.f[2][0], 0u);
    EXPECT_EQ(q.f[2][2], 2u);
}

// Verifies: REQ-CMP-004, REQ-INP-005
TEST(Mesh, RefusesBadFilesNamingFileLineAndToken) {
    const fs::path bad_idx = scratch("bad_index.obj");
    write(bad_idx, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
    EXPECT_NE(error_of(bad_idx.string()).find("bad_index.obj: line 4: face index 'x'"), std::string::npos) << error_of(bad_idx.string());
    const fs::path beyond = scratch("beyond.obj");
    write(beyond, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    EXPECT_NE(error_of(beyond.string()).find("line 4: face index 9 beyond the 3 vertices"), std::string::npos) << error_of(beyond.string());
    const fs::path nan = scratch("nan.obj");
    write(nan, "v 0 nan 0\n");
    EXPECT_NE(error_of(nan.string()).find("line 1: 'v' needs three finite numbers"), std::string::npos) << error_of(nan.string());
    // Each coordinate the whole of a decimal (REQ-INP-005); an OBJ vertex may
    // carry a w or a colour, nothing else.
    for (const char* v : {"v 0 1 0.5m\n", "v 0 1 0x1\n", "v 0 1 2 3 4 5 6\n", "v 0 1 2 w\n"}) {
        write(nan, v);
        EXPECT_NE(error_of(nan.string()).find("line 1: 'v' needs three finite numbers"), std::string::npos) << v;
    }
    write(nan, "v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ("", error_of(nan.string()));
    const fs::path stl = scratch("junk.stl");
    write(stl, "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0mm\nendloop\nendfacet\nendsolid s\n");
    EXPECT_NE(error_of(stl.string()).find("line 6: 'vertex' needs three finite numbers"), std::string::npos) << error_of(stl.string());
    // A binary STL cut short: the size no longer matches its count, and it is no ASCII STL.
    std::ifstream in(src("tests/data/urdf/meshes/ur5/collision/base.stl"), std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const fs::path cut = scratch("cut.stl");
    write(cut, b.substr(0, b.size() - 7));
    EXPECT_NE(error_of(cut.string()).find("cut.stl: neither a binary STL"), std::string::npos) << error_of(cut.string());
    const fs::path dae = scratch("arm.dae");
    write(dae, "<COLLADA/>");
    EXPECT_NE(error_of(dae.string()).find("mesh format '.dae' is not read"), std::string::npos);
    EXPECT_NE(error_of(scratch("missing.stl").string()).find("cannot open file"), std::string::npos);
    // A mesh in millimetres read as metres: refused before sampling, with its extent.
    double delta = 0;
    try {
        sim::sample_mesh(sim::box_mesh(Vector3d(200, 100, 300)), 0.008, 0.016, delta);
        ADD_FAILURE() << "no error";
    } catch (const sim::MeshError& e) {
        EXPECT_NE(std::string(e.what()).find("spans 200 x 100 x 300 m"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("in millimetres without a scale?"), std::string::npos) << e.what();
    }
}

// Verifies: REQ-CMP-004
TEST(Mesh, WindingNumberSeparatesInsideFromOutside) {
    const sim::Mesh box = sim::box_mesh(Vector3d(0.2, 0.1, 0.3));
    EXPECT_NEAR(sim::winding_number(box, Vector3d(0.01, -0.02, 0.1)), 1.0, 1e-9);
    EXPECT_NEAR(sim::winding_number(box, Vector3d(0.2, 0, 0)), 0.0, 1e-9);
    std::mt19937 g(3);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    for (int k = 0; k < 500; ++k) {
        const Vector3d x(u(g), u(g), u(g));
        const bool in = std::abs(x.x()) < 0.1 && std::abs(x.y()) < 0.05 && std::abs(x.z()) < 0.15;
        EXPECT_EQ(sim::inside(box, x), in) << x.transpose();
    }
}

// The sampling bound on shapes with exact answers: a meshed box (one keypoint
// at the centre: half the diagonal; two keypoints: the far corners of each
// half), and a URDF cylinder (its centre: hypot(r, L/2)). The sampled value
// never exceeds the exact one and is never short of it by more than delta.
// Verifies: REQ-CMP-001, REQ-CMP-004
TEST(Mesh, SamplingBoundHoldsOnABoxMeshAndACylinder) {
    const sim::Mesh box = sim::box_mesh(Vector3d(0.2, 0.1, 0.3));
    const double exact1 = Vector3d(0.1, 0.05, 0.15).norm();
    const double exact2 = Vector3d(0.05, 0.05, 0.15).norm();
    for (const char* dn : {"coarse", "default", "fine"}) {
        const sim::Density d = sim::density_named(dn);
        double delta = 0;
        const auto pts = sim::sample_mesh(box, d.mesh_surface, d.mesh_volume, delta);
        sim::Coverage one, two;
        sim::accumulate(pts, {Vector3d::Zero()}, delta, 0, one);
        sim::accumulate(pts, {Vector3d(-0.05, 0, 0), Vector3d(0.05, 0, 0)}, delta, 0, two);
        EXPECT_LE(one.sampled[0], exact1 + 1e-12) << dn;
        EXPECT_GE(one.coefficient()[0], exact1) << dn;
        for (int k = 0; k < 2; ++k) {
            EXPECT_LE(two.sampled[size_t(k)], exact2 + 1e-12) << dn;
            EXPECT_GE(two.coefficient()[size_t(k)], exact2) << dn;
        }
        // The covering radius itself: random points of the solid are within delta of a sample.
        std::mt19937 g(11);
        std::uniform_real_distribution<double> u(-1, 1);
        for (int k = 0; k < 300; ++k) {
            const Vector3d x(0.1 * u(g), 0.05 * u(g), 0.15 * u(g));
            EXPECT_LE(nearest(pts, x), delta) << dn << " " << x.transpose();
        }
        double dc = 0;
        const auto cyl = sim::sample_cylinder(0.04, 0.3, d, dc);
        sim::Coverage c;
        sim::accumulate(cyl, {Vector3d::Zero()}, dc, 0, c);
        EXPECT_LE(c.sampled[0], std::hypot(0.04, 0.15) + 1e-12) << dn;
        EXPECT_GE(c.coefficient()[0], std::hypot(0.04, 0.15)) << dn;
        for (int k = 0; k < 300; ++k) {
            const double th = 3.14159265358979 * u(g), rho = 0.04 * std::sqrt(std::abs(u(g)));
            const Vector3d x(rho * std::cos(th), rho * std::sin(th), 0.15 * u(g));
            EXPECT_LE(nearest(cyl, x), dc) << dn << " " << x.transpose();
        }
    }
}

// A real collision mesh: random points inside the Panda's link1 are within
// delta of a sample at coarse and default density.
// Verifies: REQ-CMP-004
TEST(Mesh, CoveringRadiusHoldsInsideARealMesh) {
    const sim::Mesh m = sim::load_mesh(src("tests/data/urdf/meshes/collision/link1.obj"));
    Vector3d lo = m.v[0], hi = m.v[0];
    for (const Vector3d& x : m.v) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    for (const char* dn : {"coarse", "default"}) {
        const sim::Density d = sim::density_named(dn);
        double delta = 0;
        const auto pts = sim::sample_mesh(m, d.mesh_surface, d.mesh_volume, delta);
        std::mt19937 g(5);
        std::uniform_real_distribution<double> u(0, 1);
        int tested = 0;
        for (int k = 0; k < 2000 && tested < 150; ++k) {
            const Vector3d x = lo + (hi - lo).cwiseProduct(Vector3d(u(g), u(g), u(g)));
            if (!sim::inside(m, x)) continue;
            ++tested;
            EXPECT_LE(nearest(pts, x), delta) << dn << " " << x.transpose();
        }
        EXPECT_GT(tested, 100);
    }
}

// Verifies: REQ-CMP-004
TEST(UrdfGeometry, LoadsPandaIiwaAndUr5WithTheirMeshesAndStaticBases) {
    const sim::Density d = sim::density_named("coarse");
    const sim::RobotGeometry panda = sim::load_robot_geometry(src("tests/data/urdf/panda.urdf"), "panda_link0", d);
    EXPECT_EQ(panda.links.size(), 10u);  // link1..7, hand, two fingers
    EXPECT_EQ(panda.static_links, std::vector<std::string>{"panda_link0"});
    EXPECT_EQ(panda.joints.size(), 8u);  // 7 revolute + one finger (the other mimics it)
    const sim::RobotGeometry iiwa = sim::load_robot_geometry(src("tests/data/urdf/kuka_iiwa.urdf"), "lbr_iiwa_link_0", d);
    EXPECT_EQ(iiwa.links.size(), 7u);
    // UR5: package://example-robot-data/robots/ur_description/meshes/... found by dropping leading components.
    const sim::RobotGeometry ur5 = sim::load_robot_geometry(src("tests/data/urdf/ur5.urdf"), "base_link", d);
    EXPECT_EQ(ur5.links.size(), 7u);  // shoulder .. wrist_3, ee_link's box
    EXPECT_TRUE(ur5.warnings.empty());
    for (const auto* g : {&panda, &iiwa, &ur5}) EXPECT_GT(g->samples, 1000u);
    try {
        sim::load_robot_geometry(src("tests/data/urdf/panda.urdf"), "no_such_link", d);
        ADD_FAILURE() << "no error";
    } catch (const robots::UrdfError& e) {
        EXPECT_NE(std::string(e.what()).find("base link 'no_such_link' not in the model"), std::string::npos);
    }
    // A mesh that is not there is named with the places tried.
    const fs::path u = scratch("lost_mesh.urdf");
    write(u, "<robot name='r'><link name='a'/><link name='b'><collision><geometry><mesh filename='package://p/m/x.stl'/>"
             "</geometry></collision></link><joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
             "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>");
    try {
        sim::load_robot_geometry(u.string(), "a", d);
        ADD_FAILURE() << "no error";
    } catch (const robots::UrdfError& e) {
        EXPECT_NE(std::string(e.what()).find("link 'b': mesh 'package://p/m/x.stl' not found (tried"), std::string::npos) << e.what();
    }
}

// The geometry's link poses put the keypoints where the kernel's chain does.
// Verifies: REQ-CMP-004
TEST(UrdfGeometry, KeypointsAgreeWithTheKernelChain) {
    for (const char* cell : {"examples/urdf/panda_cell.json", "examples/urdf/iiwa_cell.json", "examples/urdf/ur5_cell.json"}) {
        const config::CellConfig cc = config::load_cell_config(src(cell));
        ASSERT_TRUE(cc.urdf) << cell;
        const sim::RobotGeometry g = sim::load_robot_geometry(cc.urdf->file, cc.urdf->base_link, sim::density_named("coarse"));
        uint64_t s = 9;
        for (int k = 0; k < 50; ++k) {
            const std::vector<double> q = sim::draw_joints(g, s, k == 0);
            std::map<std::string, double> named;
            for (size_t j = 0; j < q.size(); ++j) named[g.joints[j]] = q[j];
            const std::vector<double> kq = cc.urdf->joint_values(named);
            ssm_vec3 kp[SSM_MAX_ROBOT_KEYPOINTS];
            ASSERT_EQ(ssm_chain_forward(cc.chain.get(), kq.data(), kq.size(), kp, SSM_MAX_ROBOT_KEYPOINTS), SSM_OK);
            const auto mine = sim::keypoint_positions(g.link_poses(q), cc.urdf->specs);
            for (size_t j = 0; j < mine.size(); ++j)
                EXPECT_LT((mine[j] - Vector3d(kp[j].x_m, kp[j].y_m, kp[j].z_m)).norm(), 1e-9) << cell << " " << cc.robot[j];
        }
    }
}

// A coarser sampling never gives less than a denser one's sampled maximum
// (coefficient = sampled + delta covers every body point at those poses),
// and the shipped cells' coefficients cover the coarse computation.
// Verifies: REQ-CMP-001, REQ-CMP-004
TEST(UrdfGeometry, CoarseCoefficientsBoundTheDenseSampledMaxima) {
    const config::CellConfig cc = config::load_cell_config(src("examples/urdf/ur5_cell.json"));
    const sim::RobotGeometry coarse = sim::load_robot_geometry(cc.urdf->file, cc.urdf->base_link, sim::density_named("coarse"));
    const sim::RobotGeometry dense = sim::load_robot_geometry(cc.urdf->file, cc.urdf->base_link, sim::density_named("default"));
    const sim::Coverage a = sim::urdf_coverage(coarse, cc.urdf->specs, 40, 1);
    const sim::Coverage b = sim::urdf_coverage(dense, cc.urdf->specs, 40, 1);
    ASSERT_EQ(a.names, b.names);
    for (size_t k = 0; k < a.names.size(); ++k) {
        EXPECT_GE(a.coefficient()[k], b.sampled[k]) << a.names[k];
        EXPECT_GE(b.coefficient()[k], a.sampled[k]) << a.names[k];
        EXPECT_GE(cc.kernel->r_compen_m[k], b.sampled[k]) << a.names[k];
    }
    EXPECT_LT(b.delta, a.delta);
}
