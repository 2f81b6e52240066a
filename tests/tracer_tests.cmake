# tracer tests: target_sources(kdar_tests PRIVATE ...)
target_sources(kdar_tests PRIVATE
  tracer_closed_form_test.cpp
  tracer_compare_test.cpp
  tracer_shading_test.cpp
  tracer_path_test.cpp
  tracer_fresnel_test.cpp
  tracer_envmap_test.cpp
  tracer_materials_test.cpp
  tracer_anisotropic_test.cpp
  tracer_texture_test.cpp
  tracer_texture_mapping_test.cpp
  tracer_alpha_test.cpp
  max_component_test.cpp
  white_balance_test.cpp
  tracer_normals_test.cpp
  tracer_quadrics_test.cpp
  tracer_spot_test.cpp
  tracer_image_lights_test.cpp
  camera_orthographic_test.cpp
  camera_spherical_test.cpp
  camera_realistic_test.cpp
  tracer_layered_test.cpp
  trace_features_test.cpp
)
