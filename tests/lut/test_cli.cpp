// The table subcommands as a user runs them (BRDF_TOOL_PATH): lut-info on good and broken
// files (exit status and the one-line message), lut-check's JSON keys, bake/bench --help.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "kernel_fixture.h"
#include "lut/bake/baker.h"
#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/kernel.h"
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

// Scratch files unique to this process: other test binaries (other build trees, parallel
// ctest) share the temporary directory.
std::string scratch(const std::string& name) {
  return ::testing::TempDir() + "brdf_cli_" + std::to_string(::getpid()) + "_" + name;
}

CliRun run(const std::string& args) {
  const std::string o = scratch("out.txt"), e = scratch("err.txt");
  const std::string cmd = std::string(BRDF_TOOL_PATH) + " " + args + " >" + o + " 2>" + e;
  CliRun r;
  const int st = std::system(cmd.c_str());
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  std::remove(o.c_str());
  std::remove(e.c_str());
  return r;
}

std::string write_fixture(const std::string& name) {
  const rt::testing::Fixture fx;
  const std::string path = scratch(name);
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

// The one number after `"key": ` in a flat JSON text (NaN when the key is missing).
double json_number(const std::string& j, const std::string& key) {
  const auto at = j.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(j.c_str() + at + key.size() + 4, nullptr);
}

std::string version_text() {
  return std::to_string(lut::kFormatVersionMajor) + "." + std::to_string(lut::kFormatVersionMinor);
}

TEST(Cli, LutInfoDescribesAValidFile) {
  const std::string path = write_fixture("info.lut");
  const CliRun r = run("lut-info " + path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_THAT(r.out, HasSubstr("correction table format " + version_text()));
  EXPECT_THAT(r.out, HasSubstr("(all CRC-32 verified)"));
  EXPECT_THAT(r.out, HasSubstr("material 1 'gloss': solar term log2 table, rank 2"));
  EXPECT_THAT(r.out, HasSubstr("material 0 'paint': solar term lambertian"));
  EXPECT_THAT(r.out, HasSubstr("material 2 'dropped': solar term dropped"));
  EXPECT_THAT(r.out, HasSubstr("64 segments per octave"));
  EXPECT_THAT(r.out, HasSubstr("bands: 3,"));
  std::remove(path.c_str());
}

// Every refusal: exit status 2, nothing on stdout, exactly one line on stderr that names the
// subcommand, the file and the problem (the container's own message, lut/format/lut_file.cpp).
TEST(Cli, LutInfoRefusesBrokenFilesWithOneClearLine) {
  const std::string path = write_fixture("broken.lut");
  const auto good = read_bytes(path);
  const lut::LutFile f = lut::LutFile::parse(good, "x");
  const auto refused = [&](const std::vector<std::uint8_t>& bytes, const std::string& message) {
    write_bytes(path, bytes);
    for (const char* sub : {"lut-info", "lut-check"}) {
      const CliRun r = run(std::string(sub) + " " + path);
      EXPECT_EQ(r.status, 2) << sub << ": " << message;
      EXPECT_EQ(r.out, "") << sub;
      EXPECT_EQ(r.err, "brdf " + std::string(sub) + ": " + path + ": " + message + "\n") << sub;
    }
  };
  // Wrong checksum (one payload bit of the glossy material's basis flipped).
  auto b = good;
  const auto& basis = f.info("MAT.1.BASIS");
  b[basis.offset + 9] ^= 0x40;
  const std::uint32_t stored = basis.crc;
  const std::uint32_t now = lut::crc32(std::span(b).subspan(basis.offset, basis.size));
  char crcs[64];
  std::snprintf(crcs, sizeof crcs, "(stored 0x%08x, computed 0x%08x)", stored, now);
  refused(b, "section 'MAT.1.BASIS' checksum mismatch " + std::string(crcs));
  // Truncated: by 100 bytes, and inside the header.
  refused(std::vector<std::uint8_t>(good.begin(), good.end() - 100),
          "truncated: header says " + std::to_string(good.size()) + " bytes, file has " +
              std::to_string(good.size() - 100));
  refused(std::vector<std::uint8_t>(good.begin(), good.begin() + 40),
          "truncated: 40 bytes, shorter than the 64-byte header");
  // Wrong version (header CRC recomputed, so the version itself is what is refused).
  b = good;
  lut::store_le<std::uint16_t>(b.data() + 8, 9);
  lut::store_le(b.data() + 60, lut::crc32(std::span(b).first(60)));
  refused(b, "unsupported format version 9." + std::to_string(lut::kFormatVersionMinor) +
                 " (this reader reads versions 1.x to " + std::to_string(lut::kFormatVersionMajor) +
                 ".x)");
  // Not a table at all.
  std::vector<std::uint8_t> text(200, 'x');
  refused(text, "not a table file (bad magic number)");
  // A header byte changed without fixing its CRC.
  b = good;
  b[24] ^= 1;
  std::snprintf(crcs, sizeof crcs, "(stored 0x%08x, computed 0x%08x)",
                lut::load_le<std::uint32_t>(b.data() + 60), lut::crc32(std::span(b).first(60)));
  refused(b, "header checksum mismatch " + std::string(crcs));
  // Missing file.
  std::remove(path.c_str());
  const CliRun r = run("lut-info " + path);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf lut-info: " + path + ": cannot open\n");
}

TEST(Cli, LutCheckWritesTheIssueJsonKeysWithSaneValues) {
  const auto& res = bake::testing::tiny_bake();
  const std::string path = scratch("tiny.lut"), js = scratch("check.json");
  bake::write_lut(res, bake::testing::tiny_scene(), path, "test");
  const CliRun r =
      run("lut-check " + path + " --json " + js + " --theta-s 3 --geometries 6 --temperatures 1");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("within budget"));
  EXPECT_THAT(r.out, HasSubstr("material 'polished-aluminium': worst "));
  const std::string j = slurp(js);
  const double worst = json_number(j, "worst_bt_error_K"), rms = json_number(j, "rms_bt_error_K");
  const double rel = json_number(j, "worst_rel_radiance_error"), n = json_number(j, "n_samples");
  EXPECT_GT(worst, 0.0) << j;  // fixed point is never exact
  EXPECT_LE(worst, bake::testing::tiny_scene().budget_bt_K) << j;
  EXPECT_GE(worst, rms) << j;  // the RMS of values never exceeds their maximum
  EXPECT_GT(rms, 0.0) << j;
  EXPECT_GE(rel, 0.0) << j;
  EXPECT_LE(rel, bake::testing::tiny_scene().budget_relative_radiance) << j;
  EXPECT_GT(n, 100.0) << j;
  EXPECT_EQ(n, std::floor(n)) << j;
  EXPECT_THAT(j, HasSubstr("\"within_budget\": true"));
  // A scene whose materials differ from the file's is refused before measuring.
  const std::string other = scratch("other_scene.toml");
  {
    std::ofstream o(other);
    o << "[sensor]\nbands = [[8.6, 0.1], [10.5, 0.1]]\n[sun]\nzenith_deg = 30\n[[material]]\nname "
         "= \"p\"\n"
         "model = \""
      << bake::testing::examples_dir() << "/materials/lambertian_paint.toml\"\n";
  }
  const CliRun bad = run("lut-check " + path + " --scene " + other);
  EXPECT_EQ(bad.status, 2) << bad.out << bad.err;
  EXPECT_THAT(bad.err, HasSubstr("brdf lut-check: "));
  std::remove(other.c_str());
  std::remove(path.c_str());
  std::remove(js.c_str());
}

// The benchmark end to end on the test scene, as small as it goes: the JSON list holds every
// configuration with the issue's keys, exactly one default, and numbers that are physically
// possible (positive rates, RMS <= worst, speedups consistent with the rates).
TEST(Cli, BenchWritesTheIssueJsonKeysAndAPlot) {
  const std::string js = scratch("bench.json"), png = scratch("bench.png");
  const CliRun r =
      run("bench --scene " + bake::testing::examples_dir() + "/scenes/tiny_test.toml --json " + js +
          " --png " + png + " --quick --pixels 16 --seconds 0.01");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string j = slurp(js);
  ASSERT_EQ(j.front(), '[') << j;
  std::size_t n_rows = 0, n_default = 0;
  for (std::size_t at = j.find('{'); at != std::string::npos; at = j.find('{', at + 1)) {
    const std::string row = j.substr(at, j.find('}', at) - at + 1);
    ++n_rows;
    for (const char* key :
         {"\"name\"", "\"default\"", "\"samples_per_s\"", "\"worst_bt_error_K\"",
          "\"rms_bt_error_K\"", "\"worst_rel_radiance_error\"", "\"speedup_vs_direct_ct\"",
          "\"speedup_vs_direct_mbk\"", "\"memcpy_time_ratio\""})
      EXPECT_THAT(row, HasSubstr(key)) << row;
    if (row.find("\"default\": true") != std::string::npos) ++n_default;
    const double sps = json_number(row, "samples_per_s"),
                 worst = json_number(row, "worst_bt_error_K");
    const double rms = json_number(row, "rms_bt_error_K");
    const double ct = json_number(row, "speedup_vs_direct_ct"),
                 mbk = json_number(row, "speedup_vs_direct_mbk");
    EXPECT_GT(sps, 0.0) << row;
    EXPECT_GT(worst, 0.0) << row;
    EXPECT_LE(rms, worst) << row;
    EXPECT_GT(ct, 0.0) << row;
    EXPECT_GT(mbk, 0.0) << row;
    EXPECT_GT(json_number(row, "memcpy_time_ratio"), 0.0) << row;
  }
  EXPECT_GE(n_rows, 3u);
  EXPECT_EQ(n_default, 1u);
  const auto img = read_bytes(png);
  ASSERT_GT(img.size(), 8u);
  EXPECT_EQ(img[1], 'P');  // PNG signature 89 'P' 'N' 'G'
  EXPECT_EQ(img[2], 'N');
  std::remove(js.c_str());
  std::remove(png.c_str());
}

// --variants picks the configurations by name; an unknown name is refused before any bake.
TEST(Cli, BenchVariantsAreChosenByName) {
  const std::string js = scratch("bench_variants.json");
  const std::string scene = bake::testing::examples_dir() + "/scenes/tiny_test.toml";
  const CliRun bad = run("bench --scene " + scene + " --json " + js + " --variants rank-1,rank-2");
  EXPECT_EQ(bad.status, 2) << bad.out << bad.err;
  EXPECT_THAT(
      bad.err,
      HasSubstr("--variants: unknown variant 'rank-2' (rank-1, loose-x8, tight-x0.25, "
                "bt-16-per-octave, all-tables, portable-kernel, x86-64-v3-kernel, or all)"));
  EXPECT_THAT(bad.err, Not(HasSubstr("baking")));
  const CliRun both =
      run("bench --scene " + scene + " --json " + js + " --variants loose-x8 --no-variants");
  EXPECT_EQ(both.status, 2);
  EXPECT_THAT(both.err, HasSubstr("--no-variants and --variants exclude each other"));
  const CliRun r =
      run("bench --scene " + scene + " --json " + js +
          " --quick --variants bt-16-per-octave,portable-kernel,x86-64-v3-kernel --pixels 16"
          " --seconds 0.01");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const std::string j = slurp(js);
  const std::string best = rt::kernel_path_name(rt::best_kernel_path());
  EXPECT_THAT(j, HasSubstr("\"name\": \"default\""));
  EXPECT_THAT(j, HasSubstr("\"name\": \"bt-16-per-octave\""));
  EXPECT_THAT(j, Not(HasSubstr("\"name\": \"rank-1\"")));
  // The default runs the kernel this CPU picks; portable-kernel the default's table (not a
  // bake of its own) on the portable loops.
  EXPECT_THAT(j, HasSubstr("\"table_kib\""));
  EXPECT_THAT(j, HasSubstr("\"kernel_path\": \"" + best + "\"}"));
  EXPECT_THAT(j, HasSubstr("\"kernel_path\": \"portable\"}"));
  EXPECT_THAT(r.out, HasSubstr("kernel path " + best));
  EXPECT_THAT(r.err, Not(HasSubstr("baking configuration 'portable-kernel'")));
  // x86-64-v3-kernel: timed where the CPU runs it, else left out with a note.
  if (rt::kernel_path_available(rt::KernelPath::kX86V3)) {
    EXPECT_THAT(j, HasSubstr("\"name\": \"x86-64-v3-kernel\""));
    EXPECT_THAT(j, HasSubstr("\"kernel_path\": \"x86-64-v3\"}"));
  } else {
    EXPECT_THAT(j, Not(HasSubstr("x86-64-v3-kernel")));
    EXPECT_THAT(
        r.err,
        HasSubstr(
            "bench: skipping 'x86-64-v3-kernel': this CPU does not run the x86-64-v3 kernel"));
  }
  std::remove(js.c_str());
}

TEST(Cli, HelpOfEveryTableSubcommandExplainsUnits) {
  for (const char* sub : {"bake", "lut-info", "lut-check", "bench"}) {
    const CliRun r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_THAT(r.out, HasSubstr("usage: brdf " + std::string(sub))) << sub;
  }
  EXPECT_THAT(run("lut-check --help").out, HasSubstr("kelvin"));
  EXPECT_THAT(run("lut-info --help").out, HasSubstr("W m^-2 sr^-1 um^-1"));
  const CliRun bench = run("bench --help");
  for (const char* word :
       {"pixel-band samples per second", "kelvin", "memcpy", "speedup_vs_direct_mbk"})
    EXPECT_THAT(bench.out, HasSubstr(word));
  EXPECT_EQ(run("bake --scene").status, 2);
  EXPECT_EQ(run("lut-info").status, 2);
  EXPECT_EQ(run("bench --scene x.toml").status, 2);  // --json is required
}

}  // namespace
}  // namespace brdf
