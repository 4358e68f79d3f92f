// `ssm calibrate PAIRS [--out CALIBRATION.json]`
// Implements: REQ-PER-004
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "ssm/perception/lift.hpp"

namespace ssm::cli {

const CommandSpec& calibrate_spec() {
    static const CommandSpec spec{
        "calibrate",
        "PAIRS",
        "Fits the camera-to-robot transform (robot = R camera + t) from point pairs: the\n"
        "same points (a marker on the end effector at N >= 3 non-collinear poses, 10+ in\n"
        "practice) measured in the camera and computed by forward kinematics. Rigid\n"
        "Kabsch/Umeyama, no scale. PAIRS: JSON [{\"camera\": [x,y,z], \"robot\": [x,y,z]}, ...]\n"
        "or CSV with a header and the columns cx,cy,cz,rx,ry,rz (m).\n"
        "Prints R, t, the RMS and the largest residual.\n"
        "",
        {{"out", "FILE",
          "write the calibration file ({\"rotation\": [9, row-major],\n"
          "\"translation_m\": [3]}) read by the perception adapter"}}};
    return spec;
}

int cmd_calibrate(int argc, char** argv, std::ostream& out, std::ostream& err) {
    const Args a = parse_args(argc, argv, 2, calibrate_spec());
    if (a.help) {
        out << help_text(calibrate_spec());
        return 0;
    }
    if (a.positional.size() != 1)
        throw UsageError("expected exactly one PAIRS argument (see --help)");
    std::vector<Eigen::Vector3d> cam, rob;
    perception::Fit f;
    try {
        perception::load_pairs(a.positional[0], cam, rob);
        f = perception::fit_rigid(cam, rob);
    } catch (const perception::CalibrationError& e) {
        err << "ssm calibrate: " << e.what() << "\n";
        return 1;
    }
    char b[200];
    out << "pairs: " << cam.size() << "\nR =\n";
    for (int r = 0; r < 3; ++r) {
        std::snprintf(b, sizeof b, "  %12.9f %12.9f %12.9f\n", f.transform.R(r, 0), f.transform.R(r, 1),
                      f.transform.R(r, 2));
        out << b;
    }
    std::snprintf(b, sizeof b, "t = %.6f %.6f %.6f m\nrms residual %.6f m, max residual %.6f m\n", f.transform.t(0),
                  f.transform.t(1), f.transform.t(2), f.rms_m, f.max_m);
    out << b;
    if (auto o = a.get("out")) {
        perception::save_calibration(*o, f.transform, f.rms_m, f.max_m, cam.size());
        out << "written: " << *o << "\n";
    }
    return 0;
}

}  // namespace ssm::cli
