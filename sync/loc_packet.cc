#include "sync/loc_packet.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace povscan::sync {

ByteOrder ParseByteOrder(const std::string& name, const std::string& source) {
  if (name == "big") return ByteOrder::kBig;
  if (name == "little") return ByteOrder::kLittle;
  throw Error(source, Str("unknown byte order '", name, "'; expected big | little"));
}

namespace {

void PutU64(uint64_t v, ByteOrder order, uint8_t* out) {
  for (int i = 0; i < 8; ++i) {
    const int shift = order == ByteOrder::kBig ? 8 * (7 - i) : 8 * i;
    out[i] = static_cast<uint8_t>(v >> shift);
  }
}

uint64_t GetU64(const uint8_t* in, ByteOrder order) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) {
    const int shift = order == ByteOrder::kBig ? 8 * (7 - i) : 8 * i;
    v |= static_cast<uint64_t>(in[i]) << shift;
  }
  return v;
}

std::array<double, 7> Values(const LocPacket& p) {
  const VPlusLocation& l = p.location;
  return {p.timestamp_s, l.x, l.y, l.z, l.yaw, l.pitch, l.roll};
}

}  // namespace

std::array<uint8_t, kPacketSize> EncodeLoc(const LocPacket& p, ByteOrder order) {
  std::array<uint8_t, kPacketSize> b{};
  b[0] = 'L';
  b[1] = 'O';
  b[2] = 'C';
  if (order == ByteOrder::kBig) {
    b[3] = static_cast<uint8_t>(p.index >> 8);
    b[4] = static_cast<uint8_t>(p.index & 0xFF);
  } else {
    b[3] = static_cast<uint8_t>(p.index & 0xFF);
    b[4] = static_cast<uint8_t>(p.index >> 8);
  }
  const auto v = Values(p);
  for (int i = 0; i < 7; ++i) PutU64(std::bit_cast<uint64_t>(v[i]), order, &b[5 + 8 * i]);
  return b;
}

std::array<uint8_t, kPacketSize> EncodeFinPadded() {
  std::array<uint8_t, kPacketSize> b{};
  b[0] = 'F';
  b[1] = 'I';
  b[2] = 'N';
  return b;
}

LocPacket DecodeLoc(std::span<const uint8_t, kPacketSize> b, ByteOrder order) {
  LocPacket p;
  p.index = order == ByteOrder::kBig ? static_cast<uint16_t>((b[3] << 8) | b[4])
                                     : static_cast<uint16_t>((b[4] << 8) | b[3]);
  double v[7];
  for (int i = 0; i < 7; ++i) v[i] = std::bit_cast<double>(GetU64(&b[5 + 8 * i], order));
  p.timestamp_s = v[0];
  p.location = {v[1], v[2], v[3], v[4], v[5], v[6]};
  return p;
}

bool IsFinite(const LocPacket& p) {
  for (double v : Values(p))
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace povscan::sync
