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
        if (c == '<')
            o += "&lt;";
        else if (c == '>')
            o += "&gt;";
        else if (c == '&')
            o += "&amp;";
        else
            o += c;
    }
    return o;
}
}  // namespace

namespace {
// The plot's frame: its size and margins, time and distance ranges, and the
// maps from time and distance to SVG coordinates.
struct Canvas {
    const DistancePlot& p;
    double W = 800, H = 420, L = 70, R = 20, T = 40, B = 50;
    double t0, t1, ymax;
    explicit Canvas(const DistancePlot& plot) : p(plot) {
        t0 = p.t.empty() ? 0 : p.t.front();
        t1 = p.t.empty() ? 1 : std::max(p.t.back(), t0 + 1e-6);
        ymax = std::max(p.s_d_red, p.s_d) * 1.6;
        for (const auto& d : p.distance)
            if (d)
                ymax = std::max(ymax, *d);
        ymax = std::min(ymax, std::max(p.s_d_red * 6, 1.0));
        ymax = std::ceil(ymax * 10) / 10;
    }
    double X(double t) const { return L + (t - t0) / (t1 - t0) * (W - L - R); }
    double Y(double d) const { return T + (1 - std::clamp(d, 0.0, ymax) / ymax) * (H - T - B); }
};

// Mode shading: each sample's mode holds until the next sample; runs of one
// mode are one rectangle.
void mode_shading(const Canvas& c, std::ostream& s) {
    const DistancePlot& p = c.p;
    for (size_t k = 0; k < p.t.size();) {
        size_t e = k + 1;
        while (e < p.t.size() && p.mode[e] == p.mode[k])
            ++e;
        if (p.mode[k] != SSM_MODE_NORMAL) {
            const double a = p.t[k], b = e < p.t.size() ? p.t[e] : c.t1;
            const bool stop = p.mode[k] == SSM_MODE_STOP;
            s << "<rect class=\"" << (stop ? "stop" : "reduced") << "\" x=\"" << num(c.X(a)) << "\" y=\"" << c.T
              << "\" width=\"" << num(std::max(c.X(b) - c.X(a), 0.5)) << "\" height=\"" << (c.H - c.T - c.B)
              << "\" fill=\"" << (stop ? "#e03030" : "#ff9900") << "\" fill-opacity=\"0.35\"/>\n";
        }
        k = e;
    }
}

// Axes, grid, tick labels and axis titles.
void axes(const Canvas& c, std::ostream& s) {
    const double W = c.W, H = c.H, L = c.L, R = c.R, T = c.T, B = c.B;
    s << "<g stroke=\"#999\" stroke-width=\"0.5\">\n";
    for (int k = 0; k <= 5; ++k) {
        const double d = c.ymax * k / 5;
        s << "<line x1=\"" << L << "\" x2=\"" << (W - R) << "\" y1=\"" << num(c.Y(d)) << "\" y2=\"" << num(c.Y(d))
          << "\"/>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"end\">\n";
    for (int k = 0; k <= 5; ++k) {
        char b[32];
        std::snprintf(b, sizeof b, "%.2f", c.ymax * k / 5);
        s << "<text x=\"" << (L - 6) << "\" y=\"" << num(c.Y(c.ymax * k / 5) + 4) << "\">" << b << "</text>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"middle\">\n";
    const double step = (c.t1 - c.t0) > 30 ? 5 : (c.t1 - c.t0) > 10 ? 2 : 1;
    for (double t = std::ceil(c.t0 / step) * step; t <= c.t1 + 1e-9; t += step)
        s << "<text x=\"" << num(c.X(t)) << "\" y=\"" << (H - B + 16) << "\">" << num(t) << "</text>\n";
    s << "</g>\n";
    s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << (W - L - R) << "\" height=\"" << (H - T - B)
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    s << "<text x=\"" << (L + (W - L - R) / 2) << "\" y=\"" << (H - 12)
      << "\" text-anchor=\"middle\">time (s)</text>\n";
    s << "<text transform=\"translate(18," << (T + (H - T - B) / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">distance (m)</text>\n";
}

// A polyline with gaps where a sample has no value.
void polyline(const Canvas& c, const std::vector<std::optional<double>>& v, const char* cls, const char* colour,
              const char* dash, std::ostream& s) {
    std::string d;
    bool open = false;
    for (size_t k = 0; k < v.size() && k < c.p.t.size(); ++k) {
        if (!v[k]) {
            open = false;
            continue;
        }
        d += (open ? " L" : " M") + num(c.X(c.p.t[k])) + " " + num(c.Y(*v[k]));
        open = true;
    }
    s << "<path class=\"" << cls << "\" d=\"" << d << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\""
      << (dash[0] ? std::string(" stroke-dasharray=\"") + dash + "\"" : std::string()) << "/>\n";
}

void legend(const Canvas& c, std::ostream& s) {
    const DistancePlot& p = c.p;
    const double lx = c.W - c.R - 290, ly = c.T + 14;
    s << "<rect x=\"" << (lx - 8) << "\" y=\"" << (ly - 14) << "\" width=\"294\" height=\"" << (p.truth ? 96 : 80)
      << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999\"/>\n";
    char b[96];
    std::snprintf(b, sizeof b, "S_d = %.2f m", p.s_d);
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly - 4) << "\" y2=\"" << (ly - 4)
      << "\" stroke=\"#c00000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/><text x=\"" << (lx + 30) << "\" y=\"" << ly
      << "\">" << b << "</text>\n";
    std::snprintf(b, sizeof b, "S_d_red = %.2f m", p.s_d_red);
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 12) << "\" y2=\"" << (ly + 12)
      << "\" stroke=\"#e07000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/><text x=\"" << (lx + 30) << "\" y=\""
      << (ly + 16) << "\">" << b << "</text>\n";
    s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 28) << "\" y2=\"" << (ly + 28)
      << "\" stroke=\"#1040c0\" stroke-width=\"2\"/><text x=\"" << (lx + 30) << "\" y=\"" << (ly + 32)
      << "\">keypoint distance (perceived)</text>\n";
    s << "<rect x=\"" << lx << "\" y=\"" << (ly + 38)
      << "\" width=\"11\" height=\"11\" fill=\"#ff9900\" fill-opacity=\"0.5\"/>"
      << "<rect x=\"" << (lx + 13) << "\" y=\"" << (ly + 38)
      << "\" width=\"11\" height=\"11\" fill=\"#e03030\" fill-opacity=\"0.5\"/>"
      << "<text x=\"" << (lx + 30) << "\" y=\"" << (ly + 48) << "\">reduced speed / stopped</text>\n";
    if (p.truth) {
        std::snprintf(b, sizeof b, "true body distance (S_g min %.2f m)", p.s_g);
        s << "<line x1=\"" << lx << "\" x2=\"" << (lx + 24) << "\" y1=\"" << (ly + 60) << "\" y2=\"" << (ly + 60)
          << "\" stroke=\"#555555\" stroke-width=\"2\" stroke-dasharray=\"2 3\"/><text x=\"" << (lx + 30) << "\" y=\""
          << (ly + 64) << "\">" << b << "</text>\n";
    }
}
}  // namespace

std::string distance_svg(const DistancePlot& p) {
    const Canvas c(p);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << c.W << "\" height=\"" << c.H << "\" viewBox=\"0 0 "
      << c.W << " " << c.H << "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n";
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << "<text x=\"" << c.L << "\" y=\"22\" font-size=\"15\">" << esc(p.title) << "</text>\n";
    mode_shading(c, s);
    axes(c, s);
    // Thresholds.
    s << "<line class=\"s_d\" x1=\"" << c.L << "\" x2=\"" << (c.W - c.R) << "\" y1=\"" << num(c.Y(p.s_d)) << "\" y2=\""
      << num(c.Y(p.s_d)) << "\" stroke=\"#c00000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/>\n";
    s << "<line class=\"s_d_red\" x1=\"" << c.L << "\" x2=\"" << (c.W - c.R) << "\" y1=\"" << num(c.Y(p.s_d_red))
      << "\" y2=\"" << num(c.Y(p.s_d_red)) << "\" stroke=\"#e07000\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/>\n";
    if (p.truth)
        polyline(c, *p.truth, "truth", "#555555", "2 3", s);
    polyline(c, p.distance, "distance", "#1040c0", "", s);
    legend(c, s);
    s << "</svg>\n";
    return s.str();
}

}  // namespace ssm::pipeline
