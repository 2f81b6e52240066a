# vulkan tests: target_sources(kdar_tests PRIVATE ...)
