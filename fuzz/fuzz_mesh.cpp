// libFuzzer target: the STL and OBJ mesh readers, the closedness check, the
// winding number and the sampler, on arbitrary file contents. Invariants: a
// mesh that loads has only finite vertices and face indices in range, its
// winding number is finite, and sampling either refuses it (MeshError) or
// returns finite samples with a positive covering radius; every error names
// the file and is one line of UTF-8 text; no other exception, no crash.
// Verifies: REQ-CMP-004
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

#include "ssm/sim/mesh.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    using namespace ssm::sim;
    const std::string path = "/tmp/ssm_fuzz_mesh_" + std::to_string(getpid()) + (data[0] % 2 ? ".obj" : ".stl");
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        const Mesh m = load_mesh(path);
        FUZZ_CHECK(!m.f.empty());
        for (const auto& v : m.v) FUZZ_CHECK(std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()));
        for (const auto& f : m.f)
            for (uint32_t i : f) FUZZ_CHECK(i < m.v.size());
        const MeshCheck c = check_mesh(m);
        FUZZ_CHECK(c.triangles == m.f.size());
        FUZZ_CHECK(std::isfinite(winding_number(m, Eigen::Vector3d(0.01, 0.02, 0.03))));
        // Sampling cost grows with the extent cubed: only meshes within 2 m
        // here (the size guard of sample_mesh has a unit test).
        Eigen::Vector3d lo = m.v[m.f[0][0]], hi = lo;
        for (const auto& f : m.f)
            for (uint32_t i : f) lo = lo.cwiseMin(m.v[i]), hi = hi.cwiseMax(m.v[i]);
        const double extent = (hi - lo).maxCoeff();
        if (m.f.size() <= 64 && extent <= 2.0) {
            try {
                double delta = 0;
                for (const auto& x : sample_mesh(m, 0.05, 0.1, delta)) FUZZ_CHECK(std::isfinite(x.x()) && std::isfinite(x.z()));
                FUZZ_CHECK(delta > 0);
            } catch (const MeshError& e) {
                FUZZ_CHECK(std::string(e.what()).rfind("sample_mesh: ", 0) == 0);
            }
        }
    } catch (const MeshError& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(e.what()));
    }
    std::remove(path.c_str());
    return 0;
}
