# sampler: target_sources(kdar_host PRIVATE sampler/...) — every file named explicitly.
