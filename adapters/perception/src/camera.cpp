// Implements: REQ-PER-002
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/camera.hpp"

#include "ssm/json/strict.hpp"

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <map>
#include <sstream>
#include <vector>

namespace ssm::perception {
namespace {

constexpr double kEps = 2.220446049250313e-16;

Eigen::Vector2d distort(const Intrinsics& in, double x, double y) {
    const auto& k = in.coeffs;
    switch (in.model) {
        case Distortion::None:
            return {x, y};
        case Distortion::ModifiedBrownConrady:
        case Distortion::InverseBrownConrady: {  // tangential terms from the radially scaled point
            const double r2 = x * x + y * y;
            const double f = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
            const double xf = x * f, yf = y * f;
            return {xf + 2 * k[2] * xf * yf + k[3] * (r2 + 2 * xf * xf),
                    yf + 2 * k[3] * xf * yf + k[2] * (r2 + 2 * yf * yf)};
        }
        case Distortion::BrownConrady: {  // tangential terms from the undistorted point
            const double r2 = x * x + y * y;
            const double f = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
            return {x * f + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
                    y * f + 2 * k[3] * x * y + k[2] * (r2 + 2 * y * y)};
        }
        case Distortion::FTheta: {
            const double r = std::max(std::sqrt(x * x + y * y), kEps);
            const double rd = 1.0 / k[0] * std::atan(2 * r * std::tan(k[0] / 2.0));
            return {x * rd / r, y * rd / r};
        }
        case Distortion::KannalaBrandt4: {
            const double r = std::max(std::sqrt(x * x + y * y), kEps);
            const double th = std::atan(r), t2 = th * th;
            const double rd = th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
            return {x * rd / r, y * rd / r};
        }
    }
    return {x, y};
}

}  // namespace

Distortion distortion_from_name(const std::string& n) {
    if (n == "none" || n == "RS2_DISTORTION_NONE")
        return Distortion::None;
    if (n == "modified_brown_conrady" || n == "RS2_DISTORTION_MODIFIED_BROWN_CONRADY")
        return Distortion::ModifiedBrownConrady;
    if (n == "inverse_brown_conrady" || n == "RS2_DISTORTION_INVERSE_BROWN_CONRADY")
        return Distortion::InverseBrownConrady;
    if (n == "ftheta" || n == "RS2_DISTORTION_FTHETA")
        return Distortion::FTheta;
    if (n == "brown_conrady" || n == "plumb_bob" || n == "RS2_DISTORTION_BROWN_CONRADY")
        return Distortion::BrownConrady;
    if (n == "kannala_brandt4" || n == "equidistant" || n == "RS2_DISTORTION_KANNALA_BRANDT4")
        return Distortion::KannalaBrandt4;
    throw CameraError("unknown distortion model '" + ssm::json::show_text(n) +
                      "' (none, modified_brown_conrady, inverse_brown_conrady, ftheta, brown_conrady/plumb_bob, "
                      "kannala_brandt4/equidistant)");
}

std::string distortion_name(Distortion d) {
    switch (d) {
        case Distortion::None:
            return "none";
        case Distortion::ModifiedBrownConrady:
            return "modified_brown_conrady";
        case Distortion::InverseBrownConrady:
            return "inverse_brown_conrady";
        case Distortion::FTheta:
            return "ftheta";
        case Distortion::BrownConrady:
            return "brown_conrady";
        case Distortion::KannalaBrandt4:
            return "kannala_brandt4";
    }
    return "?";
}

std::optional<Eigen::Vector2d> project(const Intrinsics& in, const Eigen::Vector3d& p) {
    if (!(p.z() > 0) || !p.allFinite())
        return std::nullopt;
    const Eigen::Vector2d d = distort(in, p.x() / p.z(), p.y() / p.z());
    if (!d.allFinite())
        return std::nullopt;
    return Eigen::Vector2d(d.x() * in.fx + in.ppx, d.y() * in.fy + in.ppy);
}

namespace {
// Brown-Conrady family: undistorts (x, y) in place by fixed-point iteration
// from the distorted normalised point (xo, yo); false when it diverges or
// does not reproduce the point.
bool undistort_brown(const Intrinsics& in, double xo, double yo, double& x, double& y) {
    const auto& k = in.coeffs;
    bool converged = false;
    for (int it = 0; it < 200; ++it) {
        const double r2 = x * x + y * y;
        const double icdist = 1.0 / (1 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2);
        double dx, dy;
        if (in.model == Distortion::BrownConrady) {
            dx = 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
            dy = 2 * k[3] * x * y + k[2] * (r2 + 2 * y * y);
        } else {
            const double xq = x / icdist, yq = y / icdist;
            dx = 2 * k[2] * xq * yq + k[3] * (r2 + 2 * xq * xq);
            dy = 2 * k[3] * xq * yq + k[2] * (r2 + 2 * yq * yq);
        }
        const double nx = (xo - dx) * icdist, ny = (yo - dy) * icdist;
        const double change = std::fabs(nx - x) + std::fabs(ny - y);
        x = nx;
        y = ny;
        if (!std::isfinite(x) || !std::isfinite(y))
            return false;
        if (change < 1e-16) {
            converged = true;
            break;
        }
    }
    const Eigen::Vector2d back = distort(in, x, y);
    if (!converged && (std::fabs(back.x() - xo) + std::fabs(back.y() - yo)) > 1e-12)
        return false;
    return true;
}

// Kannala-Brandt 4: Newton on theta; false outside the forward hemisphere.
bool undistort_kb4(const Intrinsics& in, double& x, double& y) {
    const auto& k = in.coeffs;
    const double rd = std::max(std::sqrt(x * x + y * y), kEps);
    double th = rd;
    for (int it = 0; it < 50; ++it) {  // Newton on theta (1 + k1 t^2 + ...) = rd
        const double t2 = th * th;
        const double f = th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - rd;
        const double df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
        if (df == 0)
            return false;
        const double step = f / df;
        th -= step;
        if (std::fabs(step) < 1e-16)
            break;
    }
    if (!(th >= 0 && th < M_PI / 2))
        return false;
    const double r = std::tan(th);
    x *= r / rd;
    y *= r / rd;
    return true;
}
}  // namespace

std::optional<Eigen::Vector3d> deproject(const Intrinsics& in, double u, double v, double z) {
    if (!(z > 0) || !std::isfinite(u) || !std::isfinite(v) || !std::isfinite(z))
        return std::nullopt;
    const double xo = (u - in.ppx) / in.fx, yo = (v - in.ppy) / in.fy;
    double x = xo, y = yo;
    const auto& k = in.coeffs;
    switch (in.model) {
        case Distortion::None:
            break;
        case Distortion::ModifiedBrownConrady:
        case Distortion::InverseBrownConrady:
        case Distortion::BrownConrady:
            if (!undistort_brown(in, xo, yo, x, y))
                return std::nullopt;
            break;
        case Distortion::FTheta: {
            const double rd = std::max(std::sqrt(x * x + y * y), kEps);
            if (!(k[0] * rd < M_PI / 2))
                return std::nullopt;
            const double r = std::tan(k[0] * rd) / (2 * std::tan(k[0] / 2.0));  // exact inverse of the projection
            x *= r / rd;
            y *= r / rd;
            break;
        }
        case Distortion::KannalaBrandt4:
            if (!undistort_kb4(in, x, y))
                return std::nullopt;
            break;
    }
    return Eigen::Vector3d(z * x, z * y, z);
}

namespace {

void check(const Intrinsics& in, const std::string& path) {
    auto bad = [&](const std::string& f, double v) {
        throw CameraError(path + ": " + f + ": " + std::to_string(v) + ": must be finite and > 0");
    };
    if (in.width <= 0)
        bad("width", in.width);
    if (in.height <= 0)
        bad("height", in.height);
    if (!(in.fx > 0) || !std::isfinite(in.fx))
        bad("fx", in.fx);
    if (!(in.fy > 0) || !std::isfinite(in.fy))
        bad("fy", in.fy);
    if (!std::isfinite(in.ppx) || !std::isfinite(in.ppy))
        throw CameraError(path + ": ppx/ppy: must be finite");
    for (double c : in.coeffs)
        if (!std::isfinite(c))
            throw CameraError(path + ": coeffs: must be finite");
    if (in.model == Distortion::FTheta && !(in.coeffs[0] > 0))
        throw CameraError(path + ": coeffs[0]: F-theta needs w > 0");
    if (!(in.depth_scale > 0))
        bad("depth_scale", in.depth_scale);
}

// An image dimension: a whole number in [1, 100000] (checked before any cast).
int dimension(double v, const std::string& path, const char* field) {
    if (!(v >= 1 && v <= 100000) || v != std::floor(v))
        throw CameraError(path + ": " + field + ": " + std::to_string(v) +
                          ": must be a whole number of pixels in [1, 100000]");
    return int(v);
}

// Through the strict reader's file rules: regular files only, bounded size.
std::string slurp(const std::string& path) {
    try {
        return ssm::json::read_file(path);
    } catch (const ssm::json::InputError& e) {
        throw CameraError(e.what());
    }
}

// The numbers of a camera file's list, each item the whole of a decimal
// (REQ-INP-005), or refused naming the item (`where`): `sep` ',' for a YAML
// flow list (the items between commas, white space around them trimmed; an
// empty list has none), ' ' for the INI format's white-space separated values.
std::vector<double> numbers_in(const std::string& s, char sep, const std::string& where) {
    std::vector<std::string> items;
    const char* space = " \t\r\n";
    if (sep == ' ') {
        std::stringstream ss(s);
        std::string tok;
        while (ss >> tok)
            items.push_back(tok);
    } else if (s.find_first_not_of(space) != std::string::npos) {
        size_t from = 0;
        for (size_t at = s.find(sep); from != std::string::npos; at = s.find(sep, from)) {
            const std::string item = s.substr(from, at == std::string::npos ? std::string::npos : at - from);
            const size_t b = item.find_first_not_of(space), e = item.find_last_not_of(space);
            items.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
            from = at == std::string::npos ? at : at + 1;
        }
    }
    std::vector<double> out;
    for (const std::string& item : items) {
        const std::optional<double> v = ssm::json::decimal(item);
        if (!v)
            throw CameraError(where + ": '" + ssm::json::show_text(item) + "' is not a number");
        out.push_back(*v);
    }
    return out;
}

void from_k(Intrinsics& in, const std::vector<double>& K, const std::string& path, const std::string& field) {
    if (K.size() != 9)
        throw CameraError(path + ": " + field + ": " + std::to_string(K.size()) + " numbers, a 3x3 matrix needs 9");
    in.fx = K[0];
    in.ppx = K[2];
    in.fy = K[4];
    in.ppy = K[5];
}

void from_d(Intrinsics& in, const std::vector<double>& D, const std::string& path, const std::string& field) {
    if (D.size() > 5)
        throw CameraError(path + ": " + field + ": " + std::to_string(D.size()) + " coefficients, at most 5 supported");
    in.coeffs = {0, 0, 0, 0, 0};
    for (size_t k = 0; k < D.size(); ++k)
        in.coeffs[k] = D[k];
    bool any = false;
    for (double c : D)
        any = any || c != 0.0;
    if (in.model == Distortion::None && any)
        in.model = Distortion::BrownConrady;
}

// An OpenCV error text as one line (spec/inputs.md rule 7): OpenCV ends it with
// a line break and may hold more.
std::string one_line(std::string m) {
    for (char& c : m)
        c = c == '\n' || c == '\r' ? ' ' : c;
    while (!m.empty() && m.back() == ' ')
        m.pop_back();
    return m;
}

}  // namespace

Intrinsics load_opencv_filestorage_unchecked(const std::string& path);

Intrinsics load_rs2_json(const std::string& path) {
    Intrinsics in;
    try {
        const nlohmann::json j = ssm::json::parse_file(path);
        ssm::json::Obj o(path, j, "");
        const double w = o.number("width"), h = o.number("height");
        in.width = dimension(w, path, "/width");
        in.height = dimension(h, path, "/height");
        in.ppx = o.number("ppx");
        in.ppy = o.number("ppy");
        in.fx = o.number("fx");
        in.fy = o.number("fy");
        const std::string model = o.string("model");
        try {
            in.model = distortion_from_name(model);
        } catch (const CameraError& e) {
            throw CameraError(path + ": /model: " + e.what());
        }
        const nlohmann::json& c = o.array("coeffs");
        if (c.size() != 5)
            o.fail("coeffs", ssm::json::show(c), "must be a list of 5 numbers");
        for (size_t k = 0; k < 5; ++k)
            in.coeffs[k] = ssm::json::number_at(path, "/coeffs/" + std::to_string(k), c[k]);
        in.depth_scale = o.number_or("depth_scale", in.depth_scale);
        o.finish();
    } catch (const ssm::json::InputError& e) {
        throw CameraError(e.what());
    }
    check(in, path);
    return in;
}

Intrinsics load_opencv_filestorage(const std::string& path) {
    try {
        return load_opencv_filestorage_unchecked(path);
    } catch (const cv::Exception& e) {
        throw CameraError(path + ": not OpenCV FileStorage: " + one_line(e.msg));
    }
}

namespace {
// An OpenCV matrix node (`!!opencv-matrix`: integer rows and cols, a data list
// of rows x cols numbers) of at most `max_elems` elements, checked before
// OpenCV reads it: OpenCV would size the matrix from rows and cols as written
// (a malformed rows once asked for 48 GB).
void check_small_matrix(const cv::FileNode& n, int max_elems, const std::string& path, const char* what) {
    if (!n.isMap())
        throw CameraError(path + ": " + what + ": must be an opencv-matrix (rows, cols, dt, data)");
    const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
    if (!rows.isInt() || !cols.isInt())
        throw CameraError(path + ": " + what + ": rows and cols must be integers");
    const int r = int(rows), c = int(cols);
    if (r < 1 || c < 1 || r > max_elems || c > max_elems || r * c > max_elems)
        throw CameraError(path + ": " + what + ": " + std::to_string(r) + "x" + std::to_string(c) + ": at most " +
                          std::to_string(max_elems) + " elements");
    if (!data.isSeq() || int(data.size()) != r * c)
        throw CameraError(path + ": " + what + ": data must be a list of rows x cols = " + std::to_string(r * c) +
                          " numbers");
    for (const cv::FileNode& v : data)
        if (!v.isReal() && !v.isInt())
            throw CameraError(path + ": " + what + ": data must be numbers");
}
}  // namespace

namespace {
// OpenCV's own parser is not robust against malformed text: a three-line
// YAML file (`%YAML:1.` / ` o:5` / ` :`) made it throw std::length_error
// through a path that ends in std::terminate (found by fuzz_perception), so
// the text is checked against the subset OpenCV writes before OpenCV sees it
// (spec/inputs.md): JSON must be strict JSON; YAML is "%YAML:1.0", then lines
// that are blank, comments, `key: scalar` or `key: !!opencv-matrix` at the
// left margin, and inside a matrix the indented rows / cols / dt / data, the
// data a bracketed list of numbers over one or more lines.
bool key_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool word_char(char c) { return key_char(c) || c == '.' || c == '+' || c == '-'; }
bool number_char(char c) { return std::isdigit(static_cast<unsigned char>(c)) || std::strchr("+-.eE, ", c) != nullptr; }
bool all_of(const std::string& t, bool (*ok)(char)) {
    for (char c : t)
        if (!ok(c))
            return false;
    return true;
}
std::string trim(const std::string& t) {
    const size_t a = t.find_first_not_of(' '), b = t.find_last_not_of(' ');
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
}
// A scalar as OpenCV writes one: a word or number, or a quoted string.
bool scalar(const std::string& v) {
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"')
        return v.find('"', 1) == v.size() - 1;
    return !v.empty() && all_of(v, word_char);
}
// The numbers of a data list, up to an optional closing ].
bool data_line(const std::string& v, bool& closed) {
    const size_t b = v.find(']');
    closed = b != std::string::npos;
    return all_of(v.substr(0, b), number_char) && (!closed || trim(v.substr(b + 1)).empty());
}

void check_opencv_text(const std::string& text, const std::string& path) {
    const size_t first = text.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && text[first] == '{') {
        try {
            (void)ssm::json::parse(text, path, ssm::json::Limits{}, "(file)");
        } catch (const ssm::json::InputError& e) {
            throw CameraError(std::string(e.what()));
        }
        return;
    }
    std::istringstream in(text);
    std::string line;
    int n = 0;
    bool matrix = false, data = false;
    auto bad = [&](const std::string& why) {
        throw CameraError(path + ": line " + std::to_string(n) + ": " + why +
                          " (OpenCV FileStorage YAML as OpenCV writes it)");
    };
    while (std::getline(in, line)) {
        ++n;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (n == 1) {
            if (trim(line) != "%YAML:1.0" && trim(line) != "%YAML 1.0")
                bad("the first line must be %YAML:1.0");
            continue;
        }
        const size_t c = line.find_first_not_of(' ');
        if (c == std::string::npos || line[c] == '#' || (!data && line == "---"))
            continue;
        bool closed = false;
        if (data) {
            if (!data_line(line, closed))
                bad("a matrix's data must be numbers separated by commas");
            data = !closed;
            continue;
        }
        const size_t colon = line.find(':');
        const std::string key = colon == std::string::npos ? std::string() : line.substr(c, colon - c);
        const std::string value = colon == std::string::npos ? std::string() : trim(line.substr(colon + 1));
        if (key.empty() || !all_of(key, key_char) || (!value.empty() && line[colon + 1] != ' '))
            bad("expected `key: value`");
        if (c == 0) {
            matrix = value == "!!opencv-matrix";
            if (!matrix && !scalar(value))
                bad("a key without a scalar value (nested maps and lists are not read)");
        } else if (!matrix || (key != "rows" && key != "cols" && key != "dt" && key != "data")) {
            bad("an indented line must be rows, cols, dt or data of an opencv-matrix");
        } else if (key == "data") {
            if (value.empty() || value[0] != '[' || !data_line(value.substr(1), closed))
                bad("a matrix's data must be a [ list ] of numbers");
            data = !closed;
        } else if (!scalar(value)) {
            bad("rows, cols and dt must be scalars");
        }
    }
    if (data)
        bad("a matrix's data list is not closed with ]");
}
}  // namespace

Intrinsics load_opencv_filestorage_unchecked(const std::string& path) {
    cv::FileStorage fs;
    const std::string text = slurp(path);  // regular file, bounded: OpenCV never opens a FIFO or /dev/zero
    check_opencv_text(text, path);
    try {
        if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
            throw CameraError(path + ": cannot open as OpenCV FileStorage");
    } catch (const cv::Exception& e) {
        throw CameraError(path + ": not OpenCV FileStorage: " + one_line(e.msg));
    }
    auto node = [&](std::initializer_list<const char*> names) {
        for (const char* n : names) {
            cv::FileNode f = fs[n];
            if (!f.empty())
                return f;
        }
        return cv::FileNode();
    };
    Intrinsics in;
    cv::Mat K, D;
    cv::FileNode kn = node({"camera_matrix", "Camera_Matrix", "K"});
    if (kn.empty())
        throw CameraError(path + ": camera_matrix: missing");
    check_small_matrix(kn, 9, path, "camera_matrix");
    kn >> K;
    if (K.rows * K.cols != 9)
        throw CameraError(path + ": camera_matrix: must be 3x3");
    K.convertTo(K, CV_64F);
    from_k(in, std::vector<double>(K.begin<double>(), K.end<double>()), path, "camera_matrix");
    cv::FileNode dn = node({"distortion_coefficients", "Distortion_Coefficients", "D"});
    if (!dn.empty()) {
        check_small_matrix(dn, 14, path, "distortion_coefficients");
        dn >> D;
        D.convertTo(D, CV_64F);
        from_d(in, std::vector<double>(D.begin<double>(), D.end<double>()), path, "distortion_coefficients");
    }
    cv::FileNode w = node({"image_width", "image_Width", "width"}),
                 h = node({"image_height", "image_Height", "height"});
    if (w.empty() || h.empty())
        throw CameraError(path + ": image_width/image_height: missing");
    if (!w.isInt() || !h.isInt())
        throw CameraError(path + ": image_width/image_height: must be integers");
    in.width = dimension(double(int(w)), path, "image_width");
    in.height = dimension(double(int(h)), path, "image_height");
    check(in, path);
    return in;
}

namespace {
// camera_calibration_parsers INI into `in`.
void read_ros_ini(const std::string& text, const std::string& path, Intrinsics& in) {
    // camera_calibration_parsers INI: [image] width/height, [name] camera matrix, distortion, ...
    std::stringstream ss(text);
    std::string line, key;
    std::map<std::string, std::string> values;
    while (std::getline(ss, line)) {
        while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
            line.pop_back();
        if (line.empty() || line[0] == '#')
            continue;
        if (line[0] == '[')
            continue;
        if (std::isalpha(static_cast<unsigned char>(line[0]))) {
            key = line;
            values[key] = "";
        } else if (!key.empty()) {
            values[key] += " " + line;
        }
    }
    auto need = [&](const char* k) {
        if (!values.count(k))
            throw CameraError(path + ": [" + std::string(k) + "]: missing");
        return numbers_in(values[k], ' ', path + ": [" + std::string(k) + "]");
    };
    const auto w = need("width"), h = need("height");
    if (w.size() != 1 || h.size() != 1)
        throw CameraError(path + ": width/height: must be one number each");
    in.width = dimension(w[0], path, "width");
    in.height = dimension(h[0], path, "height");
    from_k(in, need("camera matrix"), path, "camera matrix");
    from_d(in, need("distortion"), path, "distortion");
}

// The lines of a ROS camera_info YAML: top-level "key: value" lines, and
// "key:" blocks with a "data: [...]" list.
struct YamlLines {
    std::vector<std::string> lines;
    std::string path;

    YamlLines(const std::string& text, const std::string& p) : path(p) {
        std::stringstream ls(text);
        std::string l;
        while (std::getline(ls, l)) {
            while (!l.empty() && (l.back() == '\r' || l.back() == ' '))
                l.pop_back();
            lines.push_back(l);
        }
    }

    std::optional<std::string> scalar(const std::string& k) const {
        for (const auto& l : lines)
            if (l.rfind(k + ":", 0) == 0) {
                std::string v = l.substr(k.size() + 1);
                v.erase(0, std::min(v.find_first_not_of(" \t"), v.size()));
                return v;
            }
        return std::nullopt;
    }

    std::vector<double> data(const std::string& k) const {
        for (size_t i = 0; i < lines.size(); ++i) {
            if (lines[i].rfind(k + ":", 0) != 0)
                continue;
            std::string joined;
            for (size_t j = i + 1; j < lines.size() && (lines[j].empty() || lines[j][0] == ' '); ++j)
                joined += " " + lines[j];
            const size_t d = joined.find("data:");
            const size_t open = joined.find('[', d == std::string::npos ? 0 : d);
            const size_t close = joined.find(']', open == std::string::npos ? 0 : open);
            if (d == std::string::npos || open == std::string::npos || close == std::string::npos)
                break;
            return numbers_in(joined.substr(open + 1, close - open - 1), ',', path + ": " + k + "/data");
        }
        throw CameraError(path + ": " + k + "/data: missing");
    }
};

// distortion_model, when given: plumb_bob or equidistant.
void yaml_distortion_model(const YamlLines& y, Intrinsics& in) {
    if (auto model = y.scalar("distortion_model")) {
        std::string m = *model;
        while (!m.empty() && (m.back() == ' ' || m.back() == '\r'))
            m.pop_back();
        if (m != "plumb_bob" && m != "rational_polynomial" && m != "equidistant")
            throw CameraError(y.path + ": distortion_model: '" + ssm::json::show_text(m) +
                              "': not supported (plumb_bob, equidistant)");
        if (m == "rational_polynomial")
            throw CameraError(y.path + ": distortion_model: 'rational_polynomial': not supported (8 coefficients)");
        in.model = m == "equidistant" ? Distortion::KannalaBrandt4 : Distortion::BrownConrady;
    }
}

// ROS camera_info YAML into `in`: image_width, image_height, camera_matrix:
// {rows, cols, data: [...]}, distortion_model, distortion_coefficients: {data: [...]}.
void read_ros_yaml(const std::string& text, const std::string& path, Intrinsics& in) {
    const YamlLines y(text, path);
    const auto w = y.scalar("image_width"), h = y.scalar("image_height");
    if (!w || !h)
        throw CameraError(path + ": image_width/image_height: missing");
    const std::optional<double> wv = ssm::json::decimal(*w), hv = ssm::json::decimal(*h);
    if (!wv)
        throw CameraError(path + ": image_width: '" + ssm::json::show_text(*w) + "' is not a number");
    if (!hv)
        throw CameraError(path + ": image_height: '" + ssm::json::show_text(*h) + "' is not a number");
    in.width = dimension(*wv, path, "image_width");
    in.height = dimension(*hv, path, "image_height");
    from_k(in, y.data("camera_matrix"), path, "camera_matrix");
    yaml_distortion_model(y, in);
    const Distortion keep = in.model;
    from_d(in, y.data("distortion_coefficients"), path, "distortion_coefficients");
    if (keep != Distortion::None)
        in.model = keep;
}
}  // namespace

Intrinsics load_ros_camera_info(const std::string& path) {
    const std::string text = slurp(path);
    Intrinsics in;
    const bool ini = path.size() >= 4 && path.compare(path.size() - 4, 4, ".ini") == 0;
    if (ini)
        read_ros_ini(text, path, in);
    else
        read_ros_yaml(text, path, in);
    check(in, path);
    return in;
}

Intrinsics load_intrinsics(const std::string& path) {
    const std::string text = slurp(path);
    if (text.rfind("%YAML", 0) == 0 || text.find("opencv-matrix") != std::string::npos ||
        text.find("opencv_storage") != std::string::npos)
        return load_opencv_filestorage(path);
    // Any other .json (or text that starts as JSON) is librealsense JSON, read strictly.
    const size_t first = text.find_first_not_of(" \t\r\n");
    const bool json_name = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
    if (json_name || (first != std::string::npos && (text[first] == '{' || text[first] == '[')) ||
        text.find("\"fx\"") != std::string::npos)
        return load_rs2_json(path);
    return load_ros_camera_info(path);
}

}  // namespace ssm::perception
