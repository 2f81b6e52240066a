target_sources(kdar_host PRIVATE
  scene/derive_space.cpp
  scene/input_file.cpp
  scene/pbrt_lexer.cpp
  scene/pbrt_params.cpp
  scene/pbrt_spectra.cpp
  scene/pbrt_parser.cpp
  scene/pbrt_shapes.cpp
  scene/pbrt_materials.cpp
  scene/pbrt_lights.cpp
  scene/ply_reader.cpp
  scene/transform.cpp
)
