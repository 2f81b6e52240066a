# film: target_sources(kdar_host PRIVATE film/...) — every file named explicitly.
