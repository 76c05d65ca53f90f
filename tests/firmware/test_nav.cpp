// Navigation input: the record format of nav_source.h (parser, line assembly), its transports
// (regular file, named pipe, UDP on loopback) and the per-line interpolation. Exact values,
// angles to 1e-9 deg.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <string>

#include "firmware/drivers/nav_transports.h"
#include "firmware/pipeline/nav_interpolator.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;

TEST(NavRecord, ParsesTheDocumentedFormat) {
  NavRecord r;
  ErrorText why;
  ASSERT_EQ(parse_nav_record("1718964000.020,34.5,-117.25,1500.0,0.50,-1.20,90.00", r, why),
            Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 1718964000.020);
  EXPECT_DOUBLE_EQ(r.lat_deg, 34.5);
  EXPECT_DOUBLE_EQ(r.lon_deg, -117.25);
  EXPECT_DOUBLE_EQ(r.height_m, 1500.0);
  EXPECT_DOUBLE_EQ(r.roll_deg, 0.5);
  EXPECT_DOUBLE_EQ(r.pitch_deg, -1.2);
  EXPECT_DOUBLE_EQ(r.yaw_deg, 90.0);
  ASSERT_EQ(parse_nav_record(" 1.5 , 0 , 0 , 0 , 0 , 0 , 0 \r", r, why), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 1.5);
  EXPECT_EQ(parse_nav_record("", r, why), Status::kWouldBlock);
  EXPECT_EQ(parse_nav_record("# t_utc_s,lat_deg,...", r, why), Status::kWouldBlock);
}

TEST(NavRecord, RefusesMalformedRecordsWithTheReason) {
  NavRecord r;
  ErrorText why;
  struct Case {
    const char* line;
    const char* reason;
  };
  const Case cases[] = {
      {"1,2,3,4,5,6", "has 6 fields, expected 7"},
      {"1,2,3,4,5,6,7,8", "more than 7 fields"},
      {"1,2,3,x,5,6,7", "field 4 (height_m) is not a finite number: 'x'"},
      {"1,2,3,,5,6,7", "field 4 (height_m) is not a finite number"},
      {"1,nan,3,4,5,6,7", "field 2 (lat_deg) is not a finite number"},
      {"1,91,3,4,5,6,7", "field 2 (lat_deg) = 91 is outside [-90, 90]"},
      {"1,2,181,4,5,6,7", "field 3 (lon_deg) = 181 is outside [-180, 180]"},
      {"0,2,3,4,5,6,7", "field 1 (t_utc_s) = 0 is outside"},
      {"1,2,3,4,5,95,7", "field 6 (pitch_deg) = 95 is outside [-90, 90]"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(parse_nav_record(c.line, r, why), Status::kCorrupt) << c.line;
    EXPECT_NE(std::string(why.c_str()).find(c.reason), std::string::npos) << why.c_str();
  }
}

TEST(NavRecord, FormatRoundTripsAtItsStatedPrecision) {
  const NavRecord in{1718998200.123456, 34.12345678, -117.98765432, 1523.125,
                     1.23456,           -0.5,        271.25};
  char buf[256];
  const std::size_t n = format_nav_record(in, buf, sizeof buf);
  ASSERT_GT(n, 0u);
  ASSERT_EQ(buf[n - 1], '\n');
  NavRecord out;
  ErrorText why;
  ASSERT_EQ(parse_nav_record(std::string_view(buf, n - 1), out, why), Status::kOk) << why.c_str();
  EXPECT_NEAR(out.t_utc_s, in.t_utc_s, 1e-6);
  EXPECT_NEAR(out.lat_deg, in.lat_deg, 1e-8);
  EXPECT_NEAR(out.lon_deg, in.lon_deg, 1e-8);
  EXPECT_NEAR(out.yaw_deg, in.yaw_deg, 1e-5);
  EXPECT_EQ(format_nav_record(in, buf, 10), 0u);  // does not fit
}

TEST(LineAssembler, SplitsLinesAndDropsOverlongOnes) {
  LineAssembler a;
  auto feed = [&](const std::string& s) {
    std::memcpy(a.space(), s.data(), s.size());
    a.commit(s.size());
  };
  std::string_view line;
  bool overlong = false;
  feed("ab\ncd");
  ASSERT_TRUE(a.next_line(line, overlong));
  EXPECT_EQ(line, "ab");
  EXPECT_FALSE(a.next_line(line, overlong));
  feed("e\n");
  ASSERT_TRUE(a.next_line(line, overlong));
  EXPECT_EQ(line, "cde");
  EXPECT_FALSE(overlong);
  feed(std::string(LineAssembler::kMaxLine + 10, 'x'));
  EXPECT_FALSE(a.next_line(line, overlong));
  feed("yy\nok\n");
  ASSERT_TRUE(a.next_line(line, overlong));
  EXPECT_TRUE(overlong);  // the remnant of the long line, reported once
  ASSERT_TRUE(a.next_line(line, overlong));
  EXPECT_EQ(line, "ok");
  EXPECT_FALSE(overlong);
}

TEST(StreamNavSource, ReadsAFileSkippingBadRecordsToTheEnd) {
  TempDir dir;
  const std::string path = dir.file("nav.csv");
  std::ofstream(path) << "# t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n"
                      << "100.0,10,20,30,1,2,3\n"
                      << "\n"
                      << "100.5,10,20,30,1,2,bad\n"
                      << "101.0,11,21,31,1,2,3";  // no final newline
  StreamNavSource src(path);
  ASSERT_EQ(src.open(), Status::kOk);
  NavRecord r;
  ASSERT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 100.0);
  ASSERT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kCorrupt);
  EXPECT_NE(std::string(src.last_error()).find("nav.csv: line 4: nav record field 7 (yaw_deg)"),
            std::string::npos)
      << src.last_error();
  ASSERT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 101.0);
  EXPECT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kEndOfStream);
  StreamNavSource missing(dir.file("none.csv"));
  EXPECT_EQ(missing.open(), Status::kNoDevice);
}

TEST(StreamNavSource, ANamedPipeWithoutAWriterJustHasNoDataYet) {
  TempDir dir;
  const std::string path = dir.file("nav.fifo");
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  StreamNavSource src(path);
  ASSERT_EQ(src.open(), Status::kOk);
  NavRecord r;
  EXPECT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kTimeout);
  const int w = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
  ASSERT_GE(w, 0);
  const std::string text = "200.0,1,2,3,4,5,6\n200.02,1,2,3,4,5,7\n";
  ASSERT_EQ(::write(w, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ASSERT_EQ(src.read(std::chrono::milliseconds{100}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.yaw_deg, 6.0);
  ASSERT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.yaw_deg, 7.0);
  EXPECT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kTimeout);
  ::close(w);  // the writer goes away: still no end, the nav process may come back
  EXPECT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kTimeout);
}

TEST(UdpNavSource, ReceivesRecordsOnLoopback) {
  UdpNavSource src(0);
  ASSERT_EQ(src.open(), Status::kOk) << src.last_error();
  ASSERT_GT(src.bound_port(), 0);
  NavRecord r;
  EXPECT_EQ(src.read(std::chrono::milliseconds{0}, r), Status::kTimeout);
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(src.bound_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const std::string two = "300.0,1,2,3,4,5,6\n300.02,1,2,3,4,5,7\n";
  const std::string one = "300.04,1,2,3,4,5,8";  // a datagram is whole records
  ::sendto(s, two.data(), two.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  ::sendto(s, one.data(), one.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  ::close(s);
  double yaw[3] = {};
  for (double& y : yaw) {
    ASSERT_EQ(src.read(std::chrono::milliseconds{500}, r), Status::kOk);
    y = r.yaw_deg;
  }
  EXPECT_EQ(yaw[0], 6.0);
  EXPECT_EQ(yaw[1], 7.0);
  EXPECT_EQ(yaw[2], 8.0);
}

TEST(FakeNavSource, RecordsComeWhenTheirTimeHasCome) {
  FakeClock clock(1000 * kNsPerSecond, 1718998200LL * kNsPerSecond);
  FakeNavConfig cfg;
  cfg.corrupt_records = {2};
  FakeNavSource nav(clock, cfg);
  NavRecord r;
  ASSERT_EQ(nav.read(std::chrono::milliseconds{0}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 1718998200.0);
  EXPECT_EQ(nav.read(std::chrono::milliseconds{0}, r), Status::kTimeout);
  clock.advance_by(40'000'000);
  ASSERT_EQ(nav.read(std::chrono::milliseconds{0}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 1718998200.02);
  EXPECT_EQ(nav.read(std::chrono::milliseconds{0}, r), Status::kCorrupt);
  // The straight line: 60 m/s at heading 70 deg for 0.02 s.
  const NavRecord t0 = nav.truth(1718998200.0), t1 = nav.truth(1718998201.0);
  const double north = (t1.lat_deg - t0.lat_deg) * 3.14159265358979323846 / 180 * 6371008.8;
  EXPECT_NEAR(north, 60.0 * std::cos(70.0 * 3.14159265358979323846 / 180), 1e-6);
}

NavRecord rec(double t, double lat, double yaw) { return {t, lat, 10.0, 100.0, 1.0, 2.0, yaw}; }

TEST(NavInterpolator, InterpolatesExtrapolatesAndFlagsStaleness) {
  NavInterpolator nav(64, 0.1, 1.0);
  EXPECT_EQ(nav.at(5.0).quality, NavQuality::kNone);
  ASSERT_TRUE(nav.push(rec(10.0, 1.0, 359.0)));
  ASSERT_TRUE(nav.push(rec(10.2, 2.0, 1.0)));
  EXPECT_FALSE(nav.push(rec(10.2, 3.0, 1.0)));  // not later: refused
  NavSample s = nav.at(10.1);
  EXPECT_EQ(s.quality, NavQuality::kInterpolated);
  EXPECT_NEAR(s.lat_deg, 1.5, 1e-12);
  EXPECT_NEAR(s.yaw_deg, 0.0, 1e-9);  // across north along the shorter arc, not 180
  s = nav.at(10.25);
  EXPECT_EQ(s.quality, NavQuality::kExtrapolated);
  EXPECT_NEAR(s.lat_deg, 2.25, 1e-12);
  EXPECT_NEAR(s.yaw_deg, 1.5, 1e-9);
  s = nav.at(10.5);
  EXPECT_EQ(s.quality, NavQuality::kStale);
  EXPECT_NEAR(s.lat_deg, 2.0, 1e-12);
  EXPECT_EQ(nav.at(9.0).quality, NavQuality::kStale);
  // An outage longer than max_gap_s is not bridged.
  ASSERT_TRUE(nav.push(rec(12.0, 5.0, 1.0)));
  s = nav.at(11.5);
  EXPECT_EQ(s.quality, NavQuality::kStale);
  EXPECT_NEAR(s.lat_deg, 5.0, 1e-12);  // the nearer record
}

TEST(NavInterpolator, KeepsTheLatestRecordsInItsRing) {
  NavInterpolator nav(64, 0.1, 1.0);
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(nav.push(rec(i * 0.02, i, 0.0)));
  EXPECT_EQ(nav.size(), 64u);
  EXPECT_NEAR(nav.latest_time(), 199 * 0.02, 1e-12);
  EXPECT_NEAR(nav.at(199 * 0.02 - 0.01).lat_deg, 198.5, 1e-9);
  EXPECT_EQ(nav.at(0.5).quality, NavQuality::kStale);  // older than the ring holds
}

}  // namespace
}  // namespace brdf::fw
