// Implements: REQ-PER-003, REQ-PER-004, REQ-PER-009, REQ-PER-013, REQ-INP-001, REQ-INP-002, REQ-INP-003
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/lift.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"
#include "ssm/perception/png.hpp"
#include <sstream>

namespace ssm::perception {

namespace {
// What a PNG holds, from its IHDR chunk (bit depth and colour type).
std::string png_kind(const std::string& bytes) {
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 33 || bytes.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0 ||
        bytes.compare(12, 4, "IHDR") != 0)
        return "";
    const int depth = static_cast<unsigned char>(bytes[24]), colour = static_cast<unsigned char>(bytes[25]);
    const char* what = colour == 0   ? "grey"
                       : colour == 2 ? "RGB"
                       : colour == 3 ? "palette"
                       : colour == 4 ? "grey+alpha"
                       : colour == 6 ? "RGBA"
                                     : "unknown colour type";
    return std::to_string(depth) + "-bit " + what;
}
}  // namespace

// Only a single-channel 16-bit PNG is metric depth (REQ-PER-009): a decoder
// that converts (as OpenCV's would) turns a 16-bit RGB or grey+alpha image
// into a plausible grey one. The header is checked first, then libpng
// decodes it exactly (png.cpp refuses any other kind too).
DepthImage load_depth_png(const std::string& path) {
    std::string bytes;
    try {
        bytes = ssm::json::read_file(path, std::size_t(256) << 20);
    } catch (const ssm::json::InputError& e) {
        throw CameraError(e.what());
    }
    const std::string kind = png_kind(bytes);
    if (kind.empty())
        throw CameraError(path + ": not a PNG image");
    if (kind != "16-bit grey")
        throw CameraError(path + ": " + (kind[0] == '8' ? "an " : "a ") + kind +
                          " PNG, not a 16-bit single-channel depth image (a colourised or 8-bit "
                          "depth image is not metric)");
    const cv::Mat m = decode_png(bytes, true);
    if (m.empty())
        throw CameraError(path + ": cannot decode the PNG");
    if (m.type() != CV_16UC1)
        throw CameraError(path + ": not a 16-bit single-channel depth image");
    DepthImage d;
    d.width = m.cols;
    d.height = m.rows;
    d.raw.assign(m.begin<uint16_t>(), m.end<uint16_t>());
    return d;
}

bool in_image(const DepthImage& d, double u, double v) {
    if (!std::isfinite(u) || !std::isfinite(v) || std::fabs(u) > 1e9 || std::fabs(v) > 1e9)
        return false;
    const long cu = std::lround(u), cv_ = std::lround(v);
    return cu >= 0 && cv_ >= 0 && cu < d.width && cv_ < d.height;
}

// Implements: REQ-PER-013
RobotPixels::RobotPixels(const Intrinsics& in, const CameraToRobot& pose, const std::vector<RobotCapsule>& robot,
                         double margin_m)
    : in_(in), pose_(pose), robot_(robot) {
    for (RobotCapsule& c : robot_)
        c.r += margin_m;
}

bool RobotPixels::at(int u, int v, uint16_t raw) const {
    if (raw == 0)
        return false;
    const auto pc = deproject(in_, u, v, raw * in_.depth_scale);
    if (!pc)
        return false;
    const Eigen::Vector3d q = pose_.apply(*pc);
    for (const RobotCapsule& c : robot_) {
        const Eigen::Vector3d ab = c.b - c.a;
        const double len2 = ab.squaredNorm();
        const double s = len2 > 0 ? std::clamp((q - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        if ((q - (c.a + s * ab)).squaredNorm() <= c.r * c.r)
            return true;
    }
    return false;
}

std::optional<double> keypoint_depth(const DepthImage& d, double scale, double u, double v, const LiftParams& p) {
    return keypoint_depth(d, scale, u, v, p, nullptr, nullptr);
}

namespace {
// The valid depths of a keypoint's window (m) into buf, leaving out robot
// pixels; whether it held one, and whether its centre pixel is one.
struct Window {
    int n = 0;
    bool robot_seen = false, centre_robot = false;
};
Window window_depths(const DepthImage& d, double scale, int cu, int cv_, const LiftParams& p, const RobotPixels* robot,
                     double* buf) {
    Window wd;
    const int w = std::clamp(p.window, 0, 32);
    for (int y = std::max(0, cv_ - w); y <= std::min(d.height - 1, cv_ + w); ++y)
        for (int x = std::max(0, cu - w); x <= std::min(d.width - 1, cu + w); ++x) {
            const uint16_t r = d.at(x, y);
            const double z = r * scale;
            if (robot != nullptr && robot->at(x, y, r)) {  // the robot's: never a human keypoint's depth
                wd.robot_seen = true;
                wd.centre_robot = wd.centre_robot || (x == cu && y == cv_);
                continue;
            }
            if (r != 0 && z >= p.min_depth_m && z <= p.max_depth_m)
                buf[wd.n++] = z;
        }
    return wd;
}
// The nearest surface of the sorted depths: the first run of at least
// min_valid agreeing within max_spread, from the camera outwards.
void nearest_surface(const double* buf, int n, const LiftParams& p, int& lo, int& hi) {
    for (int i = 0, j = 0; lo < 0 && i + p.min_valid <= n; ++i) {
        if (j < i)
            j = i;
        while (j < n && buf[j] - buf[i] <= p.max_spread_m)
            ++j;
        if (j - i >= p.min_valid) {
            lo = i;
            hi = j;
        }
    }
}
}  // namespace

std::optional<double> keypoint_depth(const DepthImage& d, double scale, double u, double v, const LiftParams& p,
                                     const RobotPixels* robot, bool* on_robot) {
    if (!in_image(d, u, v))
        return std::nullopt;
    const int cu = int(std::lround(u)), cv_ = int(std::lround(v));
    double buf[(2 * 32 + 1) * (2 * 32 + 1)];
    const Window wd = window_depths(d, scale, cu, cv_, p, robot, buf);
    const int n = wd.n;
    auto robot_there = [&]() -> std::optional<double> {
        if (on_robot != nullptr)
            *on_robot = true;
        return std::nullopt;
    };
    if (wd.centre_robot)
        return robot_there();
    if (n < p.min_valid || n == 0)
        return wd.robot_seen ? robot_there() : std::nullopt;
    // The surface under the keypoint: the valid pixels within max_spread of
    // the centre pixel, when there are at least min_valid of them. Else (the
    // centre is a hole, a glint or just off the silhouette) the nearest
    // surface: the first run of at least min_valid depths agreeing within
    // max_spread, scanning from the camera outwards (a keypoint lies on the
    // body, in front of whatever is behind it). Its median. A keypoint lifted
    // onto the wrong surface is caught by lift_frame's skeleton check.
    std::sort(buf, buf + n);
    int lo = -1, hi = -1;
    const uint16_t rc = d.at(cu, cv_);
    const double zc = rc * scale;
    if (rc != 0 && zc >= p.min_depth_m && zc <= p.max_depth_m) {
        lo = int(std::lower_bound(buf, buf + n, zc - p.max_spread_m) - buf);
        hi = int(std::upper_bound(buf, buf + n, zc + p.max_spread_m) - buf);
        if (hi - lo < p.min_valid)
            lo = hi = -1;
    }
    // Beside the robot only the centre's own surface is taken: the nearest
    // other surface could be the one behind the person.
    if (lo < 0 && wd.robot_seen)
        return robot_there();
    nearest_surface(buf, n, p, lo, hi);
    if (lo < 0)
        return std::nullopt;
    const double z = buf[lo + (hi - lo) / 2];
    return z > 0 ? std::optional<double>(z) : std::nullopt;
}

// The strict reader (REQ-INP-001, REQ-INP-002): the keys save_calibration
// writes and nothing else; every element a finite number.
CameraToRobot load_calibration(const std::string& path) {
    CameraToRobot c;
    try {
        const nlohmann::json j = ssm::json::parse_file(path);
        ssm::json::Obj o(path, j, "");
        const nlohmann::json& r = o.array("rotation");
        if (r.size() != 9)
            o.fail("rotation", ssm::json::show(r), "must be 9 numbers (row-major 3x3)");
        const nlohmann::json& t = o.array("translation_m");
        if (t.size() != 3)
            o.fail("translation_m", ssm::json::show(t), "must be 3 numbers");
        for (int k = 0; k < 9; ++k)
            c.R(k / 3, k % 3) = ssm::json::number_at(path, "/rotation/" + std::to_string(k), r[k]);
        for (int k = 0; k < 3; ++k)
            c.t(k) = ssm::json::number_at(path, "/translation_m/" + std::to_string(k), t[k]);
        if (o.has("fit")) {  // the fit record of ssm calibrate: informative, but read strictly too
            ssm::json::Obj fit = o.object("fit");
            (void)fit.integer("pairs", 0, INT64_MAX);
            (void)fit.number("rms_m");
            (void)fit.number("max_m");
            (void)fit.string("method");
            fit.finish();
        }
        o.finish();
    } catch (const ssm::json::InputError& e) {
        throw CalibrationError(e.what());
    }
    if ((c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        std::fabs(c.R.determinant() - 1.0) > 1e-6)
        throw CalibrationError(path + ": /rotation: not an orthonormal right-handed rotation");
    return c;
}

void save_calibration(const std::string& path, const CameraToRobot& c, double rms, double mx, size_t pairs) {
    nlohmann::json j;
    j["rotation"] = nlohmann::json::array();
    for (int k = 0; k < 9; ++k)
        j["rotation"].push_back(c.R(k / 3, k % 3));
    j["translation_m"] = {c.t(0), c.t(1), c.t(2)};
    j["fit"] = {{"pairs", pairs}, {"rms_m", rms}, {"max_m", mx}, {"method", "rigid Kabsch/Umeyama (no scale)"}};
    ssm::output::write_file(path, j.dump(1) + "\n");  // whole or not at all (REQ-OUT-001)
}

Fit fit_rigid(const std::vector<Eigen::Vector3d>& cam, const std::vector<Eigen::Vector3d>& rob) {
    if (cam.size() != rob.size())
        throw CalibrationError("calibration: " + std::to_string(cam.size()) + " camera points but " +
                               std::to_string(rob.size()) + " robot points");
    if (cam.size() < 3)
        throw CalibrationError("calibration: " + std::to_string(cam.size()) +
                               " point pairs: at least 3 non-collinear pairs are needed");
    Eigen::Matrix3Xd src(3, cam.size()), dst(3, rob.size());
    for (size_t k = 0; k < cam.size(); ++k) {
        if (!cam[k].allFinite() || !rob[k].allFinite())
            throw CalibrationError("calibration: pair " + std::to_string(k) + ": not finite");
        src.col(Eigen::Index(k)) = cam[k];
        dst.col(Eigen::Index(k)) = rob[k];
    }
    // Kabsch (no scale): the rotation from the SVD of the 3x3 cross-covariance
    // of the centred points, with the reflection removed.
    const Eigen::Vector3d cs = src.rowwise().mean(), cd = dst.rowwise().mean();
    const Eigen::Matrix3Xd a = src.colwise() - cs, b = dst.colwise() - cd;
    // Collinear camera points: the second singular value of the centred set
    // (the square root of its scatter's second eigenvalue) vanishes.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> scatter(a * a.transpose(), Eigen::EigenvaluesOnly);
    const Eigen::Vector3d ev = scatter.eigenvalues().cwiseMax(0.0);  // ascending
    const double s0 = std::sqrt(ev(2)), s1 = std::sqrt(ev(1));
    if (!(s0 > 1e-9) || s1 / s0 < 1e-6)
        throw CalibrationError("calibration: the camera points are (nearly) collinear: no unique rotation");
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b * a.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0)
        D(2, 2) = -1;
    const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
    Fit f;
    f.transform.R = R;
    f.transform.t = cd - R * cs;
    double sum = 0;
    for (size_t k = 0; k < cam.size(); ++k) {
        const double e = (f.transform.apply(cam[k]) - rob[k]).norm();
        sum += e * e;
        f.max_m = std::max(f.max_m, e);
    }
    f.rms_m = std::sqrt(sum / double(cam.size()));
    return f;
}

namespace {
// CSV: a header line, then cx,cy,cz,rx,ry,rz per pair.
void pairs_from_csv(const std::string& text, const std::string& path, std::vector<Eigen::Vector3d>& cam,
                    std::vector<Eigen::Vector3d>& rob) {
    std::stringstream in(text);
    std::string line;
    size_t lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        const std::string where = path + ":" + std::to_string(lineno);
        const std::vector<std::string> cells = ssm::json::csv_cells(line);
        if (lineno == 1) {
            // The header: a pair written there would be dropped unread.
            if (std::all_of(cells.begin(), cells.end(), [](const std::string& c) { return ssm::json::decimal(c); }))
                throw CalibrationError(where + ": reads as numbers: the first line is a header (cx,cy,cz,rx,ry,rz)");
            continue;
        }
        if (line.find_first_not_of(" \r") == std::string::npos)
            continue;
        std::vector<double> v;
        for (const std::string& t : cells) {
            const std::optional<double> x = ssm::json::decimal(t);  // the whole cell, or refused (REQ-INP-005)
            if (!x)
                throw CalibrationError(where + ": '" + ssm::json::show_text(t) + "' is not a number");
            v.push_back(*x);
        }
        if (v.size() != 6)
            throw CalibrationError(where + ": needs 6 numbers cx,cy,cz,rx,ry,rz");
        cam.emplace_back(v[0], v[1], v[2]);
        rob.emplace_back(v[3], v[4], v[5]);
    }
}
}  // namespace

void load_pairs(const std::string& path, std::vector<Eigen::Vector3d>& cam, std::vector<Eigen::Vector3d>& rob) {
    std::string text;
    try {
        text = ssm::json::read_file(path);
    } catch (const ssm::json::InputError& e) {
        throw CalibrationError(e.what());
    }
    cam.clear();
    rob.clear();
    if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0) {
        pairs_from_csv(text, path, cam, rob);
        return;
    }
    try {
        const nlohmann::json j = ssm::json::parse(text, path);
        std::string base;
        const nlohmann::json* list = &j;
        if (j.is_object()) {
            ssm::json::Obj top(path, j, "");
            list = &top.array("pairs");
            top.finish();
            base = "/pairs";
        }
        if (!list->is_array())
            throw CalibrationError(path + ": must be a list of {\"camera\": [x,y,z], \"robot\": [x,y,z]}");
        for (size_t k = 0; k < list->size(); ++k) {
            const std::string at = base + "/" + std::to_string(k);
            ssm::json::Obj e(path, (*list)[k], at);
            Eigen::Vector3d v[2];
            int n = 0;
            for (const char* side : {"camera", "robot"}) {
                const nlohmann::json& a = e.array(side);
                if (a.size() != 3)
                    e.fail(side, ssm::json::show(a), "must be [x, y, z] (m)");
                for (int c = 0; c < 3; ++c)
                    v[n](c) = ssm::json::number_at(path, at + "/" + side + "/" + std::to_string(c), a[size_t(c)]);
                ++n;
            }
            e.finish();
            cam.push_back(v[0]);
            rob.push_back(v[1]);
        }
    } catch (const ssm::json::InputError& e) {
        throw CalibrationError(e.what());
    }
}

}  // namespace ssm::perception
