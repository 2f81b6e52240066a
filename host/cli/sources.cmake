target_sources(kdar PRIVATE
  cli/main.cpp
)
