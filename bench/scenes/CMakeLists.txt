# Benchmarks of scenes/.
