// libFuzzer target: the OpenPose and COCO-17 readers and every intrinsics
// loader, on arbitrary file contents. Invariants: each either returns a
// usable result (intrinsics with fx, fy > 0 and a size; keypoints with
// confidences in [0, 1]) or throws its own error type naming the file, as
// one line of UTF-8 text; no other exception, no crash.
// Verifies: REQ-PER-001, REQ-PER-002
// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/openpose.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    using namespace ssm::perception;
    static const char* kExt[] = {".json", ".json", ".json", ".json", ".json", ".yaml", ".ini", ".yml"};
    const int which = data[0] % 8;
    const std::string path = "/tmp/ssm_fuzz_perception_" + std::to_string(getpid()) + kExt[which];
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        if (which < 3) {
            const PoseModel m = which == 0 ? PoseModel::Body25 : which == 1 ? PoseModel::Coco18 : PoseModel::Body25B;
            const Frame2D f = read_openpose(path, m);
            for (const auto& p : f.people) {
                FUZZ_CHECK(p.kp.size() == pose_model_names(m).size());
                for (const auto& k : p.kp) FUZZ_CHECK(k.confidence >= 0 && k.confidence <= 1);
            }
        } else if (which == 3) {
            for (const auto& f : read_coco17(path))
                for (const auto& p : f.people) FUZZ_CHECK(p.kp.size() == 17);
        } else {
            const Intrinsics in = which == 4 ? load_rs2_json(path) : which == 7 ? load_opencv_filestorage(path) : load_ros_camera_info(path);
            FUZZ_CHECK(in.fx > 0 && in.fy > 0 && in.width > 0 && in.height > 0 && std::isfinite(in.ppx));
        }
    } catch (const PoseError& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(e.what()));
    } catch (const CameraError& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(e.what()));
    }
    std::remove(path.c_str());
    return 0;
}
