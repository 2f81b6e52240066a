// loop_subdiv_test.cpp — Shape "loopsubdiv" (host/scene/loop_subdiv.cpp,
// pbrt-v4's rules) against hand-derived values and against OpenSubdiv:
// each level quadruples the triangles; a planar mesh stays in its plane; a
// square's corner after 3 levels is where pbrt's rules put it (its boundary
// is refined as a cubic B-spline, 3/4 and 1/8 each level, then pushed to
// pbrt's limit 3/5, 1/5: 107/640, not the B-spline's 1/6); a hexagonal fan's
// limit at 0 levels is pbrt's γ = 1/12 mask inside and 3/5, 1/5 on the rim; on
// a torus of valence-6 vertices, where Warren's and Loop's weights coincide,
// the surface is OpenSubdiv's; a closed icosahedron's limit is nearly round,
// keeps its winding, and has nearly radial normals pointing against it
// (pbrt's rings run clockwise: its loopsubdiv surfaces face inward).
#include <gtest/gtest.h>

#include <cmath>

#include "kdar/error.h"
#include "scene/loop_subdiv.h"
#include "scene/pbrt_parser.h"
#include "opensubdiv_loop.h"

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
    EXPECT_EQ(same.triangles, square().triangles) << "0 levels: the control mesh, on its limit surface";
}

TEST(LoopSubdiv, ABoundaryCornerGoesWherePbrtsRulesPutIt) {
    const TriangleMesh m = loopSubdivide(square(), 3, "test");
    // Corner (0, 0) with boundary neighbours (1, 0), (0, 1): 1/8, 5/32, 21/128
    // after each level (neighbours the edge midpoints), then 3/5·21/128 +
    // 1/5·(15/64 + 7/64) = 107/640.
    const float c = 107.0f / 640.0f;
    for (const glm::vec2 want : {glm::vec2(c, c), glm::vec2(1.0f - c, 1.0f - c)}) {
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

TEST(LoopSubdiv, ZeroLevelsPushAFanToPbrtsLimit) {
    TriangleMesh fan;
    fan.positions.push_back({0, 0, 1});
    for (int k = 0; k < 6; ++k)
        fan.positions.push_back({float(std::cos(k * M_PI / 3)), float(std::sin(k * M_PI / 3)), 0.0f});
    for (unsigned k = 0; k < 6; ++k) fan.triangles.push_back({0u, 1u + k, 1u + (k + 1) % 6});
    const TriangleMesh m = loopSubdivide(fan, 0, "test");
    // The centre (valence 6, γ = 1/(6 + 3/(8·1/16)) = 1/12): half itself, half the rim's mean.
    EXPECT_NEAR(m.positions[0].z, 0.5f, 1e-6f);
    EXPECT_NEAR(glm::length(glm::vec2(m.positions[0])), 0.0f, 1e-6f);
    // A rim vertex: 3/5 itself + 1/5 each rim neighbour = 4/5 of its radius (cos 60° = 1/2).
    for (int k = 1; k <= 6; ++k) {
        EXPECT_NEAR(glm::length(glm::vec2(m.positions[k])), 0.8f, 1e-6f) << k;
        EXPECT_NEAR(m.positions[k].z, 0.0f, 1e-6f);
    }
    EXPECT_NEAR(glm::normalize(m.normals[0]).z, -1.0f, 1e-6f) << "the centre's normal is the fan's axis (against the winding)";
}

// A torus of 8 × 6 quads split the same way: every vertex has 6 neighbours.
TriangleMesh torus() {
    TriangleMesh m;
    const int nu = 8, nv = 6;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
            m.positions.push_back({float((2 + std::cos(v)) * std::cos(u)), float((2 + std::cos(v)) * std::sin(u)),
                                   float(std::sin(v))});
        }
    auto at = [&](int i, int j) { return unsigned(((i + nu) % nu) * nv + (j + nv) % nv); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

TEST(LoopSubdiv, ARegularMeshIsOpenSubdivsLoopSurface) {
    for (int levels : {1, 2}) {
        const TriangleMesh ours = loopSubdivide(torus(), levels, "test");
        const TriangleMesh osd = test::openSubdivLoop(torus(), levels);
        ASSERT_EQ(ours.triangles.size(), osd.triangles.size());
        // The vertices may be numbered differently: each of ours has one of OpenSubdiv's at its place.
        ASSERT_EQ(ours.positions.size(), osd.positions.size());
        for (std::size_t i = 0; i < ours.positions.size(); ++i) {
            float best = 1e9f;
            std::size_t match = 0;
            for (std::size_t k = 0; k < osd.positions.size(); ++k) {
                const float d = glm::length(ours.positions[i] - osd.positions[k]);
                if (d < best) best = d, match = k;
            }
            EXPECT_LT(best, 2e-6f) << "vertex " << i << " at level " << levels;
            // pbrt's tangents (the ring weighted by cos and sin of 2πk/n)
            // and OpenSubdiv's limit tangent masks differ slightly: measured
            // within 0.6° on this torus.
            // (pbrt's point against the winding, OpenSubdiv's here along it.)
            EXPECT_LT(glm::dot(glm::normalize(ours.normals[i]), osd.normals[match]), -0.9998f) << "vertex " << i;
        }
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
    EXPECT_LT(hi / lo, 1.035f) << lo << " … " << hi;  // Warren's weights at valence 5: 3.0 % out of round
    EXPECT_LT(hi, 1.9022f) << "inside the control mesh's circumsphere (radius √(1 + φ²))";
    for (const glm::uvec3& t : m.triangles) {
        const glm::vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0f;
        const glm::vec3 n = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
        EXPECT_GT(glm::dot(n, c), 0.0f);
    }
    // Its limit normals (the shading normals) are nearly radial and point
    // inward, against the winding, as pbrt's clockwise rings make them.
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (std::size_t i = 0; i < m.normals.size(); ++i)
        EXPECT_LT(glm::dot(glm::normalize(m.normals[i]), glm::normalize(m.positions[i])), -0.99f) << "vertex " << i;
}

TEST(LoopSubdiv, TheShapeParsesWithItsNormalsAndRefusesBadLevels) {
    const std::string head = "WorldBegin\nShape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0] "
                             "\"integer indices\" [0 1 2 0 2 3]";
    const Scene s = parseSceneString(head + " \"integer levels\" 2\nLightSource \"point\"\n", "sub.pbrt");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_EQ(s.shapes[0].mesh.triangles.size(), 32u);
    EXPECT_TRUE(s.approximations.empty()) << "pbrt's own rules: " << s.approximations.front();
    // The limit surface's shading normals come with it: a flat square's are
    // its plane's, against the winding (pbrt's orientation).
    ASSERT_EQ(s.shapes[0].mesh.normals.size(), s.shapes[0].mesh.positions.size());
    for (const glm::vec3& n : s.shapes[0].mesh.normals) {
        const glm::vec3 u = glm::normalize(n);
        EXPECT_NEAR(u.x, 0.0f, 1e-6f);
        EXPECT_NEAR(u.y, 0.0f, 1e-6f);
        EXPECT_NEAR(u.z, -1.0f, 1e-6f);
    }
    EXPECT_EQ(parseSceneString(head + "\nLightSource \"point\"\n", "sub.pbrt").shapes[0].mesh.triangles.size(), 128u)
        << "pbrt's default: 3 levels";
    // Three faces on one edge, and two faces wound against each other: not a manifold pbrt's rules can refine.
    for (const char* mesh : {"[0 0 0 1 0 0 0 1 0 0 -1 0 0 0 1] \"integer indices\" [0 1 2 0 1 3 0 1 4]",
                             "[0 0 0 1 0 0 0 1 0 1 1 0] \"integer indices\" [0 1 2 1 2 3]"}) {
        try {
            parseSceneString(std::string("WorldBegin\nShape \"loopsubdiv\" \"point3 P\" ") + mesh + "\n", "sub.pbrt");
            ADD_FAILURE() << mesh << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("sub.pbrt:2:"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("manifold"), std::string::npos) << e.what();
        }
    }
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
