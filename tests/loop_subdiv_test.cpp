// loop_subdiv_test.cpp — Shape "loopsubdiv" (host/scene/loop_subdiv.cpp through
// OpenSubdiv) against properties of Loop subdivision that do not depend on the
// implementation: each level quadruples the triangles; a planar mesh stays in
// its plane; a boundary follows the cubic B-spline of the boundary polygon (the
// standard Loop boundary rule OpenSubdiv implements; pbrt-v4 differs there), so
// a square's corner moves to its limit (2/3)·v + (1/6)·(each boundary
// neighbour); a closed regular icosahedron's limit is nearly round and keeps
// its outward orientation; 0 levels is the control mesh itself.
#include <gtest/gtest.h>

#include <cmath>

#include "kdar/error.h"
#include "scene/loop_subdiv.h"
#include "scene/pbrt_parser.h"

namespace kdar {
namespace {

TriangleMesh square() {  // the unit square as two triangles facing +z
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.triangles = {{0u, 1u, 2u}, {0u, 2u, 3u}};
    return m;
}

TriangleMesh icosahedron() {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    TriangleMesh m;
    m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                   {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    return m;
}

TEST(LoopSubdiv, EachLevelQuadruplesTheTrianglesAndAPlaneStaysFlat) {
    for (int levels : {1, 2, 4}) {
        const TriangleMesh m = loopSubdivide(square(), levels, "test");
        EXPECT_EQ(m.triangles.size(), 2u << (2 * levels));
        for (const glm::vec3& p : m.positions) EXPECT_EQ(p.z, 0.0f);
        for (const glm::uvec3& t : m.triangles) {
            for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], m.positions.size());
            const glm::vec3 n = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
            EXPECT_GT(n.z, 0.0f) << "the control mesh's orientation";
        }
    }
    const TriangleMesh same = loopSubdivide(square(), 0, "test");
    EXPECT_EQ(same.positions, square().positions);
    EXPECT_EQ(same.triangles, square().triangles);
}

TEST(LoopSubdiv, ABoundaryCornerGoesToTheCubicBSplineLimit) {
    const TriangleMesh m = loopSubdivide(square(), 3, "test");
    // Corner (0, 0) between boundary neighbours (1, 0) and (0, 1): (1/6, 1/6).
    for (const glm::vec2 want : {glm::vec2(1.0f / 6, 1.0f / 6), glm::vec2(5.0f / 6, 5.0f / 6)}) {
        float best = 1e9f;
        for (const glm::vec3& p : m.positions) best = std::min(best, glm::length(glm::vec2(p) - want));
        EXPECT_LT(best, 1e-6f) << want.x << " " << want.y;
    }
    // Nothing leaves the control polygon's convex hull.
    for (const glm::vec3& p : m.positions) {
        EXPECT_GE(p.x, -1e-6f);
        EXPECT_LE(p.x, 1.0f + 1e-6f);
    }
}

TEST(LoopSubdiv, AClosedIcosahedronBecomesNearlyRoundAndStaysOutward) {
    const TriangleMesh m = loopSubdivide(icosahedron(), 3, "test");
    EXPECT_EQ(m.triangles.size(), 20u * 64u);
    float lo = 1e9f, hi = 0.0f;
    for (const glm::vec3& p : m.positions) {
        lo = std::min(lo, glm::length(p));
        hi = std::max(hi, glm::length(p));
    }
    EXPECT_LT(hi / lo, 1.03f) << lo << " … " << hi;
    EXPECT_LT(hi, 1.9022f) << "inside the control mesh's circumsphere (radius √(1 + φ²))";
    for (const glm::uvec3& t : m.triangles) {
        const glm::vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0f;
        const glm::vec3 n = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
        EXPECT_GT(glm::dot(n, c), 0.0f);
    }
    // Its limit normals (the shading normals) are unit, outward and nearly radial.
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (std::size_t i = 0; i < m.normals.size(); ++i) {
        EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f);
        EXPECT_GT(glm::dot(m.normals[i], glm::normalize(m.positions[i])), 0.99f) << "vertex " << i;
    }
}

TEST(LoopSubdiv, TheShapeParsesRecordsItsNormalsAndRefusesBadLevels) {
    const std::string head = "WorldBegin\nShape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0] "
                             "\"integer indices\" [0 1 2 0 2 3]";
    const Scene s = parseSceneString(head + " \"integer levels\" 2\nLightSource \"point\"\n", "sub.pbrt");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_EQ(s.shapes[0].mesh.triangles.size(), 32u);
    bool recorded = false;
    for (const std::string& a : s.approximations) recorded |= a.find("sub.pbrt:2: ") == 0 && a.find("OpenSubdiv") != std::string::npos;
    EXPECT_TRUE(recorded);
    // The limit surface's shading normals come with it: a flat square's are its plane's, on the winding's side.
    ASSERT_EQ(s.shapes[0].mesh.normals.size(), s.shapes[0].mesh.positions.size());
    for (const glm::vec3& n : s.shapes[0].mesh.normals) {
        EXPECT_NEAR(n.x, 0.0f, 1e-6f);
        EXPECT_NEAR(n.y, 0.0f, 1e-6f);
        EXPECT_NEAR(n.z, 1.0f, 1e-6f);
    }
    EXPECT_EQ(parseSceneString(head + "\nLightSource \"point\"\n", "sub.pbrt").shapes[0].mesh.triangles.size(), 128u)
        << "pbrt's default: 3 levels";
    for (const char* bad : {"-1", "40"}) {
        try {
            parseSceneString(head + " \"integer levels\" " + bad + "\n", "sub.pbrt");
            ADD_FAILURE() << "levels " << bad << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("sub.pbrt:2:"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("levels"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace kdar
