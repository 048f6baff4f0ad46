#pragma once
// Process-wide memory policy of the executables.

namespace cgc::plumbing {

/// Keeps large freed blocks in the heap instead of returning them to the system. glibc
/// hands blocks above 128 KiB back with munmap, so every message's fresh buffers page
/// fault again: packing and parsing a 10k-particle State ran 60x slower that way
/// (bench_messaging state_codec). Call once at the start of every process.
void keep_large_blocks_in_heap();

}  // namespace cgc::plumbing
