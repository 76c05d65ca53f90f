// Signed tables on the board (LutHolder with a trusted key, brdf-sensor --trust-key): only a
// table signed by the configured key is swapped in, at start and on a live swap; an unsigned,
// altered or otherwise-signed table is refused, counted (lut_rejected, signature_refused),
// recorded in the products (lut_rejected marker) and the table in use stays.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "firmware/app/options.h"
#include "firmware/app/sensor_app.h"
#include "firmware/app/simulation.h"
#include "lut/format/lut_file.h"
#include "lut/format/signature.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace brdf::fw::fwtest;

constexpr std::uint32_t kBands = 8;

// A table written unsigned and signed with `key`.
std::string write_signed(const TempDir& dir, const lut::SecretKey& key, const std::string& name) {
  lut::FileWriter w = rt::table_writer(make_table(kBands));
  lut::sign(w, key);
  const std::string path = dir.file(name);
  w.write(path);
  return path;
}

// The signed table with one byte of its first section changed and every checksum recomputed:
// the container accepts it, only the signature can refuse it.
std::string write_tampered(const TempDir& dir, const std::string& signed_path,
                           const std::string& name) {
  const lut::LutFile f = lut::LutFile::read(signed_path);
  lut::FileWriter w;
  bool first = true;
  for (const lut::SectionInfo& s : f.sections()) {
    const auto b = f.bytes(s.tag);
    std::vector<std::uint8_t> bytes(b.begin(), b.end());
    if (first) bytes[0] ^= 0x20;
    first = false;
    w.add(s.tag, s.type, std::move(bytes));
  }
  const std::string path = dir.file(name);
  w.write(path);
  return path;
}

std::string not_signed(const std::string& path, const lut::PublicKey& k) {
  return "table refused, previous one stays in use: " + path +
         ": not signed (no SIGN section); a table signed by the trusted key " + k.id_hex() +
         " is required";
}

TEST(TrustKey, AtStartOnlyASignedTableIsAccepted) {
  TempDir dir;
  const lut::SecretKey key = lut::SecretKey::generate(), other = lut::SecretKey::generate();
  const std::string good = write_signed(dir, key, "good.lut");
  const std::string foreign = write_signed(dir, other, "foreign.lut");
  const std::string plain = write_table(dir, kBands, "plain.lut");

  LutHolder holder(LutRequirements{kBands, {}, 1e-3, "paint"}, key.public_key());
  EXPECT_TRUE(holder.requires_signature());
  std::string message;
  EXPECT_FALSE(holder.load(plain, message));
  EXPECT_EQ(message, not_signed(plain, key.public_key()));
  EXPECT_FALSE(holder.load(foreign, message));
  EXPECT_EQ(message, "table refused, previous one stays in use: " + foreign + ": signed by key " +
                         other.public_key().id_hex() + ", not by the trusted key " +
                         key.public_key().id_hex());
  EXPECT_EQ(holder.current(), nullptr);
  EXPECT_EQ(holder.rejected(), 2u);
  EXPECT_EQ(holder.signature_refused(), 2u);
  ASSERT_TRUE(holder.load(good, message)) << message;
  EXPECT_EQ(message, "table " + good +
                         " generation 1 in use from the next line (8 bands, material 'paint', "
                         "signed by key " +
                         key.public_key().id_hex() + ")");
  EXPECT_EQ(holder.current()->signed_by, key.public_key().id_hex());

  // Without a key the same unsigned table loads (unsigned files stay usable), and a corrupt
  // file is still a container refusal, not a signature refusal.
  LutHolder open(LutRequirements{kBands, {}, 1e-3, "paint"});
  EXPECT_FALSE(open.requires_signature());
  EXPECT_TRUE(open.load(plain, message)) << message;
  EXPECT_TRUE(open.current()->signed_by.empty());
  std::vector<char> bytes = read_raw<char>(good);
  bytes[bytes.size() / 2] ^= 0x01;
  const std::string corrupt = dir.file("corrupt.lut");
  std::ofstream(corrupt, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_FALSE(holder.load(corrupt, message));
  EXPECT_THAT(message, StartsWith("table refused, previous one stays in use: " + corrupt + ": "));
  EXPECT_EQ(holder.rejected(), 3u);
  EXPECT_EQ(holder.signature_refused(), 2u);
  EXPECT_EQ(holder.generation(), 1u);
}

TEST(TrustKey, BadLiveSwapsKeepTheOldTableAndAreRecorded) {
  TempDir dir;
  const lut::SecretKey key = lut::SecretKey::generate(), other = lut::SecretKey::generate();
  const std::string first = write_signed(dir, key, "first.lut");
  const std::string second = write_signed(dir, key, "second.lut");
  const std::string plain = write_table(dir, kBands, "plain.lut");
  const std::string tampered = write_tampered(dir, second, "tampered.lut");
  const std::string foreign = write_signed(dir, other, "foreign.lut");
  TempDir out;
  SimulationConfig c;
  c.lines = 60;
  c.sensor.pixels = 64;
  SimulatedFlight flight(c, first, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.holder().set_trust_key(key.public_key());
  PipelineConfig pc;
  pc.threaded = false;
  std::vector<std::string> messages;
  std::vector<bool> accepted;
  pc.before_line = [&](std::uint64_t seq) {
    const std::string* offer = seq == 20   ? &plain
                               : seq == 30 ? &tampered
                               : seq == 40 ? &foreign
                               : seq == 50 ? &second
                                           : nullptr;
    if (offer == nullptr) return;
    std::string m;
    accepted.push_back(flight.holder().load(*offer, m));
    messages.push_back(m);
  };
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  EXPECT_EQ(accepted, (std::vector<bool>{false, false, false, true}));
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0], not_signed(plain, key.public_key()));
  EXPECT_EQ(messages[1], "table refused, previous one stays in use: " + tampered +
                             ": signature does not verify against the trusted key " +
                             key.public_key().id_hex() + " (the file was altered after signing)");
  EXPECT_EQ(messages[2], "table refused, previous one stays in use: " + foreign +
                             ": signed by key " + other.public_key().id_hex() +
                             ", not by the trusted key " + key.public_key().id_hex());
  EXPECT_THAT(messages[3], StartsWith("table " + second + " generation 2 in use"));
  EXPECT_EQ(flight.holder().rejected(), 3u);
  EXPECT_EQ(flight.holder().signature_refused(), 3u);
  EXPECT_EQ(flight.holder().swaps(), 1u);
  EXPECT_EQ(flight.pipeline()->counters().lines_written.load(), 60u);

  // Every line before the good swap was corrected with the first table.
  char base[32];
  std::snprintf(base, sizeof base, "sim_%04d_", 0);
  const std::vector<std::string> csv = read_lines(out.file(std::string(base) + "lines.csv"));
  std::vector<std::string> lines, rejected;
  for (const std::string& r : csv) {
    if (r.rfind("line,", 0) == 0) lines.push_back(r);
    if (r.rfind("lut_rejected,", 0) == 0) rejected.push_back(r);
  }
  ASSERT_EQ(lines.size(), 60u);
  for (std::size_t k = 0; k < 60; ++k) EXPECT_THAT(lines[k], EndsWith(k < 50 ? ",1" : ",2")) << k;
  ASSERT_EQ(rejected.size(), 3u);
  EXPECT_THAT(rejected[0], StartsWith("lut_rejected,20,20,1,"));
  EXPECT_THAT(rejected[1], StartsWith("lut_rejected,30,30,1,"));
  EXPECT_THAT(rejected[2], StartsWith("lut_rejected,40,40,1,"));
  const std::string summary = flight.pipeline()->summary_json(PipelineResult{});
  EXPECT_THAT(
      summary,
      HasSubstr(
          "\"lut_swaps\":1,\"lut_rejected\":3,\"lut_signature_refused\":3,\"lut_generation\":2,"));
}

TEST(TrustKey, AReloadRequestForAnUnsignedTableIsRefusedInTheThreadedPipeline) {
  // The SIGHUP path: request_lut_reload, acted on by the control thread.
  TempDir dir;
  const lut::SecretKey key = lut::SecretKey::generate();
  const std::string first = write_signed(dir, key, "first.lut");
  const std::string plain = write_table(dir, kBands, "plain.lut");
  TempDir out;
  SimulationConfig c;
  c.lines = 60;
  c.sensor.pixels = 64;
  SimulatedFlight flight(c, first, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.holder().set_trust_key(key.public_key());
  PipelineConfig pc;
  pc.threaded = true;
  Pipeline* self = nullptr;
  pc.before_line = [&](std::uint64_t seq) {
    if (seq != 30) return;
    self->request_lut_reload(plain);
    for (int i = 0; i < 2000 && flight.holder().rejected() == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  ASSERT_EQ(flight.run(pc, [&](Pipeline& p) { self = &p; }).status, Status::kOk);
  EXPECT_EQ(flight.holder().rejected(), 1u);
  EXPECT_EQ(flight.holder().signature_refused(), 1u);
  EXPECT_EQ(flight.holder().generation(), 1u);
  bool said = false;
  for (const std::string& l : flight.pipeline()->log_lines())
    said |= l.find(not_signed(plain, key.public_key())) != std::string::npos;
  EXPECT_TRUE(said);
}

struct AppRun {
  int status = -1;
  std::string out, err;
};

AppRun run_app(std::vector<std::string> args) {
  args.insert(args.begin(), "brdf-sensor");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  AppRun r;
  r.status = run_sensor_app(static_cast<int>(args.size()), argv.data());
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

TEST(TrustKey, BrdfSensorTrustKeyRefusesAnUnsignedTable) {
  TempDir dir;
  const lut::SecretKey key = lut::SecretKey::generate();
  const auto paths = lut::write_key_files(key, dir.file("ground"));
  const std::string good = write_signed(dir, key, "good.lut");
  const std::string plain = write_table(dir, kBands, "plain.lut");
  TempDir out;
  const std::vector<std::string> sim = {"--simulate",  "20",       "--sim-pixels", "32",
                                        "--out",       out.path(), "--material",   "paint",
                                        "--trust-key", paths[0]};
  std::vector<std::string> args = sim;
  args.insert(args.end(), {"--lut", plain});
  AppRun r = run_app(args);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "brdf-sensor: table refused: " + plain +
                       ": not signed (no SIGN section); a table signed by the trusted key " +
                       key.public_key().id_hex() + " is required\n");
  args = sim;
  args.insert(args.end(), {"--lut", good});
  r = run_app(args);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"lines_written\":20"));
  // The board path: the table is refused before any device is opened.
  Calibration(16, kBands, std::vector<float>(16 * kBands, 1e-3f),
              std::vector<float>(16 * kBands, 0.0f), std::vector<std::uint8_t>(16 * kBands, 0))
      .write(dir.file("board.cal"));
  r = run_app({"--lut", plain, "--calibration", dir.file("board.cal"), "--width", "16", "--height",
               "8", "--out", out.path(), "--status-period-ms", "0", "--gpio", "off", "--video",
               dir.file("no-such-video"), "--trust-key", paths[0]});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "brdf-sensor: " + not_signed(plain, key.public_key()) + "\n");
  // A key file that is not a public key.
  r = run_app({"--lut", good, "--calibration", dir.file("board.cal"), "--width", "16", "--height",
               "8", "--out", out.path(), "--status-period-ms", "0", "--gpio", "off", "--video",
               dir.file("no-such-video"), "--trust-key", paths[1]});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "brdf-sensor: " + paths[1] +
                       ": is a secret key file; give the public key (KEYBASE.pub)\n");
  EXPECT_THAT(Options::help_text(), HasSubstr("--trust-key"));
}

}  // namespace
}  // namespace brdf::fw
