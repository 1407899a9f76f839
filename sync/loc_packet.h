#pragma once
// The paper's wire format (Borangiu et al. 2008, section 2): fixed-length packets, each a robot
// location latched at one laser frame, sent from the V+ controller to the Encoder Latching Server.
//
//   bytes 0-2   ASCII "LOC" (4C 4F 43)
//   bytes 3-4   16-bit unsigned zero-based packet index (wraps modulo 65536)
//   bytes 5-60  7 IEEE-754 doubles: timestamp (s), x, y, z (mm), yaw, pitch, roll (deg, Z-Y-Z)
//
// Big-endian by default, as V+'s $INTB and $DBLB produce; little-endian is an option. The end of
// transmission is "FIN" (46 49 4E), bare or padded with zeros to 61 bytes.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "core/pose.h"

namespace povscan::sync {

/// Bytes in one LOC packet (and in a padded FIN).
inline constexpr size_t kPacketSize = 61;

/// Byte order of the 16-bit index and the doubles.
enum class ByteOrder { kBig, kLittle };

/// Parses "big" or "little"; throws Error(source, ...) otherwise.
ByteOrder ParseByteOrder(const std::string& name, const std::string& source);

/// One latched location as sent on the wire.
struct LocPacket {
  uint16_t index{0};       ///< Zero-based packet index modulo 65536.
  double timestamp_s{0};   ///< V+ timer at latching, s.
  VPlusLocation location;  ///< x, y, z (mm), yaw, pitch, roll (deg).
};

/// Encodes a LOC packet.
std::array<uint8_t, kPacketSize> EncodeLoc(const LocPacket& packet,
                                           ByteOrder order = ByteOrder::kBig);

/// The FIN marker, padded with zeros to kPacketSize (the simulator's form).
std::array<uint8_t, kPacketSize> EncodeFinPadded();

/// Decodes bytes [0, 61) of a LOC packet; the caller has checked the "LOC" signature.
LocPacket DecodeLoc(std::span<const uint8_t, kPacketSize> bytes, ByteOrder order = ByteOrder::kBig);

/// True if all seven doubles of the packet are finite.
bool IsFinite(const LocPacket& packet);

}  // namespace povscan::sync
