// libFuzzer target: the strict URDF loader (spec/urdf.md) on arbitrary file
// contents. Invariants: an accepted model is a tree (one root, every other
// link with exactly one parent joint whose child it is), every mimic joint
// names another existing joint, and every collision element has geometry of
// one of the four URDF shapes with positive finite sizes; a refusal is a
// UrdfError naming the file, one line of UTF-8 text. No other exception, no crash, nothing printed
// by liburdfdom.
// Verifies: REQ-ROB-007
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>
#include <urdf_model/model.h>

#include "ssm/robots/urdf_model.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {
bool positive(double x) { return std::isfinite(x) && x > 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = "/tmp/ssm_fuzz_urdf_" + std::to_string(getpid()) + ".urdf";
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const urdf::ModelInterfaceSharedPtr m = ssm::robots::load_urdf(path);
        FUZZ_CHECK(m != nullptr);
        std::vector<urdf::LinkSharedPtr> links;
        m->getLinks(links);
        size_t roots = 0;
        for (const auto& l : links) {
            if (!l->parent_joint) {
                ++roots;
            } else {
                FUZZ_CHECK(l->parent_joint->child_link_name == l->name);
                FUZZ_CHECK(m->getLink(l->parent_joint->parent_link_name) != nullptr);
            }
            for (const auto& c : l->collision_array) {
                FUZZ_CHECK(c && c->geometry);
                switch (c->geometry->type) {
                    case urdf::Geometry::SPHERE: FUZZ_CHECK(positive(static_cast<const urdf::Sphere&>(*c->geometry).radius)); break;
                    case urdf::Geometry::BOX: {
                        const auto& d = static_cast<const urdf::Box&>(*c->geometry).dim;
                        FUZZ_CHECK(positive(d.x) && positive(d.y) && positive(d.z));
                        break;
                    }
                    case urdf::Geometry::CYLINDER: {
                        const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
                        FUZZ_CHECK(positive(y.radius) && positive(y.length));
                        break;
                    }
                    case urdf::Geometry::MESH: {
                        const auto& s = static_cast<const urdf::Mesh&>(*c->geometry).scale;
                        FUZZ_CHECK(positive(s.x) && positive(s.y) && positive(s.z));
                        break;
                    }
                    default: FUZZ_CHECK(false);
                }
            }
        }
        FUZZ_CHECK(roots == 1);
        for (const auto& [name, j] : m->joints_)
            if (j->mimic) FUZZ_CHECK(j->mimic->joint_name != name && m->getJoint(j->mimic->joint_name) != nullptr);
    } catch (const ssm::robots::UrdfError& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(e.what()));
    }
    std::remove(path.c_str());
    return 0;
}
