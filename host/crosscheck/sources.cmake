# crosscheck: the GPU path vs the C++ reference, bitwise (`kdar crosscheck`).
# Appends to kdar_host; include_guard so that including it from host/CMakeLists.txt
# and from tests/vulkan_tests.cmake adds the sources once.
include_guard(GLOBAL)
target_sources(kdar_host PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/crosscheck.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wave_crosscheck.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render_crosscheck.cpp)
