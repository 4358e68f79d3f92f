// Implements: REQ-SIM-004
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ssm/json/strict.hpp"
#include "ssm/ssm.h"

namespace ssm::pipeline {
namespace {
std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return b;
}
}  // namespace

namespace {
// A round tick step: the smallest of 1, 2, 2.5 or 5 times a power of ten
// that splits `range` into at most 6 steps.
double nice_step(double range) {
    const double raw = std::max(range, 1e-9) / 6;
    const double p10 = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * p10 >= raw - 1e-12)
            return m * p10;
    return 10 * p10;
}

// The plot's frame: its size and margins (the legend in a column right of the
// data, never over it), time and distance ranges (the distance axis up to a
// round tick), and the maps from time and distance to SVG coordinates.
struct Canvas {
    const DistancePlot& p;
    double W = 1080, H = 420, L = 70, R = 300, T = 40, B = 50;
    double t0, t1, ymax, ystep;
    explicit Canvas(const DistancePlot& plot) : p(plot) {
        t0 = p.t.empty() ? 0 : p.t.front();
        t1 = p.t.empty() ? 1 : std::max(p.t.back(), t0 + 1e-6);
        ymax = std::max(p.s_d_red, p.s_d) * 1.6;
        for (const auto& d : p.distance)
            if (d)
                ymax = std::max(ymax, *d);
        ymax = std::min(ymax, std::max(p.s_d_red * 6, 1.0));
        ystep = nice_step(ymax);
        ymax = std::ceil(ymax / ystep - 1e-9) * ystep;
    }
    double X(double t) const { return L + (t - t0) / (t1 - t0) * (W - L - R); }
    double Y(double d) const { return T + (1 - std::clamp(d, 0.0, ymax) / ymax) * (H - T - B); }
};

// The fill of a band: solid for this pair, pale for another pair, hatched
// for a missing keypoint, grey for a fault.
std::string band_fill(bool stop, int why) {
    const char* hue = stop ? "#e03030" : "#ff9900";
    switch (why) {
        case DistancePlot::kOtherPair:
            return std::string("fill=\"") + hue + "\" fill-opacity=\"0.12\"";
        case DistancePlot::kMissing:
            return std::string("fill=\"url(#") + (stop ? "hatch_stop" : "hatch_reduced") + ")\"";
        case DistancePlot::kFault:
            return "fill=\"#606060\" fill-opacity=\"0.35\"";
        default:
            return std::string("fill=\"") + hue + "\" fill-opacity=\"0.35\"";
    }
}
const char* why_class(int why) {
    static const char* names[] = {"", " other", " missing", " fault"};
    return names[std::clamp(why, 0, 3)];
}

// Mode shading: each sample's mode (and why) holds until the next sample;
// runs of one mode and one why are one rectangle.
void mode_shading(const Canvas& c, std::ostream& s) {
    const DistancePlot& p = c.p;
    auto why = [&](size_t k) { return k < p.why.size() ? p.why[k] : int(DistancePlot::kThisPair); };
    for (size_t k = 0; k < p.t.size();) {
        size_t e = k + 1;
        while (e < p.t.size() && p.mode[e] == p.mode[k] && why(e) == why(k))
            ++e;
        if (p.mode[k] != SSM_MODE_NORMAL) {
            const double a = p.t[k], b = e < p.t.size() ? p.t[e] : c.t1;
            const bool stop = p.mode[k] == SSM_MODE_STOP;
            s << "<rect class=\"" << (stop ? "stop" : "reduced") << why_class(why(k)) << "\" x=\"" << num(c.X(a))
              << "\" y=\"" << c.T << "\" width=\"" << num(std::max(c.X(b) - c.X(a), 0.5)) << "\" height=\""
              << (c.H - c.T - c.B) << "\" " << band_fill(stop, why(k)) << "/>\n";
        }
        k = e;
    }
}

// Where the pair's distance is unknown (a keypoint missing): a grey strip
// along the bottom of the data, one rectangle per run.
void missing_strip(const Canvas& c, std::ostream& s) {
    const DistancePlot& p = c.p;
    for (size_t k = 0; k < p.t.size() && k < p.distance.size();) {
        size_t e = k + 1;
        while (e < p.t.size() && e < p.distance.size() && p.distance[e].has_value() == p.distance[k].has_value())
            ++e;
        if (!p.distance[k]) {
            const double a = p.t[k], b = e < p.t.size() ? p.t[e] : c.t1;
            s << "<rect class=\"gap\" x=\"" << num(c.X(a)) << "\" y=\"" << (c.H - c.B - 7) << "\" width=\""
              << num(std::max(c.X(b) - c.X(a), 1.0)) << "\" height=\"7\" fill=\"#404040\"/>\n";
        }
        k = e;
    }
}

// Axes, grid, tick labels and axis titles.
void axes(const Canvas& c, std::ostream& s) {
    const double W = c.W, H = c.H, L = c.L, R = c.R, T = c.T, B = c.B;
    const int n = int(std::lround(c.ymax / c.ystep));
    s << "<g stroke=\"#999\" stroke-width=\"0.5\">\n";
    for (int k = 0; k <= n; ++k) {
        const double d = c.ystep * k;
        s << "<line x1=\"" << L << "\" x2=\"" << (W - R) << "\" y1=\"" << num(c.Y(d)) << "\" y2=\"" << num(c.Y(d))
          << "\"/>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"end\">\n";
    for (int k = 0; k <= n; ++k) {
        char b[32];
        const bool tenths = std::fabs(c.ystep * 10 - std::round(c.ystep * 10)) < 1e-9;
        std::snprintf(b, sizeof b, tenths ? "%.1f" : "%.2f", c.ystep * k);
        s << "<text x=\"" << (L - 6) << "\" y=\"" << num(c.Y(c.ystep * k) + 4) << "\">" << b << "</text>\n";
    }
    s << "</g>\n<g font-size=\"11\" text-anchor=\"middle\">\n";
    const double step = (c.t1 - c.t0) > 30 ? 5 : (c.t1 - c.t0) > 10 ? 2 : 1;
    for (double t = std::ceil(c.t0 / step) * step; t <= c.t1 + 1e-9; t += step)
        s << "<text x=\"" << num(c.X(t)) << "\" y=\"" << (H - B + 16) << "\">" << std::lround(t) << "</text>\n";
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

// One legend row: a line sample (dash may be empty) or a swatch, and its text.
void legend_line(std::ostream& s, double x, double y, const char* colour, const char* dash, const std::string& text) {
    s << "<line x1=\"" << x << "\" x2=\"" << (x + 24) << "\" y1=\"" << (y - 4) << "\" y2=\"" << (y - 4)
      << "\" stroke=\"" << colour << "\" stroke-width=\"2\""
      << (dash[0] ? std::string(" stroke-dasharray=\"") + dash + "\"" : std::string()) << "/><text x=\"" << (x + 30)
      << "\" y=\"" << y << "\">" << ssm::json::xml_text(text) << "</text>\n";
}
void legend_swatch(std::ostream& s, double x, double y, int why, const std::string& text) {
    s << "<rect x=\"" << x << "\" y=\"" << (y - 10) << "\" width=\"11\" height=\"11\" " << band_fill(false, why)
      << "/><rect x=\"" << (x + 13) << "\" y=\"" << (y - 10) << "\" width=\"11\" height=\"11\" " << band_fill(true, why)
      << "/><text x=\"" << (x + 30) << "\" y=\"" << y << "\">" << ssm::json::xml_text(text) << "</text>\n";
}

// The legend, in its own column right of the data.
void legend(const Canvas& c, std::ostream& s) {
    const DistancePlot& p = c.p;
    const double lx = c.W - c.R + 14;
    double y = c.T + 12;
    char b[96];
    std::snprintf(b, sizeof b, "S_d = %.2f m", p.s_d);
    legend_line(s, lx, y, "#c00000", "8 4", b);
    std::snprintf(b, sizeof b, "S_d_red = %.2f m", p.s_d_red);
    legend_line(s, lx, y += 18, "#e07000", "8 4", b);
    legend_line(s, lx, y += 18, "#1040c0", "", "keypoint distance (perceived)");
    if (p.truth) {
        std::snprintf(b, sizeof b, "true body distance (S_g min %.2f m)", p.s_g);
        legend_line(s, lx, y += 18, "#555555", "2 3", b);
    }
    s << "<text x=\"" << lx << "\" y=\"" << (y += 28) << "\">reduced speed / stopped, decided by:</text>\n";
    legend_swatch(s, lx, y += 18, DistancePlot::kThisPair, "this pair");
    legend_swatch(s, lx, y += 18, DistancePlot::kOtherPair, "another pair");
    legend_swatch(s, lx, y += 18, DistancePlot::kMissing, "a missing keypoint");
    legend_swatch(s, lx, y += 18, DistancePlot::kFault, "a fault");
    s << "<rect x=\"" << lx << "\" y=\"" << (y + 18 - 7) << "\" width=\"24\" height=\"7\" fill=\"#404040\"/><text x=\""
      << (lx + 30) << "\" y=\"" << (y + 18) << "\">this pair's keypoint missing</text>\n";
}

// The hatch patterns of the missing-keypoint bands.
void patterns(std::ostream& s) {
    s << "<defs>\n";
    for (const auto& [id, hue] : {std::pair<const char*, const char*>{"hatch_reduced", "#ff9900"},
                                  std::pair<const char*, const char*>{"hatch_stop", "#e03030"}})
        s << "<pattern id=\"" << id << "\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\""
          << " patternTransform=\"rotate(45)\"><rect width=\"8\" height=\"8\" fill=\"" << hue
          << "\" fill-opacity=\"0.12\"/><rect width=\"3\" height=\"8\" fill=\"" << hue
          << "\" fill-opacity=\"0.45\"/></pattern>\n";
    s << "</defs>\n";
}
}  // namespace

std::string distance_svg(const DistancePlot& p) {
    const Canvas c(p);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << c.W << "\" height=\"" << c.H << "\" viewBox=\"0 0 "
      << c.W << " " << c.H << "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n";
    patterns(s);
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << "<text x=\"" << c.L << "\" y=\"22\" font-size=\"15\">" << ssm::json::xml_text(p.title) << "</text>\n";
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
    missing_strip(c, s);
    legend(c, s);
    s << "</svg>\n";
    return s.str();
}

}  // namespace ssm::pipeline
