// loop_subdiv.cpp — pbrt-v4's Loop subdivision (see loop_subdiv.h), in double.
#include "scene/loop_subdiv.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "kdar/error.h"

namespace kdar {

namespace {

using Points = std::vector<glm::dvec3>;
using Faces = std::vector<glm::uvec3>;

// Each vertex's one-ring in order around it (the faces' winding); for a
// boundary vertex from one boundary neighbour to the other (pbrt's ring[0]
// and ring[valence − 1]).
struct Rings {
    std::vector<std::vector<unsigned>> ring;
    std::vector<char> boundary;
};

Rings buildRings(std::size_t vertices, const Faces& faces, const std::string& context) {
    // For vertex v, each face (v, a, b) in winding order links a → b.
    std::vector<std::vector<std::pair<unsigned, unsigned>>> links(vertices);
    for (const glm::uvec3& f : faces)
        for (int k = 0; k < 3; ++k) links[f[k]].emplace_back(f[(k + 1) % 3], f[(k + 2) % 3]);
    Rings r;
    r.ring.resize(vertices);
    r.boundary.assign(vertices, 0);
    auto refuse = [&](std::size_t v, const char* why) {
        throw Error(fmt::format("{}: loop subdivision needs a consistently oriented manifold mesh: vertex {} {}",
                                context, v, why));
    };
    for (std::size_t v = 0; v < vertices; ++v) {
        const auto& l = links[v];
        if (l.empty()) continue;
        // A few links a vertex (its valence): linear searches, no maps.
        auto linkFrom = [&l](unsigned a) {
            for (const auto& link : l)
                if (link.first == a) return &link;
            return static_cast<const std::pair<unsigned, unsigned>*>(nullptr);
        };
        for (std::size_t i = 0; i < l.size(); ++i)
            for (std::size_t j = i + 1; j < l.size(); ++j)
                if (l[i].first == l[j].first) refuse(v, "has two faces on one side of an edge");
        // A boundary vertex starts where no face ends: an a that is no b.
        unsigned start = l.front().first;
        bool open = false;
        for (const auto& [a, b] : l) {
            bool ends = false;
            for (const auto& other : l) ends = ends || other.second == a;
            if (ends) continue;
            if (open) refuse(v, "joins more than one fan of faces");
            start = a;
            open = true;
        }
        std::vector<unsigned>& ring = r.ring[v];
        ring.push_back(start);
        for (unsigned at = start;;) {
            const auto* link = linkFrom(at);
            if (!link) break;  // the other boundary neighbour
            if (link->second == start) break;  // round the fan
            ring.push_back(link->second);
            at = link->second;
            if (ring.size() > l.size() + 1) refuse(v, "has faces that do not form one fan");
        }
        if (ring.size() != l.size() + (open ? 1u : 0u)) refuse(v, "joins more than one fan of faces");
        r.boundary[v] = open ? 1 : 0;
    }
    return r;
}

double beta(std::size_t n) { return n == 3 ? 3.0 / 16.0 : 3.0 / (8.0 * double(n)); }

// (1 − n·w)·p + w·Σ ring
glm::dvec3 oneRing(const Points& p, std::size_t v, const std::vector<unsigned>& ring, double w) {
    glm::dvec3 sum(0.0);
    for (unsigned u : ring) sum += p[u];
    return (1.0 - double(ring.size()) * w) * p[v] + w * sum;
}

// (1 − 2w)·p + w·(both boundary neighbours)
glm::dvec3 boundaryRule(const Points& p, std::size_t v, const std::vector<unsigned>& ring, double w) {
    return (1.0 - 2.0 * w) * p[v] + w * (p[ring.front()] + p[ring.back()]);
}

// Every vertex moved by its rule: boundaryRule with `boundaryWeight`, or
// oneRing with interiorWeight(valence); a vertex of no face stays.
template <class InteriorWeight>
Points moveVertices(const Points& p, const Rings& rings, double boundaryWeight, InteriorWeight interiorWeight) {
    Points out(p.size());
    for (std::size_t v = 0; v < p.size(); ++v) {
        const auto& ring = rings.ring[v];
        if (ring.empty()) out[v] = p[v];
        else if (rings.boundary[v]) out[v] = boundaryRule(p, v, ring, boundaryWeight);
        else out[v] = oneRing(p, v, ring, interiorWeight(ring.size()));
    }
    return out;
}

void refine(Points& p, Faces& faces, const std::string& context) {
    const Rings rings = buildRings(p.size(), faces, context);
    Points out = moveVertices(p, rings, 1.0 / 8.0, beta);
    // One new vertex per edge: 3/8, 3/8, 1/8, 1/8 inside, the midpoint on the boundary.
    struct Edge {
        unsigned index = 0, opposite[2] = {0, 0};
        int faces = 0;
    };
    // Edges keyed by their two vertices, numbered in the order the faces first name them.
    auto key = [](unsigned a, unsigned b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
    std::unordered_map<std::uint64_t, Edge> edges;
    edges.reserve(faces.size() * 3 / 2 + 1);
    std::vector<std::pair<unsigned, unsigned>> order;  // each edge's ends, by number
    for (const glm::uvec3& f : faces)
        for (int k = 0; k < 3; ++k) {
            const unsigned a = f[k], b = f[(k + 1) % 3];
            Edge& e = edges[key(a, b)];
            if (e.faces == 0) {
                e.index = unsigned(out.size() + order.size());
                order.emplace_back(a, b);
            }
            if (e.faces == 2)
                throw Error(fmt::format("{}: loop subdivision needs a manifold mesh: edge {}–{} has more than two faces",
                                        context, a, b));
            e.opposite[e.faces++] = f[(k + 2) % 3];
        }
    for (const auto& [a, b] : order) {
        const Edge& e = edges.at(key(a, b));
        const glm::dvec3 mid = p[a] + p[b];
        out.push_back(e.faces == 1 ? 0.5 * mid : 3.0 / 8.0 * mid + 1.0 / 8.0 * (p[e.opposite[0]] + p[e.opposite[1]]));
    }
    auto edgeVertex = [&](unsigned a, unsigned b) { return edges.at(key(a, b)).index; };
    Faces next;
    next.reserve(faces.size() * 4);
    for (const glm::uvec3& f : faces) {
        const unsigned ab = edgeVertex(f.x, f.y), bc = edgeVertex(f.y, f.z), ca = edgeVertex(f.z, f.x);
        next.emplace_back(f.x, ab, ca);
        next.emplace_back(f.y, bc, ab);
        next.emplace_back(f.z, ca, bc);
        next.emplace_back(ab, bc, ca);
    }
    p = std::move(out);
    faces = std::move(next);
}

}  // namespace

TriangleMesh loopSubdivide(const TriangleMesh& mesh, int levels, const std::string& context) {
    if (levels < 0) throw Error(context + ": 'levels' must be >= 0");
    std::size_t triangles = mesh.triangles.size();
    for (int l = 0; l < levels; ++l) {
        triangles *= 4;
        if (triangles > kMaxSubdividedTriangles)
            throw Error(fmt::format("{}: {} levels of subdivision make more than {} triangles (kdar's limit)", context,
                                    levels, kMaxSubdividedTriangles));
    }
    Points p(mesh.positions.begin(), mesh.positions.end());
    Faces faces = mesh.triangles;
    for (int l = 0; l < levels; ++l) refine(p, faces, context);

    // The limit surface, then its tangents there (pbrt's S and T).
    const Rings rings = buildRings(p.size(), faces, context);
    const Points limit =
        moveVertices(p, rings, 1.0 / 5.0, [](std::size_t n) { return 1.0 / (double(n) + 3.0 / (8.0 * beta(n))); });
    // The winding's side at each vertex (summed area-weighted face normals).
    // The tangents' cross product takes the sign of the ring's direction;
    // pbrt's rings run clockwise (each face's next face across the edge to
    // its next vertex), so its normals point against the winding, and
    // pbrt's Triangle turns the geometric normal toward them: the surface's
    // outside is the winding's back (one-sided emitters emit inward). kdar
    // keeps that orientation, and pbrt's unnormalised cross products.
    std::vector<glm::dvec3> around(p.size(), glm::dvec3(0.0));
    for (const glm::uvec3& f : faces) {
        const glm::dvec3 n = glm::cross(limit[f.y] - limit[f.x], limit[f.z] - limit[f.x]);
        for (int k = 0; k < 3; ++k) around[f[k]] += n;
    }
    TriangleMesh out;
    out.triangles = std::move(faces);
    out.positions.reserve(p.size());
    out.normals.reserve(p.size());
    const double pi = 3.14159265358979323846;
    for (std::size_t v = 0; v < p.size(); ++v) {
        out.positions.emplace_back(limit[v]);
        const auto& ring = rings.ring[v];
        const std::size_t n = ring.size();
        glm::dvec3 S(0.0), T(0.0);
        if (n == 0) {
        } else if (!rings.boundary[v]) {
            for (std::size_t j = 0; j < n; ++j) {
                S += std::cos(2.0 * pi * double(j) / double(n)) * limit[ring[j]];
                T += std::sin(2.0 * pi * double(j) / double(n)) * limit[ring[j]];
            }
        } else {
            S = limit[ring[n - 1]] - limit[ring[0]];
            if (n == 2) {
                T = limit[ring[0]] + limit[ring[1]] - 2.0 * limit[v];
            } else if (n == 3) {
                T = limit[ring[1]] - limit[v];
            } else if (n == 4) {  // regular
                T = -limit[ring[0]] + 2.0 * limit[ring[1]] + 2.0 * limit[ring[2]] - limit[ring[3]] - 2.0 * limit[v];
            } else {
                const double theta = pi / double(n - 1);
                T = std::sin(theta) * (limit[ring[0]] + limit[ring[n - 1]]);
                for (std::size_t k = 1; k + 1 < n; ++k) T += (2.0 * std::cos(theta) - 2.0) * std::sin(double(k) * theta) * limit[ring[k]];
                T = -T;
            }
        }
        glm::dvec3 nrm = glm::cross(S, T);  // zero: shaded with the geometric normal
        if (glm::dot(nrm, around[v]) > 0.0) nrm = -nrm;
        out.normals.emplace_back(nrm);
    }
    return out;
}

}  // namespace kdar
