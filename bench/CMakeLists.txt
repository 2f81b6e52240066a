# Benchmarks are run by hand or by `kdar bench`, never as timed tests.
