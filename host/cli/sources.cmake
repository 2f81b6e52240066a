target_sources(kdar PRIVATE
  cli/main.cpp
  cli/cmd_render.cpp
  cli/job_options.cpp
  cli/cmd_info.cpp
  cli/cmd_compare.cpp
  cli/cmd_crosscheck.cpp
  cli/cmd_bench.cpp
  cli/cmd_bench_grid.cpp
  cli/cmd_bench_ranks.cpp
  cli/cmd_reference.cpp
  cli/reference_cache.cpp
  cli/default_scene.cpp
  cli/progress.cpp
  cli/report.cpp
)
target_compile_definitions(kdar PRIVATE KDAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
