# Coupling kernels: mapping (each scheme) and exchange + forces for the paper's beds.
cgc_add_bench(bench_coupling SOURCES bench_coupling.cpp LIBS coupler_core)
