// Implements: REQ-CMP-004
// SPDX-License-Identifier: Apache-2.0
#include "ssm/sim/mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <Eigen/Geometry>

#include "ssm/json/strict.hpp"

namespace ssm::sim {
using V = Eigen::Vector3d;
namespace {
constexpr double kPi = 3.14159265358979323846;

// Through the bounded reader of every input (REQ-INP-003): a FIFO, device or
// directory given as a mesh is refused at once, and a mesh is at most 256 MiB.
std::string read_all(const std::string& path) {
    try {
        return ssm::json::read_file(path, std::size_t(256) << 20);
    } catch (const ssm::json::InputError& e) {
        throw MeshError(path + ": " + e.reason());
    }
}

bool finite(const V& x) { return std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z()); }

Mesh parse_binary_stl(const std::string& path, const std::string& b, uint32_t n) {
    Mesh m;
    m.v.reserve(size_t(n) * 3);
    m.f.reserve(n);
    for (uint32_t t = 0; t < n; ++t) {
        const char* p = b.data() + 84 + size_t(t) * 50 + 12;  // skip the normal
        for (int k = 0; k < 3; ++k) {
            float xyz[3];
            std::memcpy(xyz, p + 12 * k, 12);
            const V x(xyz[0], xyz[1], xyz[2]);
            if (!finite(x))
                throw MeshError(path + ": facet " + std::to_string(t) + ": vertex " + std::to_string(k) +
                                " is not finite");
            m.v.push_back(x);
        }
        m.f.push_back({3 * t, 3 * t + 1, 3 * t + 2});
    }
    return m;
}

// A vertex's x, y, z: the next three tokens of ls, each the whole of a
// decimal (REQ-INP-005), then at most `extra` more such numbers (an OBJ
// vertex's w or colour, ignored) and nothing else.
bool vertex_of(std::istringstream& ls, V& x, size_t extra) {
    std::string tok;
    for (int k = 0; k < 3; ++k) {
        const std::optional<double> v = ls >> tok ? ssm::json::decimal(tok) : std::nullopt;
        if (!v)
            return false;
        x[k] = *v;
    }
    for (size_t k = 0; ls >> tok; ++k)
        if (k == extra || !ssm::json::decimal(tok))
            return false;
    return true;
}

Mesh parse_ascii_stl(const std::string& path, const std::string& b) {
    Mesh m;
    std::istringstream in(b);
    std::string line;
    size_t ln = 0, in_facet = 0;
    bool solid = false;
    while (std::getline(in, line)) {
        ++ln;
        std::istringstream ls(line);
        std::string w;
        if (!(ls >> w))
            continue;
        if (w == "solid")
            solid = true;
        else if (w == "vertex") {
            V x;
            if (!vertex_of(ls, x, 0))
                throw MeshError(path + ": line " + std::to_string(ln) + ": 'vertex' needs three finite numbers");
            m.v.push_back(x);
            ++in_facet;
        } else if (w == "endloop") {
            if (in_facet != 3)
                throw MeshError(path + ": line " + std::to_string(ln) + ": a loop has " + std::to_string(in_facet) +
                                " vertices (STL facets are triangles)");
            const uint32_t k = uint32_t(m.v.size());
            m.f.push_back({k - 3, k - 2, k - 1});
            in_facet = 0;
        } else if (w != "facet" && w != "outer" && w != "endfacet" && w != "endsolid") {
            throw MeshError(path + ": line " + std::to_string(ln) + ": unexpected '" + ssm::json::show_text(w) +
                            "' in an ASCII STL");
        }
    }
    if (!solid)
        throw MeshError(path + ": an ASCII STL without 'solid'");
    return m;
}

}  // namespace

Mesh load_stl(const std::string& path) {
    const std::string b = read_all(path);
    if (b.size() >= 84) {
        uint32_t n;
        std::memcpy(&n, b.data() + 80, 4);
        if (b.size() == 84 + 50 * uint64_t(n)) {
            if (n == 0)
                throw MeshError(path + ": binary STL with no facets");
            return parse_binary_stl(path, b, n);
        }
    }
    {
        std::istringstream first(b);
        std::string w;
        if (!(first >> w) || w != "solid") {
            uint32_t n = 0;
            if (b.size() >= 84)
                std::memcpy(&n, b.data() + 80, 4);
            throw MeshError(path + ": neither a binary STL (" + std::to_string(b.size()) + " bytes, but a count of " +
                            std::to_string(n) + " facets needs " + std::to_string(84 + 50 * uint64_t(n)) +
                            ") nor an ASCII STL (it does not begin with 'solid')");
        }
    }
    Mesh m = parse_ascii_stl(path, b);
    if (m.f.empty())
        throw MeshError(path + ": ASCII STL with no facets");
    return m;
}

Mesh load_obj(const std::string& path) {
    const std::string b = read_all(path);
    Mesh m;
    std::istringstream in(b);
    std::string line;
    size_t ln = 0;
    std::vector<std::pair<size_t, std::vector<long>>> faces;  // line, raw indices
    while (std::getline(in, line)) {
        ++ln;
        std::istringstream ls(line);
        std::string w;
        if (!(ls >> w) || w[0] == '#')
            continue;
        if (w == "v") {
            V x;
            if (!vertex_of(ls, x, 3))
                throw MeshError(path + ": line " + std::to_string(ln) +
                                ": 'v' needs three finite numbers (then at most a w or an r g b)");
            m.v.push_back(x);
        } else if (w == "f") {
            std::vector<long> idx;
            std::string tok;
            while (ls >> tok) {
                const std::string head = tok.substr(0, tok.find('/'));
                char* end = nullptr;
                const long i = std::strtol(head.c_str(), &end, 10);
                if (head.empty() || *end != '\0' || i == 0)
                    throw MeshError(path + ": line " + std::to_string(ln) + ": face index '" +
                                    ssm::json::show_text(tok) + "' is not a vertex number");
                const long abs_i = i > 0 ? i - 1 : long(m.v.size()) + i;  // negative: relative to the vertices so far
                if (abs_i < 0)
                    throw MeshError(path + ": line " + std::to_string(ln) + ": face index '" +
                                    ssm::json::show_text(tok) + "' before the first vertex");
                idx.push_back(abs_i);
            }
            if (idx.size() < 3)
                throw MeshError(path + ": line " + std::to_string(ln) + ": a face needs at least three vertices");
            faces.emplace_back(ln, idx);
        }
    }
    for (const auto& [fl, idx] : faces) {
        for (long i : idx)
            if (size_t(i) >= m.v.size())
                throw MeshError(path + ": line " + std::to_string(fl) + ": face index " + std::to_string(i + 1) +
                                " beyond the " + std::to_string(m.v.size()) + " vertices");
        for (size_t k = 1; k + 1 < idx.size(); ++k)
            m.f.push_back({uint32_t(idx[0]), uint32_t(idx[k]), uint32_t(idx[k + 1])});
    }
    if (m.f.empty())
        throw MeshError(path + ": no faces");
    return m;
}

Mesh load_mesh(const std::string& path) {
    std::string ext;
    const size_t dot = path.find_last_of('.');
    if (dot != std::string::npos)
        ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == "stl")
        return load_stl(path);
    if (ext == "obj")
        return load_obj(path);
    throw MeshError(path + ": mesh format '." + ext + "' is not read (STL and OBJ are; convert DAE or others to STL)");
}

MeshCheck check_mesh(const Mesh& m) {
    MeshCheck c;
    c.triangles = m.f.size();
    std::map<std::tuple<double, double, double>, uint32_t> weld;
    std::vector<uint32_t> id(m.v.size());
    for (size_t i = 0; i < m.v.size(); ++i) {
        const auto key = std::make_tuple(m.v[i].x(), m.v[i].y(), m.v[i].z());
        auto it = weld.emplace(key, uint32_t(weld.size())).first;
        id[i] = it->second;
    }
    c.vertices_welded = weld.size();
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const auto& f : m.f) {
        const uint32_t a = id[f[0]], b = id[f[1]], d = id[f[2]];
        if (a == b || b == d || a == d || (m.v[f[1]] - m.v[f[0]]).cross(m.v[f[2]] - m.v[f[0]]).norm() == 0.0) {
            ++c.degenerate;
            continue;
        }
        for (auto e : {std::minmax(a, b), std::minmax(b, d), std::minmax(d, a)})
            ++edges[e];
    }
    for (const auto& [e, n] : edges) {
        if (n == 1)
            ++c.open_edges;
        if (n > 2)
            ++c.nonmanifold_edges;
    }
    return c;
}

double winding_number(const Mesh& m, const V& p) {
    // Van Oosterom and Strackee: tan(Omega / 2) for the solid angle of a triangle.
    double sum = 0;
    for (const auto& f : m.f) {
        const V a = m.v[f[0]] - p, b = m.v[f[1]] - p, c = m.v[f[2]] - p;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        sum += 2.0 * std::atan2(num, den);
    }
    return sum / (4.0 * kPi);
}

bool inside(const Mesh& m, const V& p) { return std::abs(winding_number(m, p)) >= 0.5; }

std::vector<V> sample_mesh(const Mesh& m, double hs, double hv, double& delta) {
    if (m.f.empty())
        throw MeshError("sample_mesh: empty mesh");
    if (!(hs > 0) || !(hv > 0))
        throw MeshError("sample_mesh: spacings must be positive");
    // Refuse what would not fit in memory (a mesh in millimetres read as
    // metres, or a stray far vertex), naming the extent.
    V lo = m.v[0], hi = m.v[0];
    for (const V& x : m.v)
        lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    double surface = 0, grid = 1;
    for (int k = 0; k < 3; ++k)
        grid *= std::ceil((hi[k] - lo[k]) / hv) + 1;
    for (const auto& f : m.f) {
        const V &a = m.v[f[0]], &b = m.v[f[1]], &c = m.v[f[2]];
        const double n = std::ceil(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}) / hs) + 1;
        surface += n * (n + 1) / 2;
    }
    if (!(grid <= 2e7) || !(surface <= 5e7)) {
        char b[256];
        std::snprintf(b, sizeof b,
                      "sample_mesh: the mesh spans %.4g x %.4g x %.4g m (%.3g grid points, %.3g surface samples); "
                      "is it in millimetres without a scale?",
                      hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], grid, surface);
        throw MeshError(b);
    }
    std::vector<V> out;
    // Surface: barycentric subdivision; each small triangle is similar to the
    // face with edges / n <= hs, and every point of a triangle lies within
    // (its longest edge) / sqrt(3) of a vertex.
    for (const auto& f : m.f) {
        const V &a = m.v[f[0]], &b = m.v[f[1]], &c = m.v[f[2]];
        const double L = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
        const int n = std::max(1, int(std::ceil(L / hs)));
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n - i; ++j)
                out.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
    }
    // Volume: grid over the bounding box with spacing <= hv, inside points.
    int n[3];
    V step;
    for (int k = 0; k < 3; ++k) {
        n[k] = std::max(1, int(std::ceil((hi[k] - lo[k]) / hv)));
        step[k] = (hi[k] - lo[k]) / n[k];
    }
    for (int i = 0; i <= n[0]; ++i)
        for (int j = 0; j <= n[1]; ++j)
            for (int k = 0; k <= n[2]; ++k) {
                const V x = lo + V(step[0] * i, step[1] * j, step[2] * k);
                if (inside(m, x))
                    out.push_back(x);
            }
    // A solid point x: the grid point g nearest it is within hv sqrt(3) / 2;
    // if g is outside, the segment x-g crosses the surface at a point within
    // hs / sqrt(3) of a surface sample.
    delta = hs / std::sqrt(3.0) + hv * std::sqrt(3.0) / 2.0;
    return out;
}

Mesh box_mesh(const V& s) {
    Mesh m;
    const V h = s / 2;
    for (int i = 0; i < 8; ++i)
        m.v.push_back(V((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
    // Outward faces (two triangles each).
    const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& r : q) {
        m.f.push_back({r[0], r[1], r[2]});
        m.f.push_back({r[0], r[2], r[3]});
    }
    return m;
}

}  // namespace ssm::sim
