# scaleout/: a render spread over workers (docs/scale-out.md).
target_sources(kdar_host PRIVATE scaleout/thread_exchange.cpp)
