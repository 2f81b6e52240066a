# kdar_shaders: the header-only kernel math shared by GLSL and C++ (include
# "shaders/X.h" from C++), and kdar_spirv: every compute kernel compiled to
# SPIR-V and embedded.
add_library(kdar_shaders INTERFACE)
target_include_directories(kdar_shaders INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cpu_reference)
target_link_libraries(kdar_shaders INTERFACE glm::glm)

# Every compute kernel, explicitly. Compiling them is also the test that the
# shared headers are valid GLSL.
set(KDAR_KERNELS
  selftest.comp
  kd_gen_error.comp
  kd_gen_plan.comp
  kd_select.comp
  kd_throw.comp
  kd_throw_one.comp
  kd_trace.comp
  kd_trace_list.comp
  kd_insert.comp
  kd_insert_direct.comp
  kd_noise.comp
  kd_splat_samples.comp
  kd_splat_leaves.comp
  kd_splat_pixels.comp
)
add_library(kdar_spirv STATIC)
kdar_embed_shaders(TARGET kdar_spirv SOURCES ${KDAR_KERNELS})
target_include_directories(kdar_spirv PUBLIC ${PROJECT_SOURCE_DIR})
