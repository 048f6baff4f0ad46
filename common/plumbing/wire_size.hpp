#pragma once
// The sizes of the wire's messages, without the wire's types: for the scene's checks
// (coupler --check), which see no Protobuf, and for ZMQ_MAXMSGSIZE (transport.hpp).
#include <cstdint>
#include <limits>

namespace cgc::plumbing {

/// The largest message the wire format can carry: protobuf parses at most 2 GiB - 1 bytes.
constexpr std::int64_t kWireLimitBytes = std::numeric_limits<std::int32_t>::max();

/// The largest part of a checkpoint image in one message (CheckpointState, Restore): an
/// image arriving in many parts keeps the link's heartbeats flowing, and none outgrows the
/// wire's limit.
constexpr std::size_t kImagePart = std::size_t{4} << 20;

/// The largest message of the protocol in either direction for a scene of `particles`
/// particles and `cells` gas cells, with `other_doubles` further doubles (the inflow
/// schedule): 12 doubles and a changed-id per particle (DemSetup carries 11), 8 doubles
/// per cell (Fields carries 7), and 1 MiB for the scalars, texts and tags around them; at
/// least a part of a checkpoint image (kImagePart) and that 1 MiB.
/// Beyond kWireLimitBytes when the scene cannot be sent at all (saturated, not wrapped).
std::uint64_t largest_message_bytes(std::uint64_t particles, std::uint64_t cells, std::uint64_t other_doubles = 0);

}  // namespace cgc::plumbing
