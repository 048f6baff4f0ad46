#pragma once
// Process-wide memory policy of the executables.

namespace cgc::plumbing {

/// Keeps large freed blocks in the heap instead of returning them to the system. glibc
/// hands blocks above 128 KiB back with munmap, so every message's fresh buffers page
/// fault again: packing and parsing a 10k-particle State ran 60x slower that way
/// (bench_messaging state_codec). Blocks up to 512 MiB come from the heap, and up to
/// 128 MiB of freed memory stays at its top: a 2 mm bed's messages (14-30 MB) are reused,
/// and a 10^7-grain run's 480 MB States go back (1 GiB kept raised dem_service's peak by
/// 0.2 GB there; docs/SCALING.md). Call once at the start of every process.
void keep_large_blocks_in_heap();

}  // namespace cgc::plumbing
