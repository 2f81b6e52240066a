# libFuzzer targets for kdar's hostile-input readers (docs/fuzzing.md):
#   kdar_fuzz_pbrt  the pbrt scene parser from text (parseSceneString)
#   kdar_fuzz_ply   the PLY reader from bytes (parsePly)
#   kdar_fuzz_exr   the EXR reader `kdar compare` uses (readExr)
# Only with -DKDAR_FUZZ=ON and clang; the top-level CMakeLists.txt then builds
# nothing else, so no Vulkan, Embree or shader compilation is involved.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "KDAR_FUZZ=ON needs clang for libFuzzer: configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (docs/fuzzing.md)")
endif()

find_package(glm CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)

# Every kdar source in a fuzzer carries coverage (fuzzer-no-link), ASan and
# UBSan; a UBSan report aborts (no-recover) so that libFuzzer records it as a crash.
set(KDAR_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined)
add_library(kdar_fuzz_flags INTERFACE)
target_compile_options(kdar_fuzz_flags INTERFACE ${KDAR_FUZZ_SANITIZE} -fsanitize=fuzzer-no-link
                                                 -g -fno-omit-frame-pointer)
target_link_options(kdar_fuzz_flags INTERFACE ${KDAR_FUZZ_SANITIZE})
target_include_directories(kdar_fuzz_flags INTERFACE
  ${PROJECT_SOURCE_DIR}/host ${PROJECT_SOURCE_DIR}/host/include)

# The scene parser and PLY reader: the same source list as kdar_host.
include(${PROJECT_SOURCE_DIR}/host/scene/sources.cmake)
add_library(kdar_fuzz_scene STATIC ${KDAR_SCENE_SOURCES})
target_link_libraries(kdar_fuzz_scene PUBLIC kdar_fuzz_flags glm::glm fmt::fmt ZLIB::ZLIB)

# readExr and what exr_io.cpp needs to link (its writer side uses AtomicOutput).
set(film ${PROJECT_SOURCE_DIR}/host/film)
add_library(kdar_fuzz_exr_io STATIC
  ${film}/exr_header_scan.cpp ${film}/exr_io.cpp ${film}/image_check.cpp ${film}/output_file.cpp ${film}/temp_registry.cpp)
target_link_libraries(kdar_fuzz_exr_io PUBLIC kdar_fuzz_flags OpenEXR::OpenEXR OpenEXR::OpenEXRCore)

add_library(kdar_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(kdar_fuzz_support PUBLIC kdar_fuzz_flags)

function(kdar_add_fuzzer name source lib)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${lib} kdar_fuzz_support)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

kdar_add_fuzzer(kdar_fuzz_pbrt fuzz_pbrt.cpp kdar_fuzz_scene)
kdar_add_fuzzer(kdar_fuzz_ply fuzz_ply.cpp kdar_fuzz_scene)
kdar_add_fuzzer(kdar_fuzz_exr fuzz_exr.cpp kdar_fuzz_exr_io)
add_custom_target(kdar_fuzzers DEPENDS kdar_fuzz_pbrt kdar_fuzz_ply kdar_fuzz_exr)
