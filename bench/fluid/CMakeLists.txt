# Gas-model kernels: one fluid step of `mac` (and `plug_flow`) on the paper's box at three
# resolutions, with the pressure iterations as a counter.
cgc_add_bench(bench_fluid SOURCES bench_fluid.cpp LIBS fluid_core)
