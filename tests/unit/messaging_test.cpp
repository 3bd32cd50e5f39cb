// SPDX-License-Identifier: GPL-2.0-or-later
// lib/messaging: the schemas against lcm-gen's encoder, hostile buffers, the codecs' validation, and
// the four nodes over memq:// in one process (servo to convergence, watchdog, stale poses, fuzzing).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <thread>

#include "geometry/error.h"
#include "messaging/lcm_url.h"
#include "messaging/mirror.h"
#include "messaging/node.h"
#include "messaging/udpm_guard.h"
#include "sim/rig_calibration.h"
#include "support/test_util.h"

namespace asv::msg {
namespace {

// ---- random valid messages of each type -------------------------------------------------------

struct Gen {
  std::mt19937_64 rng{42};
  double real() { return std::uniform_real_distribution<double>(-10, 10)(rng); }
  std::int64_t integer(std::int64_t lo, std::int64_t hi) { return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng); }
  std::string text() {
    std::string s(static_cast<std::size_t>(integer(0, kMaxFrameName)), 'a');
    for (char& c : s) c = static_cast<char>('a' + integer(0, 25));
    return s;
  }
  std::vector<double> reals(std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v) x = real();
    return v;
  }
  asv::joint_state_t jointState() {
    asv::joint_state_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.num_joints = static_cast<std::int32_t>(integer(0, kMaxJoints));
    m.position = reals(static_cast<std::size_t>(m.num_joints));
    m.velocity = reals(static_cast<std::size_t>(m.num_joints));
    m.stopped = static_cast<std::int8_t>(integer(0, 1));
    return m;
  }
  asv::joint_command_t jointCommand() {
    asv::joint_command_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.pose_utime = integer(0, INT64_MAX / 2);
    m.num_joints = static_cast<std::int32_t>(integer(0, kMaxJoints));
    m.velocity = reals(static_cast<std::size_t>(m.num_joints));
    return m;
  }
  asv::image_features_t features() {
    asv::image_features_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.latency_us = integer(0, kMaxLatencyUs);
    m.camera = static_cast<std::int8_t>(integer(1, 2));
    m.width = 640;
    m.height = 480;
    m.num_detections = static_cast<std::int32_t>(integer(0, 5));
    for (int i = 0; i < m.num_detections; ++i) {
      asv::tag_detection_t t;
      t.id = static_cast<std::int32_t>(integer(0, 586));
      for (int k = 0; k < 4; ++k) {
        t.corner_u[k] = real();
        t.corner_v[k] = real();
      }
      t.center_u = real();
      t.center_v = real();
      m.detections.push_back(t);
    }
    return m;
  }
  void unitQuaternion(double* wxyz) {
    const Eigen::Vector4d q = test::randomQuaternion(rng).wxyz();
    for (int i = 0; i < 4; ++i) wxyz[i] = q[i];
  }
  asv::pose_t pose() {
    asv::pose_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.latency_us = integer(0, kMaxLatencyUs);
    m.parent_frame = text();
    m.child_frame = text();
    for (double& x : m.position) x = real();
    unitQuaternion(m.orientation);
    m.valid = 1;
    m.num_cameras = 2;
    return m;
  }
  asv::servo_status_t status() {
    asv::servo_status_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.pose_utime = m.utime;
    m.pose_age_us = integer(-1, kMaxLatencyUs);
    m.state = static_cast<std::int8_t>(integer(0, 4));
    m.converged = 0;
    m.translation_error_m = real();
    m.rotation_error_rad = real();
    for (double& x : m.camera_velocity) x = real();
    m.iterations = 3;
    m.stale_poses = 1;
    m.decode_errors = 2;
    m.lost_poses = 4;
    m.lost_joint_states = 5;
    return m;
  }
  asv::target_state_t targetState() {
    asv::target_state_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.latency_us = integer(0, kMaxLatencyUs);
    m.valid = 1;
    m.seen = static_cast<std::int8_t>(integer(0, 1));
    m.num_cameras = static_cast<std::int8_t>(m.seen ? integer(1, 2) : 0);
    for (int i = 0; i < 3; ++i) {
      m.position[i] = real();
      m.velocity[i] = real();
      m.angular_velocity[i] = real();
    }
    unitQuaternion(m.orientation);
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        m.position_covariance[6 * r + c] = r == c ? 1e-6 * (1 + r) : 1e-8;
        m.rotation_covariance[6 * r + c] = r == c ? 1e-4 * (1 + r) : 1e-6;
      }
    }
    return m;
  }
  asv::image_t image() {
    asv::image_t m;
    m.utime = integer(0, INT64_MAX / 2);
    m.seq = integer(0, 1 << 30);
    m.camera = 1;
    m.width = static_cast<std::int32_t>(integer(1, 64));
    m.height = static_cast<std::int32_t>(integer(1, 64));
    m.row_stride = m.width;
    m.size = m.width * m.height;
    m.data.resize(static_cast<std::size_t>(m.size));
    for (auto& b : m.data) b = static_cast<std::uint8_t>(integer(0, 255));
    return m;
  }
};

template <class T>
std::vector<std::uint8_t> encode(const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

template <class T>
void checkSchema(const std::function<T()>& make) {
  for (int i = 0; i < 200; ++i) {
    const T m = make();
    const std::vector<std::uint8_t> b = encode(m);
    std::string why;
    // The schema spans exactly what lcm-gen's encoder wrote.
    EXPECT_EQ(walkStruct(schemaOf<T>(), b.data() + 8, static_cast<long>(b.size()) - 8, why), static_cast<long>(b.size()) - 8) << why;
    T back;
    ASSERT_TRUE(safeDecode(b.data(), static_cast<long>(b.size()), back, why)) << why;
    EXPECT_EQ(encode(back), b);
    // Every truncation is refused, without an exception.
    for (std::size_t n = 0; n < b.size(); n += 1 + b.size() / 50) {
      T t;
      EXPECT_FALSE(safeDecode(b.data(), static_cast<long>(n), t, why)) << n;
    }
    // A trailing byte too.
    std::vector<std::uint8_t> longer = b;
    longer.push_back(0);
    EXPECT_FALSE(safeDecode(longer.data(), static_cast<long>(longer.size()), back, why));
  }
}

TEST(MessagingWire, SchemasSpanExactlyWhatLcmGenEncodes) {
  Gen g;
  checkSchema<asv::joint_state_t>([&] { return g.jointState(); });
  checkSchema<asv::joint_command_t>([&] { return g.jointCommand(); });
  checkSchema<asv::image_features_t>([&] { return g.features(); });
  checkSchema<asv::pose_t>([&] { return g.pose(); });
  checkSchema<asv::servo_status_t>([&] { return g.status(); });
  checkSchema<asv::image_t>([&] { return g.image(); });
  checkSchema<asv::target_state_t>([&] { return g.targetState(); });
}

void putInt32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (24 - 8 * i));
}

TEST(MessagingWire, HostileCountsAndStringLengthsAreRefusedWithTheField) {
  Gen g;
  asv::joint_state_t js = g.jointState();
  js.num_joints = 6;
  js.position.assign(6, 0.1);
  js.velocity.assign(6, 0.0);
  std::vector<std::uint8_t> b = encode(js);
  const std::size_t count_at = 8 + 8 + 8;  // hash, utime, seq
  for (std::int32_t hostile : {-1, 17, 0x7fffffff, std::numeric_limits<std::int32_t>::min()}) {
    std::vector<std::uint8_t> h = b;
    putInt32(h, count_at, hostile);
    asv::joint_state_t out;
    std::string why;
    EXPECT_FALSE(safeDecode(h.data(), static_cast<long>(h.size()), out, why));
    EXPECT_NE(why.find("joint_state_t.position"), std::string::npos) << why;
  }
  // A count within the maximum but beyond the buffer: truncated.
  {
    std::vector<std::uint8_t> h = b;
    putInt32(h, count_at, 16);
    asv::joint_state_t out;
    std::string why;
    EXPECT_FALSE(safeDecode(h.data(), static_cast<long>(h.size()), out, why));
  }
  // Strings: LCM 1.3.1's own decode() throws on a zero or negative length; we refuse first.
  asv::pose_t p = g.pose();
  p.parent_frame = "c1";
  std::vector<std::uint8_t> pb = encode(p);
  const std::size_t len_at = 8 + 8 + 8 + 8;  // hash, utime, seq, latency_us
  for (std::int32_t hostile : {0, -5, 66, 1 << 30}) {
    std::vector<std::uint8_t> h = pb;
    putInt32(h, len_at, hostile);
    if (hostile <= 0) {
      asv::pose_t raw;
      EXPECT_ANY_THROW(raw.decode(h.data(), 0, static_cast<int>(h.size())));  // the measured LCM flaw
    }
    asv::pose_t out;
    std::string why;
    EXPECT_FALSE(safeDecode(h.data(), static_cast<long>(h.size()), out, why));
    EXPECT_NE(why.find("pose_t.parent_frame"), std::string::npos) << why;
  }
  // Another type on the channel: the hash says so.
  asv::pose_t wrong;
  std::string why;
  const std::vector<std::uint8_t> jsb = encode(js);
  EXPECT_FALSE(safeDecode(jsb.data(), static_cast<long>(jsb.size()), wrong, why));
  EXPECT_NE(why.find("hash"), std::string::npos);
}

TEST(MessagingWire, TenThousandMutationsPerTypeNeverThrowAndAcceptOnlyWellFormedBuffers) {
  Gen g;
  std::mt19937_64 rng(7);
  const auto mutate = [&](std::vector<std::uint8_t> b) {
    std::uniform_int_distribution<int> kind(0, 3);
    switch (kind(rng)) {
      case 0:  // bit flips
        for (int i = 0, n = 1 + static_cast<int>(rng() % 4); i < n; ++i) b[rng() % b.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // truncation
        b.resize(rng() % b.size());
        break;
      case 2:  // a hostile 32-bit value anywhere after the hash
        if (b.size() >= 12) putInt32(b, 8 + rng() % (b.size() - 11), static_cast<std::int32_t>(rng()));
        break;
      default:  // random bytes behind a valid hash
        for (std::size_t i = 8; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(rng());
        break;
    }
    return b;
  };
  const auto run = [&](auto make) {
    using T = decltype(make());
    int accepted = 0;
    for (int i = 0; i < 10000; ++i) {
      const std::vector<std::uint8_t> b = mutate(encode(make()));
      T out;
      std::string why;
      bool ok = false;
      EXPECT_NO_THROW(ok = safeDecode(b.data(), static_cast<long>(b.size()), out, why));
      if (ok) {
        ++accepted;
        EXPECT_EQ(encode(out), b);  // accepted means it re-encodes to the very same bytes
      }
    }
    return accepted;
  };
  // Most single-bit flips in a value still decode (LCM has no checksum); the codecs check values.
  EXPECT_GT(run([&] { return g.jointState(); }), 0);
  run([&] { return g.jointCommand(); });
  run([&] { return g.features(); });
  run([&] { return g.pose(); });
  run([&] { return g.status(); });
  run([&] { return g.image(); });
  run([&] { return g.targetState(); });
}

// ---- codecs --------------------------------------------------------------------------------------

TEST(MessagingCodec, RoundTripsAndRefusesBadValuesNamingTheField) {
  JointState s;
  s.utime = 5;
  s.seq = 9;
  s.q = Eigen::VectorXd::LinSpaced(6, -1, 1);
  s.qdot = Eigen::VectorXd::Constant(6, 0.25);
  const JointState back = fromMessage(toMessage(s), 6);
  EXPECT_EQ(back.seq, 9);
  EXPECT_EQ((back.q - s.q).norm(), 0.0);
  const auto expectThrowNaming = [](const std::function<void()>& f, const std::string& field) {
    try {
      f();
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectThrowNaming([&] { fromMessage(toMessage(s), 7); }, "joint_state_t.num_joints");
  asv::joint_state_t bad = toMessage(s);
  bad.position[2] = std::nan("");
  expectThrowNaming([&] { fromMessage(bad, 6); }, "joint_state_t.position[2]");

  PoseMessage p;
  p.parent = "c1";
  p.child = "o";
  p.estimate.c1Mo = Pose{Quaternion::fromAxisAngle(Eigen::Vector3d(1, 2, 3), 0.4), Eigen::Vector3d(0.1, -0.2, 0.5)};
  p.estimate.cameras = 2;
  const PoseMessage pb = fromMessage(toMessage(p));
  EXPECT_LT(distance(*pb.estimate.c1Mo, *p.estimate.c1Mo).rotation_rad, 1e-15);
  asv::pose_t m = toMessage(p);
  EXPECT_DOUBLE_EQ(m.orientation[0], p.estimate.c1Mo->q.w);  // (w, x, y, z) on the wire
  m.orientation[0] *= 1.5;
  expectThrowNaming([&] { fromMessage(m); }, "pose_t.orientation");
  m = toMessage(p);
  m.num_cameras = 0;
  expectThrowNaming([&] { fromMessage(m); }, "pose_t.num_cameras");
  // A latency (a capture's age at publication) below zero or beyond 10 s is refused, naming it.
  for (const std::int64_t hostile : {std::int64_t{-1}, kMaxLatencyUs + 1, std::numeric_limits<std::int64_t>::min()}) {
    m = toMessage(p);
    m.latency_us = hostile;
    expectThrowNaming([&] { fromMessage(m); }, "pose_t.latency_us");
  }
  m = toMessage(p);
  m.latency_us = kMaxLatencyUs;
  EXPECT_EQ(fromMessage(m).latency_us, kMaxLatencyUs);

  CameraFeatures f;
  f.camera = 3;
  f.width = 640;
  f.height = 480;
  expectThrowNaming([&] { fromMessage(toMessage(0, 0, f)); }, "image_features_t.camera");
  f.camera = 1;
  expectThrowNaming([&] { fromMessage(toMessage(0, -5, f)); }, "image_features_t.latency_us");

  vpImage<unsigned char> I(3, 4);
  for (unsigned i = 0; i < 12; ++i) I.bitmap[i] = static_cast<unsigned char>(i * 7);
  asv::image_t im = toMessage(1, 2, 1, I);
  EXPECT_TRUE(fromMessage(im) == I);
  im.size = 11;
  im.data.resize(11);
  expectThrowNaming([&] { fromMessage(im); }, "image_t.size");

  // target_state_t: the filter's state round-trips exactly; bad values are refused by field.
  TargetFilter filter;
  PoseCovariance R;
  filter.update(1.0, *p.estimate.c1Mo, R);
  Pose moved = *p.estimate.c1Mo;
  moved.t.x() += 1e-3;
  filter.update(1.0 + 1.0 / 30, moved, R);
  TargetStateMessage ts;
  ts.utime = 1033333;
  ts.seq = 31;
  ts.valid = ts.seen = true;
  ts.cameras = 2;
  ts.state = filter.state();
  const TargetStateMessage tb = fromMessage(toMessage(ts));
  EXPECT_TRUE(tb.valid && tb.seen);
  EXPECT_EQ(tb.cameras, 2);
  EXPECT_EQ(tb.state.rMo.t, ts.state.rMo.t);
  EXPECT_EQ(tb.state.v, ts.state.v);
  EXPECT_EQ(tb.state.P_position, ts.state.P_position);
  EXPECT_EQ(tb.state.P_rotation, ts.state.P_rotation);
  EXPECT_LT(angularDistance(tb.state.rMo.q, ts.state.rMo.q), 1e-15);
  EXPECT_DOUBLE_EQ(tb.state.t, 1.033333);
  asv::target_state_t tm = toMessage(ts);
  tm.velocity[1] = std::nan("");
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.velocity");
  tm = toMessage(ts);
  tm.position_covariance[1] += 1.0;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.position_covariance");
  tm = toMessage(ts);
  tm.rotation_covariance[0] = -1.0;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.rotation_covariance");
  tm = toMessage(ts);
  tm.orientation[2] += 0.1;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.orientation");
  tm = toMessage(ts);
  tm.valid = 0;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.seen");
  tm = toMessage(ts);
  tm.num_cameras = 0;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.num_cameras");
  tm = toMessage(ts);
  tm.valid = 2;
  expectThrowNaming([&] { fromMessage(tm); }, "target_state_t.valid");
}

TEST(MessagingChannels, OverridesAndUrlsAreChecked) {
  Channels c;
  c.set("target_pose=MY_POSE");
  EXPECT_EQ(c.target_pose, "MY_POSE");
  EXPECT_THROW(c.set("posee=X"), InputError);
  EXPECT_THROW(c.set("target_pose="), InputError);
  EXPECT_THROW(c.set("target_pose=a b"), InputError);
  EXPECT_EQ(receiveUrl("udpm://239.255.76.67:7667"), "udpm://239.255.76.67:7667?recv_buf_size=4194304&ttl=0");
  EXPECT_EQ(receiveUrl("udpm://239.255.76.67:7667?ttl=1"), "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(receiveUrl("memq://"), "memq://");
  EXPECT_THROW(receiveUrl("tcpq://localhost:7700"), InputError);
  EXPECT_EQ(receiveUrl(""), "memq://");  // the tests' LCM_DEFAULT_URL
}

TEST(MessagingLcmUrl, UdpmGroupPortAndOptionsAreParsedAndChecked) {
  const LcmUrl d = parseLcmUrl("udpm://");
  EXPECT_EQ(d.group, "239.255.76.67");
  EXPECT_EQ(d.port, 7667);
  const LcmUrl u = parseLcmUrl("udpm://239.255.1.2:7700?ttl=0&recv_buf_size=8388608&transmit_only=false");
  EXPECT_EQ(u.group, "239.255.1.2");
  EXPECT_EQ(u.port, 7700);
  ASSERT_EQ(u.options.size(), 3U);
  EXPECT_TRUE(u.hasOption("recv_buf_size"));
  EXPECT_FALSE(u.hasOption("recv_buf"));
  EXPECT_EQ(parseLcmUrl("udpm://224.0.0.1").port, 7667);
  EXPECT_EQ(receiveUrl("udpm://239.255.76.67:7667?recv_buf_size=65536"), "udpm://239.255.76.67:7667?recv_buf_size=65536&ttl=0");
  EXPECT_EQ(parseLcmUrl("file:///tmp/x.log?mode=r").scheme, "file");  // options of other providers are LCM's
  const std::pair<const char*, const char*> bad[] = {
      {"udpm://10.0.0.1:7667", "not a multicast address"},
      {"udpm://239.255.76:7667", "not an IPv4 address"},
      {"udpm://239.255.76.67:0", "port '0'"},
      {"udpm://239.255.76.67:70000", "port '70000'"},
      {"udpm://239.255.76.67:76x", "port '76x'"},
      {"udpm://239.255.76.67:", "port ''"},
      {"udpm://239.255.76.67:7667?ttl=300", "ttl '300'"},
      {"udpm://239.255.76.67:7667?ttl=-1", "ttl '-1'"},
      {"udpm://239.255.76.67:7667?recv_buf_size=0", "recv_buf_size '0'"},
      {"udpm://239.255.76.67:7667?ttl", "'ttl' is not key=value"},
      {"udpm://239.255.76.67:7667?ttl=0&", "'' is not key=value"},
      {"udpm://239.255.76.67:7667?ttl=0&ttl=1", "'ttl' given twice"},
      {"udpm://239.255.76.67:7667?recvbufsize=1", "unknown option 'recvbufsize'"},
      {"udpm://239.255.76.67:7667?transmit_only=yes", "transmit_only 'yes'"},
      {"239.255.76.67:7667", "expected udpm://"},
  };
  for (const auto& [url, what] : bad) {
    try {
      parseLcmUrl(url);
      ADD_FAILURE() << url << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(url), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << url << ": " << e.what();
    }
  }
}

namespace {
/// A UDP socket on 127.0.0.1 (loopback only), bound to `port` (0: any).
int loopbackSocket(int port, sockaddr_in& addr) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  addr = sockaddr_in{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) return -1;
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  return fd;
}

std::string lcmHeader(std::uint32_t magic, std::uint32_t seqno) {
  std::string out(8, '\0');
  const std::uint32_t be[2] = {htonl(magic), htonl(seqno)};
  std::memcpy(out.data(), be, 8);
  return out;
}

std::string fragment(std::uint32_t msg_size, std::uint32_t offset, std::uint16_t no, std::uint16_t n, const std::string& rest) {
  std::string out = lcmHeader(0x4C433033, 9);
  const std::uint32_t be[2] = {htonl(msg_size), htonl(offset)};
  const std::uint16_t be16[2] = {htons(no), htons(n)};
  out.append(reinterpret_cast<const char*>(be), 8);
  out.append(reinterpret_cast<const char*>(be16), 4);
  return out + rest;
}

/// Sends each datagram to `to`, then an end marker, and returns the datagrams `fd` received before it.
std::vector<std::string> throughFilter(int fd, const sockaddr_in& to, const std::vector<std::string>& datagrams) {
  const int tx = socket(AF_INET, SOCK_DGRAM, 0);
  const std::string end = lcmHeader(0x4C433032, 0) + "END";
  for (const std::string& d : datagrams) sendto(tx, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  sendto(tx, end.data(), end.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  close(tx);
  std::vector<std::string> got;
  char buf[2048];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 2000) != 1) break;  // the end marker always passes the filter: 2 s is a failure
    const ssize_t n = recv(fd, buf, sizeof(buf), 0);
    if (n < 0) break;
    const std::string d(buf, static_cast<std::size_t>(n));
    if (d == end) return got;
    got.push_back(d);
  }
  ADD_FAILURE() << "the end marker never arrived";
  return got;
}
}  // namespace

TEST(MessagingUdpmGuard, DropsTheFragmentsThatOverflowLcm131AndPassesEverythingElse) {
  // Over 127.0.0.1 unicast (no multicast): the filter's verdict on each kind of datagram.
  sockaddr_in addr{};
  const int fd = loopbackSocket(0, addr);
  ASSERT_GE(fd, 0);
  // bind() itself attached it (udpm_guard.cpp defines the process's bind, which liblcm calls too):
  // SO_GET_FILTER with a zero length reports the program's length, 9 instructions.
  socklen_t filter_len = 0;
  ASSERT_EQ(getsockopt(fd, SOL_SOCKET, SO_GET_FILTER, nullptr, &filter_len), 0);
  EXPECT_EQ(filter_len, 9u);
  const std::string ch = std::string("ASV_JOINT_COMMAND") + '\0';
  const std::string shortMsg = lcmHeader(0x4C433032, 1) + ch + "payload";
  const std::string goodFirst = fragment(2000, 0, 0, 2, ch + std::string(1000, 'a'));
  const std::string goodSecond = fragment(2000, 1000 - static_cast<std::uint32_t>(ch.size()), 1, 2, std::string(1000, 'b'));
  const std::string garbage = "not an LCM datagram at all";
  const std::vector<std::string> pass = {shortMsg, goodFirst, goodSecond, garbage, fragment(kMaxWireMessageBytes, kMaxWireMessageBytes, 1, 2, "x")};
  const std::vector<std::string> drop = {
      fragment(1000, 0xFFFFFFF0u, 0, 2, ch + std::string(32, 'x')),  // the LCM 1.3.1 overflow: SIGSEGV unfiltered
      fragment(1000, 1001, 1, 2, "x"),                               // offset beyond the message
      fragment(0xFFFFFFFFu, 0xFFFFFFF0u, 0, 2, ch + "x"),            // offset within a 4 GiB "message"
      fragment(kMaxWireMessageBytes + 1, 0, 0, 2, ch + "x"),         // larger than any asv message
      fragment(1000, 0, 0, 2, "").substr(0, 14),                     // truncated header
  };
  std::vector<std::string> all = pass;
  all.insert(all.end(), drop.begin(), drop.end());
  const std::vector<std::string> got = throughFilter(fd, addr, all);
  EXPECT_EQ(got, pass);
  close(fd);
}

TEST(MessagingUdpmGuard, GuardsTheSocketBoundToTheUrlsPortAndRefusesToRunUnguarded) {
  sockaddr_in addr{};
  const int fd = loopbackSocket(0, addr);
  ASSERT_GE(fd, 0);
  const int port = ntohs(addr.sin_port);
  EXPECT_EQ(guardUdpmReceive("memq://"), 0);
  EXPECT_EQ(guardUdpmReceive("file:///tmp/x.lcmlog"), 0);
  EXPECT_EQ(guardUdpmReceive("udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"), 1);
  const std::vector<std::string> got = throughFilter(fd, addr, {fragment(1000, 0xFFFFFFF0u, 0, 2, "ch")});
  EXPECT_TRUE(got.empty()) << "the guarded socket let the overflowing fragment through";
  close(fd);
  // A udpm URL whose port no socket of this process is bound to: no guard, so an error.
  EXPECT_THROW(guardUdpmReceive("udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"), Error);
}

TEST(MessagingNodes, SeqFilterDropsStaleNumbersAndFollowsARestartedPublisher) {
  SeqFilter f;
  EXPECT_TRUE(f.accept(5));
  EXPECT_TRUE(f.accept(6));
  EXPECT_FALSE(f.accept(6));  // repeated
  EXPECT_FALSE(f.accept(4));  // out of order
  EXPECT_TRUE(f.accept(1000000000));  // a forged jump ahead...
  EXPECT_FALSE(f.accept(7));
  EXPECT_FALSE(f.accept(8));
  EXPECT_TRUE(f.accept(9));  // ...costs two messages: three increasing ones resynchronise
  EXPECT_TRUE(f.accept(10));
  EXPECT_FALSE(f.accept(3));
  EXPECT_FALSE(f.accept(2));  // not increasing: no resync
  EXPECT_FALSE(f.accept(1));
  // Nothing skipped so far counts as lost: the jump and the resync are not losses.
  EXPECT_EQ(f.lost(), 0);
  EXPECT_TRUE(f.accept(13));  // 11 and 12 never came
  EXPECT_TRUE(f.accept(14));
  EXPECT_TRUE(f.accept(20));  // nor 15..19
  EXPECT_EQ(f.lost(), 7);
  // Extreme numbers (forged) neither overflow nor count as lost.
  SeqFilter g;
  EXPECT_TRUE(g.accept(std::numeric_limits<std::int64_t>::min()));
  EXPECT_TRUE(g.accept(std::numeric_limits<std::int64_t>::max()));
  EXPECT_EQ(g.lost(), 0);
}

// ---- nodes over memq:// in one process -----------------------------------------------------------

template <class T>
void pub(lcm::LCM& lcm, const std::string& channel, const T& m) {
  ASSERT_EQ(lcm.publish(channel, &m), 0);
}

Scenario defaultScenario() { return loadCalibratedScenario(test::sourcePath("config/scenario/default.yaml")); }

long residentKiB() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

/// Stops spin() as soon as the controller reports convergence.
struct StopWhenConverged : Node {
  StopWhenConverged(lcm::LCM& l, const Channels& c, ControllerNode& k, std::atomic<bool>& s) : Node(l, c), ctl(k), stop(s) {}
  const char* name() const override { return "watch"; }
  std::int64_t tick(std::int64_t now) override {
    if (ctl.converged()) stop = true;
    return now + 10000;
  }
  ControllerNode& ctl;
  std::atomic<bool>& stop;
};

/// The four nodes of a loop on one LCM (the robot at 500 Hz).
struct FourNodes {
  FourNodes(lcm::LCM& lcm, const Channels& ch, const Scenario& sc) : robot(lcm, ch, sc, 500.0), cameras(lcm, ch, sc), estimator(lcm, ch, sc), controller(lcm, ch, sc) {}
  RobotNode robot;
  CamerasNode cameras;
  EstimatorNode estimator;
  ControllerNode controller;
};

TEST(MessagingNodes, TheFourNodesServoToConvergenceOverMemq) {
  const Scenario sc = defaultScenario();
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const Channels ch;
  FourNodes loop(lcm, ch, sc);
  RobotNode& robot = loop.robot;
  CamerasNode& cameras = loop.cameras;
  EstimatorNode& estimator = loop.estimator;
  ControllerNode& controller = loop.controller;
  std::atomic<bool> stop{false};
  const std::int64_t t0 = wallMicros();
  StopWhenConverged watch(lcm, ch, controller, stop);
  ASSERT_TRUE(spin(lcm, {&robot, &cameras, &estimator, &controller, &watch}, stop, t0 + 40'000'000));
  EXPECT_TRUE(controller.converged());
  EXPECT_GT(estimator.poses(), 20);
  for (const Node* n : std::vector<const Node*>{&robot, &cameras, &estimator, &controller}) {
    EXPECT_EQ(n->counters().decode_errors, 0) << n->name();
    EXPECT_EQ(n->counters().invalid, 0) << n->name() << ": " << n->counters().last_error;
  }
  // Where the arm ended: the TRUE camera pose is within a few mm / tenths of a degree of the goal.
  const Pose c1Mo = (robot.arm().rMe() * sc.eMc1_true).inverse() * sc.rMo;
  const PoseDistance e = distance(sc.cdMo * c1Mo.inverse(), Pose());
  EXPECT_LT(e.translation_m, 5e-3);
  EXPECT_LT(e.rotation_rad, 0.5 * M_PI / 180);
}

TEST(MessagingNodes, ActiveCamerasServoAndGazeOverMemq) {
  // active.yaml: each camera on a pan joint. The cameras node turns the heads on the controller's
  // gaze commands and publishes their readings per frame; the estimator places each frame's rig at
  // them; the controller servoes the hand.
  const Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/active.yaml"));
  ASSERT_TRUE(sc.active);
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const Channels ch;
  FourNodes loop(lcm, ch, sc);
  // The readings on the camera-joint channel, as a subscriber sees them.
  struct Readings {
    std::vector<std::pair<std::int64_t, double>> pan1;  // seq, camera 1's reading
    int commands = 0;
    void state(const lcm::ReceiveBuffer*, const std::string&, const asv::joint_state_t* m) {
      if (m->num_joints == 2) pan1.emplace_back(m->seq, m->position[0]);
    }
    void command(const lcm::ReceiveBuffer*, const std::string&, const asv::joint_command_t* m) { commands += m->num_joints == 2; }
  } seen;
  lcm.subscribe(ch.camera_joint_state, &Readings::state, &seen);
  lcm.subscribe(ch.camera_joint_command, &Readings::command, &seen);
  std::atomic<bool> stop{false};
  StopWhenConverged watch(lcm, ch, loop.controller, stop);
  ASSERT_TRUE(spin(lcm, {&loop.robot, &loop.cameras, &loop.estimator, &loop.controller, &watch}, stop, wallMicros() + 40'000'000));
  EXPECT_TRUE(loop.controller.converged());
  for (const Node* n : std::vector<const Node*>{&loop.robot, &loop.cameras, &loop.estimator, &loop.controller}) {
    EXPECT_EQ(n->counters().decode_errors, 0) << n->name();
    EXPECT_EQ(n->counters().invalid, 0) << n->name() << ": " << n->counters().last_error;
  }
  // Both cameras saw the tag in nearly every frame (the fixed rig loses camera 2 for a third of the run).
  ASSERT_GT(loop.estimator.poses(), 20);
  EXPECT_GE(static_cast<double>(loop.estimator.stereoPoses()), 0.9 * static_cast<double>(loop.estimator.poses()));
  // The heads turned (the gaze), and a reading per frame was published with the frame's number.
  const Eigen::VectorXd pan1 = loop.cameras.cameraJoints(1), pan2 = loop.cameras.cameraJoints(2);
  ASSERT_EQ(pan1.size(), 1);
  ASSERT_EQ(pan2.size(), 1);
  EXPECT_GT(std::abs(pan1[0] - sc.active->theta0[0][0]) + std::abs(pan2[0] - sc.active->theta0[1][0]), 1.0 * M_PI / 180);
  ASSERT_GT(seen.pan1.size(), 20U);
  for (std::size_t i = 1; i < seen.pan1.size(); ++i) EXPECT_EQ(seen.pan1[i].first, seen.pan1[i - 1].first + 1);
  EXPECT_GT(seen.commands, 20);
  // The hand's TRUE pose relative to the target is within a few mm / tenths of a degree of its goal.
  const Pose eMo = loop.robot.arm().rMe().inverse() * sc.rMo;
  const PoseDistance e = distance(sc.active->eMo_desired * eMo.inverse(), Pose());
  // The same run in-process (one frame per control step, no latency): the heads end where they end there.
  const SimulationResult in_process = runSimulation(sc);
  ASSERT_TRUE(in_process.converged);
  EXPECT_NEAR(pan1[0], in_process.log.back().theta1[0], 1.0 * M_PI / 180);
  EXPECT_NEAR(pan2[0], in_process.log.back().theta2[0], 1.0 * M_PI / 180);
  std::cout << "active over memq: " << loop.estimator.poses() << " poses, " << loop.estimator.stereoPoses() << " stereo; pans "
            << pan1[0] * 180 / M_PI << ", " << pan2[0] * 180 / M_PI << " deg; hand's TRUE error " << e.translation_m * 1e3 << " mm / "
            << e.rotation_rad * 180 / M_PI << " deg\n";
  EXPECT_LT(e.translation_m, 5e-3);
  EXPECT_LT(e.rotation_rad, 0.5 * M_PI / 180);
}

TEST(MessagingNodes, CameraJointMessagesOfTheWrongSizeAreRefusedNamingTheCounts) {
  const Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/active.yaml"));
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const Channels ch;
  CamerasNode cameras(lcm, ch, sc);
  EstimatorNode estimator(lcm, ch, sc);
  asv::joint_command_t c{};
  c.utime = wallMicros();
  c.seq = 1;
  c.num_joints = 3;
  c.velocity = {0.1, 0.1, 0.1};
  pub(lcm, ch.camera_joint_command, c);
  asv::joint_state_t s{};
  s.utime = wallMicros();
  s.seq = 1;
  s.num_joints = 2;
  s.position = {0.0, 2.0};  // camera 2's pan 115 deg: outside its +-30 deg
  s.velocity = {0.0, 0.0};
  pub(lcm, ch.camera_joint_state, s);
  std::atomic<bool> stop{false};
  ASSERT_TRUE(spin(lcm, {&cameras, &estimator}, stop, wallMicros() + 200'000));
  EXPECT_EQ(cameras.counters().invalid, 1);
  EXPECT_NE(cameras.counters().last_error.find("the cameras have 2 joints (camera 1: 1, camera 2: 1)"), std::string::npos) << cameras.counters().last_error;
  EXPECT_EQ(estimator.counters().invalid, 1);
  EXPECT_NE(estimator.counters().last_error.find("camera 2, joint 1"), std::string::npos) << estimator.counters().last_error;
  EXPECT_EQ(cameras.cameraJoints(1)[0], sc.active->theta0[0][0]);  // the refused command moved nothing
}

TEST(MessagingNodes, RobotStopsWithin100msOfTheLastCommandAndIgnoresStaleOnes) {
  const Scenario sc = defaultScenario();
  lcm::LCM lcm("memq://");
  const Channels ch;
  RobotNode robot(lcm, ch, sc, 1000.0, 0.1);
  std::atomic<bool> stop{false};
  JointCommand c;
  c.seq = 10;
  c.qdot = Eigen::VectorXd::Constant(6, 0.05);
  c.utime = wallMicros();
  const std::int64_t last_command = c.utime;  // memq delivers at once
  pub(lcm, ch.joint_command, toMessage(c));
  spin(lcm, {&robot}, stop, wallMicros() + 30000);
  EXPECT_NEAR(robot.arm().qdot()[0], 0.05, 1e-12);
  c.seq = 9;  // older: ignored
  c.qdot = Eigen::VectorXd::Constant(6, -0.05);
  pub(lcm, ch.joint_command, toMessage(c));
  std::int64_t stopped_at = 0;
  struct Probe : Node {
    Probe(lcm::LCM& l, const Channels& k, const RobotNode& r, std::int64_t& stopped) : Node(l, k), robot(r), at(stopped) {}
    const char* name() const override { return "probe"; }
    std::int64_t tick(std::int64_t now) override {
      if (!at && robot.arm().qdot().norm() == 0) at = now;
      return now + 200;
    }
    const RobotNode& robot;
    std::int64_t& at;
  } probe(lcm, ch, robot, stopped_at);
  spin(lcm, {&robot, &probe}, stop, wallMicros() + 300000);
  EXPECT_EQ(robot.counters().stale, 1);
  ASSERT_GT(stopped_at, 0);
  EXPECT_GT(stopped_at - last_command, 95000);   // not before the watchdog period
  EXPECT_LT(stopped_at - last_command, 105000);  // and within it (+ a robot period and scheduling)
}

TEST(MessagingNodes, ControllerCommandsZeroOnAStalePoseAndActsOnlyOnTheNewest) {
  const Scenario sc = defaultScenario();
  lcm::LCM lcm("memq://");
  const Channels ch;
  ControllerNode controller(lcm, ch, sc);
  std::vector<asv::joint_command_t> commands;
  std::vector<asv::servo_status_t> statuses;
  struct Rec {
    std::vector<asv::joint_command_t>* c;
    std::vector<asv::servo_status_t>* s;
    void cmd(const lcm::ReceiveBuffer*, const std::string&, const asv::joint_command_t* m) { c->push_back(*m); }
    void st(const lcm::ReceiveBuffer*, const std::string&, const asv::servo_status_t* m) { s->push_back(*m); }
  } rec{&commands, &statuses};
  lcm.subscribe(ch.joint_command, &Rec::cmd, &rec);
  lcm.subscribe(ch.servo_status, &Rec::st, &rec);
  JointState js;
  js.utime = wallMicros();
  js.q = sc.q0;
  js.qdot = Eigen::VectorXd::Zero(6);
  pub(lcm, ch.joint_state, toMessage(js));
  // Three poses queued at once: only the newest (seq 3) is acted on; a fresh one moves the arm. Their
  // stamps come from a host whose clock is 250 ms ahead: the age is latency_us + the time here.
  const Pose c1Mo = (sc.robot.forwardKinematics(sc.q0) * sc.eMc1_true).inverse() * sc.rMo;
  for (int seq = 1; seq <= 3; ++seq) {
    PoseMessage p;
    p.utime = wallMicros() + 250000;
    p.latency_us = 5000;
    p.seq = seq;
    p.parent = "c1";
    p.child = "o";
    p.estimate.c1Mo = c1Mo;
    p.estimate.cameras = 2;
    pub(lcm, ch.target_pose, toMessage(p));
  }
  std::atomic<bool> stop{false};
  spin(lcm, {&controller}, stop, wallMicros() + 20000);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].state, static_cast<int>(ServoState::Servoing));
  EXPECT_GE(statuses[0].pose_age_us, 5000);  // its latency, plus its time here (memq: at once)
  EXPECT_LT(statuses[0].pose_age_us, 5000 + 20000);
  EXPECT_EQ(statuses[0].lost_poses, 0);
  EXPECT_GT(Eigen::Map<const Eigen::VectorXd>(commands[0].velocity.data(), 6).norm(), 1e-3);
  // A pose captured three camera periods ago (its latency says so; its stamp, on the other host's
  // clock, would look fresh): zero velocity, STALE_POSE.
  PoseMessage old;
  old.utime = wallMicros() + 250000;
  old.latency_us = static_cast<std::int64_t>(3 * sc.dt_s * 1e6);
  old.seq = 4;
  old.parent = "c1";
  old.child = "o";
  old.estimate.c1Mo = c1Mo;
  old.estimate.cameras = 2;
  pub(lcm, ch.target_pose, toMessage(old));
  // And an out-of-order one (seq 2 again): ignored and counted.
  old.seq = 2;
  pub(lcm, ch.target_pose, toMessage(old));
  spin(lcm, {&controller}, stop, wallMicros() + 20000);
  ASSERT_GE(statuses.size(), 2u);
  EXPECT_EQ(statuses[1].state, static_cast<int>(ServoState::StalePose));
  EXPECT_GE(statuses[1].pose_age_us, static_cast<std::int64_t>(3 * sc.dt_s * 1e6));
  EXPECT_EQ(Eigen::Map<const Eigen::VectorXd>(commands[1].velocity.data(), 6).norm(), 0.0);
  EXPECT_EQ(controller.counters().stale, 1);
  // No pose at all for longer than two camera periods: zero commands keep coming.
  spin(lcm, {&controller}, stop, wallMicros() + static_cast<std::int64_t>(5 * sc.dt_s * 1e6));
  EXPECT_GE(statuses.size(), 3u);
  EXPECT_EQ(Eigen::Map<const Eigen::VectorXd>(commands.back().velocity.data(), 6).norm(), 0.0);
}

// The fuzzer publishes mutated copies of valid messages of every type on every channel of ours.
// It is paced by the loop's own work, not the clock: kPerFrame messages of each type for every frame
// the cameras node has captured (2000 a second at 30 Hz), so that the garbage's share of the traffic
// is the same on any machine, sanitizers or not.
struct Fuzzer : Node {
  Fuzzer(lcm::LCM& l, const Channels& c, const CamerasNode& cameras) : Node(l, c), cameras_(cameras) {}
  const char* name() const override { return "fuzzer"; }
  std::int64_t tick(std::int64_t now) override {
    if (now < next) return next;  // ticks also come after every batch of messages
    next = now + 5000;
    const long allowed = std::min<long>(kPerType, 10 + kPerFrame * static_cast<long>(cameras_.frames()));
    for (; sent < allowed; ++sent) {
      one(g.jointState(), ch_.joint_state);
      one(g.jointCommand(), ch_.joint_command);
      one(g.features(), rng() % 2 ? ch_.features1 : ch_.features2);
      one(g.pose(), ch_.target_pose);
      one(g.status(), ch_.servo_status);
      one(g.targetState(), ch_.target_state);
    }
    return next;
  }
  template <class T>
  void one(const T& m, const std::string& channel) {
    std::vector<std::uint8_t> b = encode(m);
    switch (rng() % 3) {
      case 0: b.resize(rng() % b.size()); break;
      case 1: if (b.size() >= 12) putInt32(b, 8 + rng() % (b.size() - 11), static_cast<std::int32_t>(rng())); break;
      default: for (int i = 0; i < 3; ++i) b[8 + rng() % (b.size() - 8)] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
    }
    lcm_.publish(channel, b.data(), static_cast<unsigned>(b.size()));
  }
  static constexpr int kPerType = 10000;  // mutated messages per type
  static constexpr long kPerFrame = 67;   // of each type per captured frame
  const CamerasNode& cameras_;
  int sent = 0;
  std::int64_t next = 0;
  Gen g;
  std::mt19937_64 rng{99};
};

TEST(MessagingNodes, FuzzingEveryChannelLeavesTheNodesServoingWithoutLeaks) {
  const Scenario sc = defaultScenario();
  lcm::LCM lcm("memq://");
  const Channels ch;
  RobotNode robot(lcm, ch, sc, 500.0);
  CamerasNode cameras(lcm, ch, sc);
  EstimatorNode estimator(lcm, ch, sc);
  ControllerNode controller(lcm, ch, sc);
  Fuzzer fuzzer(lcm, ch, cameras);
  std::atomic<bool> stop{false};
  const long rss0 = residentKiB();
  const std::int64_t t0 = wallMicros();
  // Phases: fuzzing (about 150 frames, 5 s at 30 Hz), then 20 frames of clean traffic. Counts of
  // valid work at each boundary. The deadline only stops a hung loop.
  struct Watch : Node {
    Watch(lcm::LCM& l, const Channels& c, const Fuzzer& f, const CamerasNode& m, const EstimatorNode& e, const ControllerNode& k,
          const RobotNode& r, std::atomic<bool>& s)
        : Node(l, c), fz(f), cam(m), est(e), ctl(k), rob(r), stop(s) {}
    const char* name() const override { return "watch"; }
    std::int64_t tick(std::int64_t now) override {
      if (fuzz_end == 0 && fz.sent >= Fuzzer::kPerType) {
        fuzz_end = now;
        poses_fuzz = est.poses();
        frames_fuzz = cam.frames();
        commands_fuzz = ctl.counters().published;
      }
      // The clean phase lasts until 20 more frames were captured (its length in seconds depends on
      // the machine and on sanitizers), at most 60 s.
      if (fuzz_end && (cam.frames() - frames_fuzz >= 20 || now - fuzz_end > 60000000)) {
        poses_end = est.poses();
        frames_end = cam.frames();
        commands_end = ctl.counters().published;
        states_end = rob.counters().published;
        stop = true;
      }
      return now + 10000;
    }
    const Fuzzer& fz;
    const CamerasNode& cam;
    const EstimatorNode& est;
    const ControllerNode& ctl;
    const RobotNode& rob;
    std::atomic<bool>& stop;
    std::int64_t fuzz_end = 0, poses_fuzz = 0, frames_fuzz = 0, commands_fuzz = 0, poses_end = 0, frames_end = 0, commands_end = 0,
                 states_end = 0;
  } watch(lcm, ch, fuzzer, cameras, estimator, controller, robot, stop);
  ASSERT_TRUE(spin(lcm, {&robot, &cameras, &estimator, &controller, &fuzzer, &watch}, stop, t0 + 300'000'000));
  ASSERT_EQ(fuzzer.sent, Fuzzer::kPerType);
  const double fuzz_s = static_cast<double>(watch.fuzz_end - t0) * 1e-6;
  // Valid messages went on being processed while the fuzzer ran, and after it: frames paired into
  // poses, poses into commands, commands into joint states (30 Hz camera, 500 Hz robot).
  // The camera rate itself depends on the machine's load; what must hold is that frames keep
  // becoming poses: most of them under fuzzing (queues shared with garbage drop some), all but a
  // couple once it stops.
  EXPECT_GT(watch.frames_fuzz, 15) << "fuzzing for " << fuzz_s << " s";
  EXPECT_GT(static_cast<double>(watch.poses_fuzz), 0.5 * static_cast<double>(watch.frames_fuzz));
  EXPECT_GT(watch.commands_fuzz, watch.poses_fuzz);
  EXPECT_GE(watch.frames_end - watch.frames_fuzz, 20);
  EXPECT_GE(watch.poses_end - watch.poses_fuzz, watch.frames_end - watch.frames_fuzz - 2);
  EXPECT_GT(watch.commands_end - watch.commands_fuzz, 2 * (watch.poses_end - watch.poses_fuzz) - 10);
  // The robot kept publishing its state (one thread runs all five nodes here, the renders included,
  // so its rate is a fraction of 500 Hz): at least a few states per camera frame.
  EXPECT_GT(watch.states_end, 3 * watch.frames_end);
  for (const Node* n : std::vector<const Node*>{&robot, &cameras, &estimator, &controller}) {
    const NodeCounters& k = n->counters();
    EXPECT_GT(k.decode_errors, 100) << n->name();  // the garbage was seen, counted and dropped
    EXPECT_GT(k.invalid, 100) << n->name();
  }
  EXPECT_LT(residentKiB() - rss0, 200 * 1024);  // no runaway allocation from hostile counts
}

// ---- the in-process run mirrored onto LCM ------------------------------------------------------

TEST(MessagingMirror, AnInProcessRunPublishesEveryMessageOnTheNodesChannels) {
  Scenario sc = defaultScenario();
  sc.max_steps = 12;
  sc.controller = ControllerKind::Pbvs;  // its error is that of the mirrored estimate itself (tracking's is the filter's)
  lcm::LCM lcm("memq://");
  const Channels ch;
  LcmMirror mirror(lcm, ch);
  std::map<std::string, int> seen;
  std::vector<asv::pose_t> poses;
  struct Rec {
    std::map<std::string, int>* seen;
    std::vector<asv::pose_t>* poses;
    void any(const lcm::ReceiveBuffer* rb, const std::string& channel) {
      ++(*seen)[channel];
      asv::pose_t p;
      std::string why;
      if (channel == "ASV_TARGET_POSE" && safeDecode(rb->data, rb->data_size, p, why)) poses->push_back(p);
    }
  } rec{&seen, &poses};
  lcm.subscribe("ASV_.*", &Rec::any, &rec);
  const SimulationResult r = runSimulation(sc, {}, &mirror);
  while (lcm.handleTimeout(0) > 0) {
  }
  const int n = r.iterations;
  EXPECT_EQ(seen[ch.joint_state], n);
  EXPECT_EQ(seen[ch.features1], n);
  EXPECT_EQ(seen[ch.features2], n);
  EXPECT_EQ(seen[ch.target_pose], n);
  EXPECT_EQ(seen[ch.joint_command], n);
  EXPECT_EQ(seen[ch.servo_status], n);
  // The mirrored estimate is the one the loop used: its error matches the step log.
  ASSERT_EQ(static_cast<int>(poses.size()), n);
  for (int i = 0; i < n; ++i) {
    if (!poses[static_cast<std::size_t>(i)].valid) continue;
    const PoseMessage p = fromMessage(poses[static_cast<std::size_t>(i)]);
    const PoseDistance e = distance(sc.cdMo * p.estimate.c1Mo->inverse(), Pose());
    EXPECT_NEAR(e.translation_m * 1e3, r.log[static_cast<std::size_t>(i)].estimated_translation_mm, 1e-9);
    EXPECT_EQ(poses[static_cast<std::size_t>(i)].utime, static_cast<std::int64_t>(std::llround(i * sc.dt_s * 1e6)));
  }
}

TEST(MessagingMirror, ActiveCamerasMirrorTheReadingsAndTheHandsPose) {
  Scenario sc = loadCalibratedScenario(test::sourcePath("config/scenario/active.yaml"));
  sc.max_steps = 12;
  sc.controller = ControllerKind::Pbvs;
  lcm::LCM lcm("memq://");
  const Channels ch;
  LcmMirror mirror(lcm, ch);
  struct Rec {
    std::vector<asv::joint_state_t> readings;
    std::vector<asv::pose_t> poses;
    void reading(const lcm::ReceiveBuffer*, const std::string&, const asv::joint_state_t* m) { readings.push_back(*m); }
    void pose(const lcm::ReceiveBuffer*, const std::string&, const asv::pose_t* m) { poses.push_back(*m); }
  } rec;
  lcm.subscribe(ch.camera_joint_state, &Rec::reading, &rec);
  lcm.subscribe(ch.target_pose, &Rec::pose, &rec);
  const SimulationResult r = runSimulation(sc, {}, &mirror);
  while (lcm.handleTimeout(0) > 0) {
  }
  const int n = r.iterations;
  ASSERT_EQ(static_cast<int>(rec.readings.size()), n);
  ASSERT_EQ(static_cast<int>(rec.poses.size()), n);
  for (int i = 0; i < n; ++i) {
    const asv::joint_state_t& m = rec.readings[static_cast<std::size_t>(i)];
    EXPECT_EQ(m.seq, i);
    ASSERT_EQ(m.num_joints, 2);
    // A reading is the TRUE angle as the shutter opened, plus the zero offset, plus noise (0.01 deg).
    const StepLog& log = r.log[static_cast<std::size_t>(i)];
    EXPECT_NEAR(m.position[0], log.theta1[0] + sc.active->encoders[0].zero_offset_rad[0], 6 * sc.active->encoders[0].noise_sigma_rad[0] + 1e-12);
    EXPECT_NEAR(m.position[1], log.theta2[0] + sc.active->encoders[1].zero_offset_rad[0], 6 * sc.active->encoders[1].noise_sigma_rad[0] + 1e-12);
    // The servoed frame is the hand: its estimated error is the log's.
    const asv::pose_t& p = rec.poses[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.parent_frame, "e");
    if (!p.valid) continue;
    const PoseMessage pm = fromMessage(p);
    EXPECT_NEAR(distance(sc.servoGoal() * pm.estimate.c1Mo->inverse(), Pose()).translation_m * 1e3, log.estimated_translation_mm, 1e-9);
  }
}

}  // namespace
}  // namespace asv::msg
