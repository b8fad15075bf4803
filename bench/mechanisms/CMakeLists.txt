# Benchmarks of mechanisms/.
