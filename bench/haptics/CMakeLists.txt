# Benchmarks of haptics/.
