#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include "amr/io/can_transport.hpp"

namespace {

using amr::io::CanTransport;
using amr::io::IoStatus;
using amr::io::UniqueFd;

struct Pair {
  CanTransport a;  // transport under test
  UniqueFd raw;    // the other end, for injecting arbitrary packets
};

Pair makePair() {
  int sv[2] = {-1, -1};
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  return Pair{CanTransport::fromFd(UniqueFd(sv[0])), UniqueFd(sv[1])};
}

can_frame makeFrame(canid_t id, std::initializer_list<std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<__u8>(data.size());
  std::size_t i = 0;
  for (auto b : data)
    f.data[i++] = b;
  return f;
}

std::array<unsigned char, sizeof(can_frame)> bytesOf(const can_frame& f) {
  std::array<unsigned char, sizeof(can_frame)> b{};
  std::memcpy(b.data(), &f, sizeof(f));
  return b;
}

std::string socketPath(const char* tag) {
  return "/tmp/amr_io_test_" + std::string(tag) + "_" + std::to_string(::getpid()) + ".sock";
}

// A peer of the `unix:` transport (another process, a script) sees exactly struct can_frame:
// one 16-byte packet per frame, can_id in host byte order at 0, dlc at 4, data at 8.
TEST(CanTransport, UnixPacketsHaveTheCanFrameLayout) {
  Pair p = makePair();
  ASSERT_EQ(p.a.write(makeFrame(0x18FF50E5 | CAN_EFF_FLAG, {0xDE, 0xAD, 0xBE})), IoStatus::Ok);
  std::array<unsigned char, 64> raw{};
  ASSERT_EQ(::recv(p.raw.get(), raw.data(), raw.size(), 0), 16);
  const std::uint32_t id = 0x18FF50E5U | 0x80000000U;  // CAN_EFF_FLAG is bit 31
  std::array<unsigned char, 4> id_bytes{};
  std::memcpy(id_bytes.data(), &id, sizeof(id));
  EXPECT_TRUE(std::equal(id_bytes.begin(), id_bytes.end(), raw.begin()));
  EXPECT_EQ(raw[4], 3);  // len
  EXPECT_EQ(raw[5], 0);  // __pad
  EXPECT_EQ(raw[6], 0);  // __res0
  EXPECT_EQ(raw[7], 0);  // len8_dlc
  EXPECT_EQ(raw[8], 0xDE);
  EXPECT_EQ(raw[9], 0xAD);
  EXPECT_EQ(raw[10], 0xBE);
  for (std::size_t i = 11; i < 16; ++i)
    EXPECT_EQ(raw[i], 0) << i;

  // And a packet written byte by byte by the peer reads as that frame.
  std::array<unsigned char, 16> in{};
  const std::uint32_t in_id = 0x111;
  std::memcpy(in.data(), &in_id, sizeof(in_id));
  in[4] = 8;
  const std::array<unsigned char, 8> data{0x00, 0x96, 0x01, 0x2C, 0x00, 0xC8, 0x00, 0x00};
  std::copy(data.begin(), data.end(), in.begin() + 8);
  ASSERT_EQ(::send(p.raw.get(), in.data(), in.size(), 0), 16);
  const auto r = p.a.read(1000);
  ASSERT_EQ(r.status, IoStatus::Ok);
  ASSERT_TRUE(r.frame.has_value());
  EXPECT_EQ(r.frame->can_id, 0x111U);
  EXPECT_EQ(r.frame->len, 8);
  EXPECT_TRUE(std::equal(data.begin(), data.end(), std::begin(r.frame->data)));
}

TEST(CanTransport, SocketpairFramesArriveBitExact) {
  int sv[2] = {-1, -1};
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  CanTransport a = CanTransport::fromFd(UniqueFd(sv[0]));
  CanTransport b = CanTransport::fromFd(UniqueFd(sv[1]));

  std::vector<can_frame> frames;
  frames.push_back(makeFrame(0x111, {0x00, 0x96, 0x01, 0x2C, 0x00, 0xC8, 0x00, 0x00}));
  frames.push_back(makeFrame(0x7FF, {}));
  frames.push_back(makeFrame(0x18FF50E5 | CAN_EFF_FLAG, {0xDE, 0xAD, 0xBE}));
  frames.push_back(makeFrame(0x123 | CAN_RTR_FLAG, {}));
  // Padding/reserved bytes are part of the 16-byte layout and must survive as well.
  can_frame odd = makeFrame(0x221, {1, 2, 3, 4, 5, 6, 7, 8});
  odd.__pad = 0xA5;
  odd.__res0 = 0x5A;
  odd.len8_dlc = 0x0C;
  frames.push_back(odd);

  for (const auto& f : frames)
    ASSERT_EQ(a.write(f), IoStatus::Ok);
  for (const auto& f : frames) {
    const auto r = b.read(1000);
    ASSERT_EQ(r.status, IoStatus::Ok);
    ASSERT_TRUE(r.frame.has_value());
    EXPECT_EQ(bytesOf(*r.frame), bytesOf(f));
  }
  // And the other direction.
  ASSERT_EQ(b.write(frames[0]), IoStatus::Ok);
  const auto back = a.read(1000);
  ASSERT_EQ(back.status, IoStatus::Ok);
  EXPECT_EQ(bytesOf(*back.frame), bytesOf(frames[0]));

  EXPECT_EQ(a.counters().frames_tx, frames.size());
  EXPECT_EQ(b.counters().frames_rx, frames.size());
  EXPECT_EQ(a.counters().frames_rx, 1U);
  EXPECT_EQ(b.counters().malformed, 0U);
}

TEST(CanTransport, MalformedPacketsAreCountedAndSkipped) {
  Pair p = makePair();
  const std::array<unsigned char, 8> short_pkt{};
  std::array<unsigned char, 20> long_pkt{};
  long_pkt[4] = 8;
  can_frame bad_dlc = makeFrame(0x111, {1, 2, 3, 4, 5, 6, 7, 8});
  bad_dlc.len = 9;
  const can_frame good = makeFrame(0x131, {0xAA, 0x55});

  ASSERT_EQ(::send(p.raw.get(), short_pkt.data(), short_pkt.size(), 0), 8);
  ASSERT_EQ(::send(p.raw.get(), long_pkt.data(), long_pkt.size(), 0), 20);
  ASSERT_EQ(::send(p.raw.get(), &bad_dlc, sizeof(bad_dlc), 0), 16);
  ASSERT_EQ(::send(p.raw.get(), nullptr, 0, 0), 0);  // empty packet: not a hang-up
  ASSERT_EQ(::send(p.raw.get(), &good, sizeof(good), 0), 16);

  const auto r = p.a.read(1000);
  ASSERT_EQ(r.status, IoStatus::Ok);
  EXPECT_EQ(bytesOf(*r.frame), bytesOf(good));
  EXPECT_EQ(p.a.counters().malformed, 4U);
  EXPECT_EQ(p.a.counters().frames_rx, 1U);

  // Only bad packets queued: the call returns without a frame instead of waiting again.
  ASSERT_EQ(::send(p.raw.get(), short_pkt.data(), short_pkt.size(), 0), 8);
  const auto r2 = p.a.read(1000);
  EXPECT_EQ(r2.status, IoStatus::Timeout);
  EXPECT_FALSE(r2.frame.has_value());
  EXPECT_EQ(p.a.counters().malformed, 5U);
}

TEST(CanTransport, WriteRejectsDlcAboveEight) {
  Pair p = makePair();
  can_frame f = makeFrame(0x111, {});
  f.len = 9;
  EXPECT_EQ(p.a.write(f), IoStatus::InvalidArgument);
  EXPECT_EQ(p.a.counters().frames_tx, 0U);
}

TEST(CanTransport, ReadTimeoutReturnsNothing) {
  Pair p = makePair();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = p.a.read(50);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(r.status, IoStatus::Timeout);
  EXPECT_FALSE(r.frame.has_value());
  EXPECT_LT(elapsed, std::chrono::seconds(5));  // sanity only: it did not block indefinitely

  const auto r0 = p.a.read(0);  // pure poll
  EXPECT_EQ(r0.status, IoStatus::Timeout);
}

TEST(CanTransport, PeerCloseIsLinkDown) {
  Pair p = makePair();
  const can_frame f = makeFrame(0x211, {1});
  ASSERT_EQ(::send(p.raw.get(), &f, sizeof(f), 0), 16);
  p.raw.reset();
  // A frame sent before the close is still delivered, then the hang-up is reported.
  EXPECT_EQ(p.a.read(1000).status, IoStatus::Ok);
  const auto r = p.a.read(1000);
  EXPECT_EQ(r.status, IoStatus::LinkDown);
  EXPECT_EQ(p.a.read(0).status, IoStatus::LinkDown);  // stays down, returns at once
  EXPECT_EQ(p.a.write(f), IoStatus::LinkDown);        // EPIPE, no SIGPIPE
}

TEST(CanTransport, ErrorFramesAreReportedAndCounted) {
  Pair p = makePair();
  can_frame busoff{};
  busoff.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  busoff.len = CAN_ERR_DLC;
  can_frame ctrl{};
  ctrl.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  ctrl.len = CAN_ERR_DLC;
  ctrl.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
  ASSERT_EQ(::send(p.raw.get(), &busoff, sizeof(busoff), 0), 16);
  ASSERT_EQ(::send(p.raw.get(), &ctrl, sizeof(ctrl), 0), 16);

  const auto r1 = p.a.read(1000);
  EXPECT_EQ(r1.status, IoStatus::BusOff);
  ASSERT_TRUE(r1.frame.has_value());
  EXPECT_EQ(r1.frame->can_id, busoff.can_id);
  const auto r2 = p.a.read(1000);
  EXPECT_EQ(r2.status, IoStatus::ErrorFrame);
  EXPECT_EQ(p.a.counters().error_frames, 2U);
  EXPECT_EQ(p.a.counters().bus_off, 1U);
  EXPECT_EQ(p.a.counters().frames_rx, 0U);
}

TEST(CanTransport, SoftwareFilterMatchesSocketCanRules) {
  int sv[2] = {-1, -1};
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  const std::array<can_filter, 2> filters{{{0x200, 0x7F0}, {0x311, CAN_SFF_MASK}}};
  CanTransport a = CanTransport::fromFd(UniqueFd(sv[0]), "fd", filters);
  UniqueFd raw(sv[1]);
  for (canid_t id : {0x100U, 0x201U, 0x20FU, 0x210U, 0x311U, 0x312U}) {
    const can_frame f = makeFrame(id, {});
    ASSERT_EQ(::send(raw.get(), &f, sizeof(f), 0), 16);
  }
  std::vector<canid_t> got;
  for (;;) {
    const auto r = a.read(100);
    if (r.status != IoStatus::Ok) break;
    got.push_back(r.frame->can_id);
  }
  EXPECT_EQ(got, (std::vector<canid_t>{0x201, 0x20F, 0x311}));
  EXPECT_EQ(a.counters().filtered, 3U);
}

TEST(CanTransport, SocketCanUnavailableGivesTypedError) {
  const std::array<can_filter, 1> filters{{{0x211, CAN_SFF_MASK}}};
  auto r = CanTransport::openSocketCan("amrnocan0", filters);
  ASSERT_FALSE(r.ok());
  // This kernel has no AF_CAN; with CAN support the interface simply does not exist.
  EXPECT_TRUE(r.error().err == EAFNOSUPPORT || r.error().err == ENODEV) << r.error().message();
  EXPECT_FALSE(r.error().message().empty());

  auto spec = CanTransport::open("can0", filters);
  ASSERT_FALSE(spec.ok());
  EXPECT_TRUE(spec.error().err == EAFNOSUPPORT || spec.error().err == ENODEV);

  auto too_long = CanTransport::openSocketCan("a_name_that_is_way_too_long", filters);
  ASSERT_FALSE(too_long.ok());
  EXPECT_EQ(too_long.error().err, EINVAL);
}

TEST(CanTransport, UnixConnectWithoutServerFails) {
  const std::string path = socketPath("noserver");
  ::unlink(path.c_str());
  auto r = CanTransport::open("unix:" + path);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().err == ENOENT || r.error().err == ECONNREFUSED) << r.error().message();
}

TEST(CanTransport, ListenRefusesToReplaceNonSocket) {
  const std::string path = socketPath("regular");
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  auto r = CanTransport::listenUnix(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().err, EEXIST);
  EXPECT_EQ(::access(path.c_str(), F_OK), 0);  // left alone
  ::unlink(path.c_str());
}

// Emulator side: accept one client, answer each frame with id + 1, then drop the connection and
// the server (as a restarting emulator would).
void serveOneClient(amr::io::CanUnixServer& server, int frames_to_echo, bool& ok) {
  ok = false;
  auto acc = server.accept(5000);
  if (acc.status != IoStatus::Ok || !acc.client) return;
  CanTransport& client = *acc.client;
  for (int i = 0; i < frames_to_echo; ++i) {
    const auto r = client.read(5000);
    if (r.status != IoStatus::Ok) return;
    can_frame reply = *r.frame;
    reply.can_id += 1;
    if (client.write(reply) != IoStatus::Ok) return;
  }
  ok = true;
}

TEST(CanTransport, UnixServerFramesBothWaysAndReconnect) {
  const std::string path = socketPath("emu");
  std::optional<CanTransport> client;

  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::optional<amr::io::CanUnixServer> server;
    {
      auto listening = CanTransport::listenUnix(path);
      ASSERT_TRUE(listening.ok()) << listening.error().message();
      server.emplace(std::move(listening).value());
    }
    bool served = false;
    std::thread emu([&] { serveOneClient(*server, 3, served); });

    auto c = CanTransport::open("unix:" + path);
    ASSERT_TRUE(c.ok()) << c.error().message();
    client.emplace(std::move(c).value());
    EXPECT_EQ(client->kind(), CanTransport::Kind::Unix);

    for (int i = 0; i < 3; ++i) {
      const can_frame f = makeFrame(0x110 + 0x10 * i, {static_cast<std::uint8_t>(round), 0x42});
      ASSERT_EQ(client->write(f), IoStatus::Ok);
      const auto r = client->read(5000);
      ASSERT_EQ(r.status, IoStatus::Ok);
      can_frame expected = f;
      expected.can_id += 1;
      EXPECT_EQ(bytesOf(*r.frame), bytesOf(expected));
    }
    emu.join();
    EXPECT_TRUE(served);
    // The emulator closed its side; the client notices and must reconnect.
    server.reset();  // the emulator exits: socket file removed
    EXPECT_EQ(client->read(2000).status, IoStatus::LinkDown);
    EXPECT_NE(::access(path.c_str(), F_OK), 0);
    auto while_down = CanTransport::open("unix:" + path);
    EXPECT_FALSE(while_down.ok());
    client.reset();
  }
}

}  // namespace
