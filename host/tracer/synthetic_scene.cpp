// synthetic_scene.cpp — see synthetic_scene.h.
#include "tracer/synthetic_scene.h"

#include <random>

#include "scene/transform.h"

namespace kdar {

Scene makeSyntheticScene(const SyntheticSceneOptions& o) {
    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    auto in = [&](float a, float b) { return a + (b - a) * U(rng); };
    Scene scene;
    Material diffuse;
    diffuse.name = "diffuse";
    Material metal;
    metal.kind = MaterialKind::Conductor;
    metal.specular = glm::vec3(0.9f, 0.6f, 0.3f);
    metal.roughness = 0.3f;
    metal.name = "metal";
    Material coated;
    coated.kind = MaterialKind::CoatedDiffuse;
    coated.reflectance = glm::vec3(0.2f, 0.5f, 0.7f);
    coated.roughness = 0.2f;
    coated.name = "coated";
    scene.materials = {diffuse, metal, coated};

    auto motion = [&](const glm::vec3& centre, float scale) {
        AnimatedTransform at;
        at.start = pbrtTranslate(centre) * pbrtScale(glm::vec3(scale));
        at.end = at.start;
        if (o.moving) {
            glm::vec3 d(in(-1.0f, 1.0f), in(-1.0f, 1.0f), in(-1.0f, 1.0f));
            glm::mat4 r = o.rotating ? pbrtRotate(in(10.0f, 120.0f), glm::vec3(in(-1, 1), in(-1, 1), 1.0f))
                                     : glm::mat4(1.0f);
            at.end = pbrtTranslate(centre + d) * r * pbrtScale(glm::vec3(scale * in(0.7f, 1.4f), scale * in(0.7f, 1.4f),
                                                                           scale * in(0.7f, 1.4f)));
        }
        return at;
    };

    int perMesh = o.meshes > 0 ? (o.triangles + o.meshes - 1) / o.meshes : 0;
    for (int m = 0, made = 0; m < o.meshes && made < o.triangles; ++m) {
        Shape s;
        s.kind = ShapeKind::Triangles;
        s.material = m % 3;
        s.where = "synthetic mesh " + std::to_string(m);
        for (int k = 0; k < perMesh && made < o.triangles; ++k, ++made) {
            glm::vec3 c(in(-3.0f, 3.0f), in(-3.0f, 3.0f), in(-3.0f, 3.0f));
            uint32_t base = uint32_t(s.mesh.positions.size());
            for (int v = 0; v < 3; ++v)
                s.mesh.positions.push_back(c + glm::vec3(in(-0.8f, 0.8f), in(-0.8f, 0.8f), in(-0.8f, 0.8f)));
            s.mesh.triangles.push_back(glm::uvec3(base, base + 1, base + 2));
        }
        s.objectToWorld = motion(glm::vec3(in(-2.0f, 2.0f), in(-2.0f, 2.0f), in(-2.0f, 2.0f)), 1.0f);
        scene.shapes.push_back(std::move(s));
    }
    for (int k = 0; k < o.spheres; ++k) {
        Shape s;
        s.kind = ShapeKind::Sphere;
        s.radius = in(0.2f, 0.8f);
        s.material = k % 3;
        s.where = "synthetic sphere " + std::to_string(k);
        s.objectToWorld = motion(glm::vec3(in(-6.0f, 6.0f), in(-6.0f, 6.0f), in(-6.0f, 6.0f)), in(0.8f, 1.2f));
        if (o.areaLight && k == 0) s.emission = glm::vec3(4.0f, 3.5f, 3.0f);
        scene.shapes.push_back(std::move(s));
    }
    Light point;
    point.kind = LightKind::Point;
    point.position = glm::vec3(3.0f, 9.0f, -6.0f);
    point.radiance = glm::vec3(60.0f);
    point.where = "synthetic point light";
    scene.lights.push_back(point);

    glm::mat4 camFromWorld(1.0f);
    pbrtLookAt(glm::vec3(0.0f, 2.0f, -18.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f), camFromWorld);
    scene.camera.cameraToWorld.start = scene.camera.cameraToWorld.end = glm::inverse(camFromWorld);
    scene.camera.fovDegrees = 45.0f;
    return scene;
}

}  // namespace kdar
