// The table subcommands as a user runs them (BRDF_TOOL_PATH): lut-info on good and broken
// files (exit status and the one-line message), lut-check's JSON keys, bake/bench --help.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "kernel_fixture.h"
#include "lut/bake/baker.h"
#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"
#include "tiny_bake.h"

namespace brdf {
namespace {

using ::testing::HasSubstr;

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

CliRun run(const std::string& args) {
  const std::string o = ::testing::TempDir() + "cli_out.txt", e = ::testing::TempDir() + "cli_err.txt";
  const std::string cmd = std::string(BRDF_TOOL_PATH) + " " + args + " >" + o + " 2>" + e;
  CliRun r;
  const int st = std::system(cmd.c_str());
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

std::string write_fixture(const std::string& name) {
  const rt::testing::Fixture fx;
  const std::string path = ::testing::TempDir() + name;
  rt::table_writer(fx.table).write(path);
  return path;
}

std::vector<std::uint8_t> read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void write_bytes(const std::string& p, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(Cli, LutInfoDescribesAValidFile) {
  const std::string path = write_fixture("info.lut");
  const CliRun r = run("lut-info " + path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("correction table format 1.0"));
  EXPECT_THAT(r.out, HasSubstr("material 1 'gloss': solar term log2 table, rank 2"));
  EXPECT_THAT(r.out, HasSubstr("material 0 'paint': solar term lambertian"));
  EXPECT_THAT(r.out, HasSubstr("material 2 'dropped': solar term dropped"));
  EXPECT_THAT(r.out, HasSubstr("64 segments per octave"));
}

TEST(Cli, LutInfoRefusesBrokenFilesWithOneClearLine) {
  const std::string path = write_fixture("broken.lut");
  const auto good = read_bytes(path);
  const lut::LutFile f = lut::LutFile::parse(good, "x");
  // Wrong checksum (a payload byte changed).
  auto b = good;
  b[f.info("MAT.1.BASIS").offset + 9] ^= 0x40;
  write_bytes(path, b);
  CliRun r = run("lut-info " + path);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("brdf lut-info: " + path + ": section 'MAT.1.BASIS' checksum mismatch"));
  // Truncated.
  write_bytes(path, std::vector<std::uint8_t>(good.begin(), good.end() - 100));
  r = run("lut-info " + path);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("truncated"));
  // Wrong version.
  b = good;
  lut::store_le<std::uint16_t>(b.data() + 8, 9);
  lut::store_le(b.data() + 60, lut::crc32(std::span(b).first(60)));
  write_bytes(path, b);
  r = run("lut-info " + path);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("unsupported format version 9.0"));
  // Not a table at all.
  write_bytes(path, {'h', 'e', 'l', 'l', 'o'});
  r = run("lut-info " + path);
  EXPECT_EQ(r.status, 2);
  std::remove(path.c_str());
}

TEST(Cli, LutCheckWritesTheIssueJsonKeys) {
  const auto& res = bake::testing::tiny_bake();
  const std::string path = ::testing::TempDir() + "tiny_cli.lut", js = ::testing::TempDir() + "check.json";
  bake::write_lut(res, bake::testing::tiny_scene(), path, "test");
  const CliRun r = run("lut-check " + path + " --json " + js + " --theta-s 3 --geometries 6 --temperatures 1");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("within budget"));
  const std::string j = slurp(js);
  for (const char* key : {"\"worst_bt_K\"", "\"rms_bt_K\"", "\"worst_rel_radiance_error\"", "\"n_samples\""})
    EXPECT_THAT(j, HasSubstr(key));
  std::remove(path.c_str());
}

TEST(Cli, HelpOfEveryTableSubcommand) {
  for (const char* sub : {"bake", "lut-info", "lut-check", "bench"}) {
    const CliRun r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_THAT(r.out, HasSubstr("usage: brdf " + std::string(sub))) << sub;
  }
  EXPECT_EQ(run("bake --scene").status, 2);
}

}  // namespace
}  // namespace brdf
