cgc_add_bench(bench_messaging SOURCES bench_messaging.cpp LIBS cgc_plumbing Threads::Threads)
