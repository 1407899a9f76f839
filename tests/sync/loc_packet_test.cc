#include "sync/loc_packet.h"

#include <cmath>

#include "sync/stream_decoder.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::sync {
namespace {

// Written out by hand from the table in the issue / paper: "LOC", index 0x0102, then
// 1.5, 100, -2, 0.25, 90, 180, -45 as IEEE-754 doubles.
const uint8_t kGoldenBig[61] = {
    0x4C, 0x4F, 0x43, 0x01, 0x02,                    // LOC, index 258
    0x3F, 0xF8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 1.5 s
    0x40, 0x59, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // x = 100
    0xC0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // y = -2
    0x3F, 0xD0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // z = 0.25
    0x40, 0x56, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00,  // yaw = 90
    0x40, 0x66, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00,  // pitch = 180
    0xC0, 0x46, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00,  // roll = -45
};

LocPacket Golden() {
  LocPacket p;
  p.index = 0x0102;
  p.timestamp_s = 1.5;
  p.location = {100, -2, 0.25, 90, 180, -45};
  return p;
}

TEST(LocPacketTest, BigEndianGoldenBytes) {
  const auto b = EncodeLoc(Golden(), ByteOrder::kBig);
  ASSERT_EQ(b.size(), 61u);
  for (size_t i = 0; i < 61; ++i) EXPECT_EQ(b[i], kGoldenBig[i]) << "byte " << i;
}

TEST(LocPacketTest, LittleEndianReversesEachField) {
  const auto b = EncodeLoc(Golden(), ByteOrder::kLittle);
  EXPECT_EQ(b[0], 'L');
  EXPECT_EQ(b[3], 0x02);
  EXPECT_EQ(b[4], 0x01);
  for (int f = 0; f < 7; ++f)
    for (int i = 0; i < 8; ++i) EXPECT_EQ(b[5 + 8 * f + i], kGoldenBig[5 + 8 * f + 7 - i]);
}

TEST(LocPacketTest, DecodeInvertsEncode) {
  for (auto order : {ByteOrder::kBig, ByteOrder::kLittle}) {
    const auto b = EncodeLoc(Golden(), order);
    const LocPacket p = DecodeLoc(std::span<const uint8_t, 61>(b.data(), 61), order);
    EXPECT_EQ(p.index, 0x0102);
    EXPECT_EQ(p.timestamp_s, 1.5);
    EXPECT_EQ(p.location.y, -2);
    EXPECT_EQ(p.location.roll, -45);
    EXPECT_TRUE(IsFinite(p));
  }
  LocPacket bad = Golden();
  bad.location.z = std::nan("");
  EXPECT_FALSE(IsFinite(bad));
}

TEST(LocPacketTest, FinIsPaddedTo61Bytes) {
  const auto f = EncodeFinPadded();
  EXPECT_EQ(f[0], 0x46);
  EXPECT_EQ(f[1], 0x49);
  EXPECT_EQ(f[2], 0x4E);
  for (size_t i = 3; i < 61; ++i) EXPECT_EQ(f[i], 0);
}

// A stream of n packets with indices start.. (mod 65536), then padded FIN.
std::vector<uint8_t> Stream(int n, int start = 0) {
  std::vector<uint8_t> s;
  for (int i = 0; i < n; ++i) {
    LocPacket p;
    p.index = static_cast<uint16_t>((start + i) & 0xFFFF);
    p.timestamp_s = 0.01 * i;
    p.location = {double(i), 2, 3, 4, 5, 6};
    const auto b = EncodeLoc(p);
    s.insert(s.end(), b.begin(), b.end());
  }
  const auto f = EncodeFinPadded();
  s.insert(s.end(), f.begin(), f.end());
  return s;
}

TEST(StreamDecoderTest, EverySplitOffsetGivesTheSameResult) {
  const auto s = Stream(5);
  for (size_t k = 0; k <= s.size(); ++k) {
    StreamDecoder d;
    std::vector<uint64_t> seqs;
    auto cb = [&](const DecodedLocation& l) {
      seqs.push_back(l.sequence);
      EXPECT_EQ(l.packet.location.x, double(l.sequence));
    };
    d.Feed(std::span<const uint8_t>(s.data(), k), cb);
    d.Feed(std::span<const uint8_t>(s.data() + k, s.size() - k), cb);
    d.Finish();
    EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 1, 2, 3, 4})) << "split at " << k;
    EXPECT_TRUE(d.stats().fin);
    EXPECT_EQ(d.stats().bytes_skipped, 0u);
    EXPECT_EQ(d.stats().truncated, 0u);
  }
}

TEST(StreamDecoderTest, ByteByByte) {
  const auto s = Stream(3);
  StreamDecoder d;
  int n = 0;
  for (uint8_t b : s) d.Feed(std::span<const uint8_t>(&b, 1), [&](const DecodedLocation&) { ++n; });
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(d.stats().fin);
}

TEST(StreamDecoderTest, UnwrapsTheIndex) {
  // 10,000 packets whose 16-bit index wraps past 65535, in a stream that begins at index 0.
  StreamDecoder d;
  uint64_t last = 0, count = 0;
  for (int i = 0; i < 70000; ++i) {
    LocPacket p;
    p.index = static_cast<uint16_t>(i & 0xFFFF);
    const auto b = EncodeLoc(p);
    d.Feed(b, [&](const DecodedLocation& l) {
      last = l.sequence;
      ++count;
    });
  }
  EXPECT_EQ(count, 70000u);
  EXPECT_EQ(last, 69999u);
  EXPECT_TRUE(d.stats().gaps.empty());
}

TEST(StreamDecoderTest, GarbageDuplicatesGapsAndNonFinite) {
  std::vector<uint8_t> s;
  auto put = [&](uint16_t index, double x) {
    LocPacket p;
    p.index = index;
    p.location.x = x;
    const auto b = EncodeLoc(p);
    s.insert(s.end(), b.begin(), b.end());
  };
  put(0, 1);
  for (uint8_t g : {0x00, 0x4C, 0x4F, 0x99, 0x46, 0x12})
    s.push_back(g);  // garbage, incl. "LO", "F"
  put(1, 2);
  put(1, 2);             // duplicate
  put(4, 3);             // gap 2-3
  put(5, std::nan(""));  // refused
  put(6, 4);
  s.insert(s.end(), {'F', 'I', 'N'});  // bare FIN
  put(7, 5);                           // ignored after FIN
  StreamDecoder d;
  std::vector<uint64_t> seqs;
  d.Feed(s, [&](const DecodedLocation& l) { seqs.push_back(l.sequence); });
  d.Finish();
  EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 1, 4, 6}));
  EXPECT_EQ(d.stats().bytes_skipped, 6u);
  EXPECT_EQ(d.stats().duplicates, 1u);
  EXPECT_EQ(d.stats().non_finite, 1u);
  ASSERT_EQ(d.stats().gaps.size(), 2u);
  EXPECT_EQ(d.stats().gaps[0], (std::pair<uint64_t, uint64_t>{2, 3}));
  EXPECT_EQ(d.stats().gaps[1], (std::pair<uint64_t, uint64_t>{5, 5}));  // the refused packet
  EXPECT_TRUE(d.stats().fin);
}

TEST(StreamDecoderTest, TruncatedLastPacket) {
  auto s = Stream(3);
  s.resize(2 * 61 + 30);  // two whole packets and half of the third, no FIN
  StreamDecoder d;
  int n = 0;
  d.Feed(s, [&](const DecodedLocation&) { ++n; });
  d.Finish();
  EXPECT_EQ(n, 2);
  EXPECT_EQ(d.stats().truncated, 1u);
  EXPECT_FALSE(d.stats().fin);
}

}  // namespace
}  // namespace povscan::sync
