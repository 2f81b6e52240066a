# film: image output (EXR, PNG preview), input and comparison — every file named explicitly.
target_sources(kdar_host PRIVATE
  film/color_matrix.cpp
  film/compare.cpp
  film/exr_header_scan.cpp
  film/exr_io.cpp
  film/image_check.cpp
  film/output_file.cpp
  film/png_preview.cpp
  film/temp_registry.cpp
)
