// Lifting 8 persons x 25 keypoints from a 640x480 depth frame (decode
// excluded): the per-keypoint window median (adapters/perception) beside a
// naive whole-image approach (deproject every pixel into a point cloud, as an
// aligned point-cloud stream does, then look the keypoints up), same run.
// SPDX-License-Identifier: Apache-2.0
#include <benchmark/benchmark.h>

#include <random>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/lift.hpp"

using namespace ssm::perception;

namespace {
struct Scene {
    Intrinsics in;
    DepthImage d;
    std::vector<Eigen::Vector2d> px;
    Scene() {
        in.width = 640; in.height = 480;
        in.fx = in.fy = 384.2; in.ppx = 319.5; in.ppy = 236.4;
        d.width = 640; d.height = 480;
        std::mt19937 g(7);
        std::uniform_int_distribution<int> raw(800, 3000), hole(0, 19);
        d.raw.resize(640 * 480);
        for (auto& r : d.raw) r = hole(g) == 0 ? 0 : uint16_t(raw(g));
        std::uniform_real_distribution<double> u(5, 634), v(5, 474);
        for (int k = 0; k < 8 * 25; ++k) px.emplace_back(u(g), v(g));
    }
};
}  // namespace

static void BM_LiftWindowMedian(benchmark::State& st) {
    Scene s;
    LiftParams p;
    for (auto _ : st) {
        int n = 0;
        for (const auto& q : s.px) {
            const auto z = keypoint_depth(s.d, 0.001, q.x(), q.y(), p);
            if (z) {
                const auto pt = deproject(s.in, q.x(), q.y(), *z);
                benchmark::DoNotOptimize(pt);
                ++n;
            }
        }
        benchmark::DoNotOptimize(n);
    }
    st.counters["keypoints"] = 200;
}

static void BM_LiftNaiveWholeImage(benchmark::State& st) {
    Scene s;
    std::vector<Eigen::Vector3f> cloud(640 * 480);
    for (auto _ : st) {
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u) {
                const float z = float(s.d.at(u, v) * 0.001);
                cloud[size_t(v * 640 + u)] = Eigen::Vector3f(float((u - s.in.ppx) / s.in.fx) * z, float((v - s.in.ppy) / s.in.fy) * z, z);
            }
        int n = 0;
        for (const auto& q : s.px) {
            const auto& pt = cloud[size_t(std::lround(q.y()) * 640 + std::lround(q.x()))];
            n += pt.z() > 0;
            benchmark::DoNotOptimize(pt);
        }
        benchmark::DoNotOptimize(n);
    }
    st.counters["keypoints"] = 200;
}

BENCHMARK(BM_LiftWindowMedian);
BENCHMARK(BM_LiftNaiveWholeImage);
BENCHMARK_MAIN();
