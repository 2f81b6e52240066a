# tracer: target_sources(kdar_host PRIVATE tracer/...) — every file named explicitly.
target_sources(kdar_host PRIVATE
  tracer/bvh_build.cpp
  tracer/embree_device.cpp
  tracer/embree_tracer.cpp
  tracer/gpu_scene.cpp
  tracer/gpu_textures.cpp
  tracer/image_lights.cpp
  tracer/perlin.cpp
  tracer/png_raw.cpp
  tracer/scene_integrand.cpp
  tracer/synthetic_scene.cpp
  tracer/texture_images.cpp
  tracer/trace_features.cpp
)
