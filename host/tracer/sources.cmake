# tracer: target_sources(kdar_host PRIVATE tracer/...) — every file named explicitly.
