// Implements: REQ-SIM-004
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ssm/ssm.h"

namespace ssm::pipeline {
namespace {
std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return b;
}
std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<') o += "&lt;";
        else if (c == '>') o += "&gt;";
        else if (c == '&') o += "&amp;";
        else o += c;
    }
    return o;
}
}  // namespace

std::string distance_svg(const DistancePlot& p) {
    const double W = 800, H = 420, L = 70, R = 20, T = 40, B = 50;
    const double t0 = p.t.empty() ? 0 : p.t.front(), t1 = p.t.empty() ? 1 : std::max(p.t.back(), t0 + 1e-6);
    double ymax = std::max(p.s_d_red, p.s_d) * 1.6;
    for (const auto& d : p.distance)
        if (d) ymax = std::max(ymax, *d);
    ymax = std::min(ymax, std::max(p.s_d_red * 6, 1.0));
    ymax = std::ceil(ymax * 10) / 10;
    auto X = [&](double t) { return L + (t - t0) / (t1 - t0) * (W - L - R); };
    auto Y = [&](double d) { return T + (1 - std::clamp(d, 0.0, ymax) / ymax) * (H - T - B); };
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " "
      << H << "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n";
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << "<text x=\"" << L << "\" y=\"22\" font-size=\"15\">" << esc(p.title) << "</text>\n";
    // Mode shading: each sample's mode holds until the next sample; runs of
    // one mode are one rectangle.
    for (size_t k = 0; k < p.t.size();) {
        size_t e = k + 1;
        while (e < p.t.size() && p.mode[e] == p.mode[k]) ++e;
        if (p.mode[k] != SSM_MODE_NORMAL) {
            const double a = p.t[k], b = e < p.t.size() ? p.t[e] : t1;
            const bool stop = p.mode[k] == SSM_MODE_STOP;
            s << "<rect class=\"" << (stop ? "stop" : "reduced") << "\" x=\"" << num(X(a)) << "\" y=\"" << T << "\" width=\""
              << num(std::max(X(b) - X(a), 0.5)) << "\" height=\"" << (H - T - B) << "\" fill=\"" << (stop ? "#e03030" : "#ff9900")
              << "\" fill-opacity=\"0.35\"/>\n";
        }
        k = e;
    }
    // Axes and grid.
    s << "<g stroke=\"#999\" stroke-width=\"0.5\">\n";
    for (int k = 0; k <= 5; ++k) {
        const double d = ymax * k / 5;
        s << "<line x1=\"" << L << "\" x2=\"" << (W - R) << "\" y1=\"" << num(Y(d)) << "\" y2=\"" << num(Y(d)) << "\"/>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"end\">\n";
    for (int k = 0; k <= 5; ++k) {
        char b[32];
        std::snprintf(b, sizeof b, "%.2f", ymax * k / 5);
        s << "<text x=\"" << (L - 6) << "\" y=\"" << num(Y(ymax * k / 5) + 4) << "\">" << b << "</text>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"middle\">\n";
    const double step = (t1 - t0) > 30 ? 5 : (t1 - t0) > 10 ? 2 : 1;
    for (double t = std::ceil(t0 / step) * step; t <= t1 + 1e-9; t += step)
        s << "<text x=\"" << num(X(t)) << "\" y=\"" << (H - B + 16) << "\">" << num(t) << "</text>\n";
    s << "</g>\n";
    s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << (W - L - R) << "\" height=\"" << (H - T - B)
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    s << "<text x=\"" << (L + (W - L - R) / 2) << "\" y=\"" << (H - 12) << "\" text-anchor=\"middle\">time (s)</text>\n";
    s << "<text transform=\"translate(18," << (T + (H - T - B) / 2) << ") rotate(-90)\" text-anchor=\"middle\">distance (m)</text>\n";
    // Thresholds.
    s << "<line class=\"s_d\" x1=\"" << L << "\" x2=\"" << (W - R) << "\" y1=\"" << num(Y(p.s_d)) << "\" y2=\"" << num(Y(p.s_d))
      << "\" stroke=\"#c00000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/>\n";
    s << "<line class=\"s_d_red\" x1=\"" << L << "\" x2=\"" << (W - R) << "\" y1=\"" << num(Y(p.s_d_red)) << "\" y2=\""
      << num(Y(p.s_d_red)) << "\" stroke=\"#e07000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/>\n";
    // Polylines with gaps.
    auto path = [&](const std::vector<std::optional<double>>& v, const char* cls, const char* colour, const char* dash) {
        std::string d;
        bool open = false;
        for (size_t k = 0; k < v.size() && k < p.t.size(); ++k) {
            if (!v[k]) {
                open = false;
                continue;
            }
            d += (open ? " L" : " M") + num(X(p.t[k])) + " " + num(Y(*v[k]));
            open = true;
        }
        s << "<path class=\"" << cls << "\" d=\"" << d << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\""
          << (dash[0] ? std::string(" stroke-dasharray=\"") + dash + "\"" : std::string()) << "/>\n";
    };
    if (p.truth) path(*p.truth, "truth", "#555555", "2 3");
    path(p.distance, "distance", "#1040c0", "");
    // Legend.
    const double lx = W - R - 290, ly = T + 14;
    s << "<rect x=\"" << (lx - 8) << "\" y=\"" << (ly - 14) << "\" width=\"294\" height=\"" << (p.truth ? 96 : 80)
      << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n";
    char b[96];
    std::snprintf(b, sizeof b, "S_d = %.2f m", p.s_d);
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly - 4) << "\" y2=\"" << (ly - 4)
      << "\" stroke=\"#c00000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/><text x=\"" << (lx + 30) << "\" y=\"" << ly << "\">"
      << b << "</text>\n";
    std::snprintf(b, sizeof b, "S_d_red = %.2f m", p.s_d_red);
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 12) << "\" y2=\"" << (ly + 12)
      << "\" stroke=\"#e07000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/><text x=\"" << (lx + 30) << "\" y=\"" << (ly + 16)
      << "\">" << b << "</text>\n";
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 28) << "\" y2=\"" << (ly + 28)
      << "\" stroke=\"#1040c0\" stroke-width=\"2\"/><text x=\"" << (lx + 30) << "\" y=\"" << (ly + 32)
      << "\">keypoint distance (perceived)</text>\n";
    s << "<rect x=\"" << lx << "\" y=\"" << (ly + 38) << "\" width=\"11\" height=\"11\" fill=\"#ff9900\" fill-opacity=\"0.5\"/>"
      << "<rect x=\"" << (lx + 13) << "\" y=\"" << (ly + 38) << "\" width=\"11\" height=\"11\" fill=\"#e03030\" fill-opacity=\"0.5\"/>"
      << "<text x=\"" << (lx + 30) << "\" y=\"" << (ly + 48) << "\">reduced speed / stopped</text>\n";
    if (p.truth) {
        std::snprintf(b, sizeof b, "true body distance (S_g min %.2f m)", p.s_g);
        s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 60) << "\" y2=\"" << (ly + 60)
          << "\" stroke=\"#555555\" stroke-width=\"2\" stroke-dasharray=\"2 3\"/><text x=\"" << (lx + 30) << "\" y=\""
          << (ly + 64) << "\">" << b << "</text>\n";
    }
    s << "</svg>\n";
    return s.str();
}

}  // namespace ssm::pipeline
