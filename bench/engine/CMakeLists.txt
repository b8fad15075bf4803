# Benchmarks of engine/: the coupled step against Bullet's bare step (run by hand, see BENCHMARKS.md).
