# Fragments per area: target_sources(kdar_cpu_reference PRIVATE ...) lines are added by each kernel.
