# film tests: EXR/PNG output and input, atomic writes, image comparison.
target_sources(kdar_tests PRIVATE
  compare_metrics_test.cpp
  exr_atomic_test.cpp
  exr_bounds_test.cpp
  exr_roundtrip_test.cpp
  output_set_test.cpp
  png_preview_test.cpp
)
# The tests inspect files with OpenEXR and libpng directly.
target_link_libraries(kdar_tests PRIVATE OpenEXR::OpenEXR PNG::PNG)
