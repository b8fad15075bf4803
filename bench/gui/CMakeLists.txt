# Benchmarks of gui/.
