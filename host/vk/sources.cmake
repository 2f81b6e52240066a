# vk: target_sources(kdar_host PRIVATE vk/...) — every file named explicitly.
