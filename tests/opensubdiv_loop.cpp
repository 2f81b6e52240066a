// opensubdiv_loop.cpp — Loop subdivision by OpenSubdiv (Debian's libosd-dev),
// the independent implementation tests/loop_subdiv_test.cpp checks kdar's
// pbrt-v4 rules against where the two schemes coincide (regular interior
// vertices). OpenSubdiv uses Loop's original weights and exact limit masks.
#include "opensubdiv_loop.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>


#include <memory>
#include <string>
#include <vector>

#include "kdar/error.h"

namespace kdar::test {

using namespace OpenSubdiv;

namespace {

// The vertex type OpenSubdiv's PrimvarRefiner interpolates (its documented
// Clear / AddWithWeight interface), in double so that the refinement's sums
// round once.
struct Point {
    double x = 0.0, y = 0.0, z = 0.0;
    void Clear(void* = nullptr) { x = y = z = 0.0; }
    void AddWithWeight(const Point& p, float w) {
        x += double(w) * p.x;
        y += double(w) * p.y;
        z += double(w) * p.z;
    }
};

}  // namespace

TriangleMesh openSubdivLoop(const TriangleMesh& mesh, int levels) {
    const std::string context = "OpenSubdiv";
    if (levels == 0) return TriangleMesh{mesh.positions, mesh.triangles, {}, {}};

    std::vector<int> perFace(mesh.triangles.size(), 3);
    std::vector<Far::Index> indices;
    indices.reserve(mesh.triangles.size() * 3);
    for (const glm::uvec3& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) indices.push_back(Far::Index(t[k]));
    Far::TopologyDescriptor desc;
    desc.numVertices = int(mesh.positions.size());
    desc.numFaces = int(mesh.triangles.size());
    desc.numVertsPerFace = perFace.data();
    desc.vertIndicesPerFace = indices.data();
    // pbrt's Loop rules keep boundary edges as creases (its boundary vertex rule).
    Sdc::Options options;
    options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    std::unique_ptr<Far::TopologyRefiner> refiner(
        Factory::Create(desc, Factory::Options(Sdc::SCHEME_LOOP, options)));
    if (!refiner) throw Error(context + ": OpenSubdiv cannot refine this mesh's topology");
    Far::TopologyRefiner::UniformOptions uniform(levels);
    uniform.fullTopologyInLastLevel = true;  // Limit() needs the last level's neighbourhoods
    refiner->RefineUniform(uniform);

    std::vector<Point> points(std::size_t(refiner->GetNumVerticesTotal()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        points[i] = Point{mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z};
    Far::PrimvarRefiner primvars(*refiner);
    Point* src = points.data();
    for (int level = 1; level <= levels; ++level) {
        Point* dst = src + refiner->GetLevel(level - 1).GetNumVertices();
        primvars.Interpolate(level, src, dst);
        src = dst;
    }
    const Far::TopologyLevel& last = refiner->GetLevel(levels);
    std::vector<Point> limit(std::size_t(last.GetNumVertices()));
    std::vector<Point> tangent1(limit.size()), tangent2(limit.size());
    primvars.Limit(src, limit, tangent1, tangent2);

    TriangleMesh out;
    out.positions.reserve(limit.size());
    for (const Point& p : limit) out.positions.emplace_back(float(p.x), float(p.y), float(p.z));
    out.triangles.reserve(std::size_t(last.GetNumFaces()));
    for (int f = 0; f < last.GetNumFaces(); ++f) {
        const Far::ConstIndexArray v = last.GetFaceVertices(f);
        out.triangles.emplace_back(unsigned(v[0]), unsigned(v[1]), unsigned(v[2]));
    }
    // Shading normals from the limit surface's tangents, as pbrt's loopsubdiv
    // gives its mesh. The sign of the tangents' cross product depends on how
    // each vertex's ring is ordered, so every normal is turned to the side of
    // the faces around it (their summed area-weighted normals: the winding).
    std::vector<glm::dvec3> around(limit.size(), glm::dvec3(0.0));
    for (const glm::uvec3& t : out.triangles) {
        const glm::dvec3 p0(out.positions[t.x]), p1(out.positions[t.y]), p2(out.positions[t.z]);
        const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
        for (int k = 0; k < 3; ++k) around[t[k]] += n;
    }
    out.normals.reserve(limit.size());
    for (std::size_t i = 0; i < limit.size(); ++i) {
        const glm::dvec3 a(tangent1[i].x, tangent1[i].y, tangent1[i].z), b(tangent2[i].x, tangent2[i].y, tangent2[i].z);
        glm::dvec3 n = glm::cross(a, b);
        const double len = glm::length(n);
        n = len > 0.0 ? n / len : glm::dvec3(0.0);  // zero: shaded with the geometric normal
        if (glm::dot(n, around[i]) < 0.0) n = -n;
        out.normals.emplace_back(n);
    }
    return out;
}

}  // namespace kdar::test
