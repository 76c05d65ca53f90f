// The site pack (lut/site/site_pack.h): round trip of every per-cell field through its stated
// quantization, tiles read on demand through a bounded cache, damage refused with one line,
// the file kind (a table reader refuses a site pack and the site reader a table), signatures,
// and material names resolved against a table's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "lut/format/signature.h"
#include "lut/runtime/correction_table.h"
#include "lut/site/site_pack.h"
#include "lut/site/site_signature.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

SiteGrid small_grid() {
  SiteGrid g;
  g.lat0_deg = 47.3;
  g.lon0_deg = 8.5;
  g.x0_m = -20;
  g.y0_m = -12;
  g.cell_m = 2;
  g.nx = 21;  // 3 x 2 tiles of 8: the last column and row of tiles are partial
  g.ny = 13;
  g.tile_cells = 8;
  g.sectors = 16;
  return g;
}

// A content with every field varying per cell (normals of 0..40 deg tilt in every azimuth).
SiteContent varied_content() {
  SiteContent c = test::analytic_site(
      small_grid(), [](double x, double y) { return 400 + 0.1 * x - 0.05 * y + 0.001 * x * y; });
  const SiteGrid& g = c.grid;
  for (std::size_t k = 0; k < g.cells(); ++k) {
    const double tilt = 0.7 * static_cast<double>(k % 7) / 6.0, az = 0.37 * static_cast<double>(k);
    c.normal_enu[3 * k] = static_cast<float>(std::sin(tilt) * std::sin(az));
    c.normal_enu[3 * k + 1] = static_cast<float>(std::sin(tilt) * std::cos(az));
    c.normal_enu[3 * k + 2] = static_cast<float>(std::cos(tilt));
    c.sky_view[k] = static_cast<float>(0.5 + 0.5 * std::cos(tilt));
    for (std::uint32_t s = 0; s < g.sectors; ++s)
      c.horizon_deg[k * g.sectors + s] = static_cast<float>((k * 7 + s * 3) % 40) - 5.0f;
    if (k % 11 == 0) c.material[k] = kMaterialNone;
  }
  c.height_m[5] = std::numeric_limits<float>::quiet_NaN();  // a hole
  return c;
}

std::string write_pack(const SiteContent& c, const std::string& name) {
  const std::string path = test::temp_path(name);
  site_file_writer(c).write(path);
  return path;
}

TEST(SitePack, EveryCellRoundTripsWithinItsStatedQuantization) {
  const SiteContent c = varied_content();
  const std::string path = write_pack(c, "roundtrip.site");
  const auto r = SiteReader::open(path, 2, true);
  const SiteGrid& g = r->grid();
  EXPECT_EQ(g.nx, 21u);
  EXPECT_EQ(g.tiles_x(), 3u);
  EXPECT_EQ(g.tiles_y(), 2u);
  EXPECT_EQ(r->material_names(), c.material_names);
  for (std::uint32_t j = 0; j < g.ny; ++j)
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const std::size_t k = std::size_t{j} * g.nx + i;
      const CellAttributes a = r->cell(i, j);
      if (std::isnan(c.height_m[k]))
        EXPECT_TRUE(std::isnan(a.height_m));
      else
        EXPECT_EQ(a.height_m, static_cast<double>(c.height_m[k]));  // f32 exactly
      for (int d = 0; d < 3; ++d)  // Q1.15: 1/32767 per component, up from the unit norm
        EXPECT_NEAR(a.normal_enu[d], c.normal_enu[3 * k + d], 1.0 / 32767 + 1e-6) << i << "," << j;
      EXPECT_NEAR(a.sky_view, c.sky_view[k], 0.5 / 65535 + 1e-7);
      EXPECT_EQ(a.material, c.material[k]);
      for (std::uint32_t s = 0; s < g.sectors; ++s) {
        const double want =
            std::clamp(static_cast<double>(c.horizon_deg[k * g.sectors + s]), 0.0, 90.0);
        EXPECT_NEAR(decode_horizon(a.horizon[s]), want, 0.5 * kHorizonStep_deg + 1e-9);
      }
    }
  // Tile bounds: min and max of the corners of each tile's patches (independent scan).
  for (std::uint32_t tj = 0; tj < g.tiles_y(); ++tj)
    for (std::uint32_t ti = 0; ti < g.tiles_x(); ++ti) {
      float lo = INFINITY, hi = -INFINITY;
      for (std::uint32_t j = tj * 8; j <= std::min(tj * 8 + 8, g.ny - 1); ++j)
        for (std::uint32_t i = ti * 8; i <= std::min(ti * 8 + 8, g.nx - 1); ++i) {
          const float h = c.height_m[j * g.nx + i];
          if (!std::isnan(h)) lo = std::min(lo, h), hi = std::max(hi, h);
        }
      EXPECT_EQ(r->tile_min_m(ti, tj), lo);
      EXPECT_EQ(r->tile_max_m(ti, tj), hi);
    }
  std::remove(path.c_str());
}

TEST(SitePack, TilesAreReadOnDemandThroughABoundedCache) {
  const std::string path = write_pack(varied_content(), "cache.site");
  const auto r = SiteReader::open(path, 2);
  EXPECT_EQ(r->tile_reads(), 0u);  // opening reads no tile
  (void)r->tile(0, 0);
  (void)r->tile(0, 0);
  EXPECT_EQ(r->tile_reads(), 1u);
  EXPECT_EQ(r->cache_hits(), 1u);
  (void)r->tile(1, 0);
  (void)r->tile(2, 0);  // evicts (0, 0), the least recently used
  (void)r->tile(0, 0);
  EXPECT_EQ(r->tile_reads(), 4u);
  std::remove(path.c_str());
}

void flip_byte(const std::string& path, std::uint64_t at) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  char b = 0;
  f.read(&b, 1);
  b = static_cast<char>(b ^ 0x10);
  f.seekp(static_cast<std::streamoff>(at));
  f.write(&b, 1);
}

TEST(SitePack, ADamagedTileIsRefusedAtOpenWhenVerifiedAndAtItsReadOtherwise) {
  const SiteContent c = varied_content();
  const std::string path = write_pack(c, "damaged.site");
  const lut::LutFile f = lut::LutFile::read(path);
  flip_byte(path, f.info("T.4").offset + 100);
  try {
    (void)SiteReader::open(path, 4, true);
    FAIL() << "a damaged tile was accepted";
  } catch (const lut::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("section 'T.4' checksum mismatch"), std::string::npos)
        << e.what();
  }
  const auto r = SiteReader::open(path, 4, false);
  EXPECT_NO_THROW((void)r->tile(0, 0));
  EXPECT_THROW((void)r->tile(1, 1), lut::FormatError);  // tile 4 = (1, 1)
  std::remove(path.c_str());
}

TEST(SitePack, HeaderDamageAndTruncationAreRefused) {
  const std::string path = write_pack(varied_content(), "trunc.site");
  flip_byte(path, 70);  // the directory
  EXPECT_THROW((void)SiteReader::open(path), lut::FormatError);
  write_pack(varied_content(), "trunc.site");
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 64);
  try {
    (void)SiteReader::open(path);
    FAIL();
  } catch (const lut::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(SitePack, ATableReaderRefusesASitePackAndTheSiteReaderATable) {
  const std::string path = write_pack(varied_content(), "kind.site");
  EXPECT_THROW((void)rt::load_table_file(path), lut::FormatError);
  const std::string table =
      std::string(BRDF_SOURCE_DIR) + "/tests/fuzz/corpus/lut_file/ok-three-materials.lut";
  try {
    (void)SiteReader::open(table);
    FAIL();
  } catch (const lut::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not a site pack"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(SitePack, ASignedPackNamesItsKey) {
  lut::FileWriter w = site_file_writer(varied_content());
  const auto key = lut::SecretKey::generate();
  lut::sign(w, key);
  const std::string path = test::temp_path("signed.site");
  w.write(path);
  const auto r = SiteReader::open(path);
  EXPECT_TRUE(r->signed_pack());
  EXPECT_EQ(r->signature_key_id(), key.public_key().id_hex());
  // The container's own verification accepts it (the pack is small enough to load whole).
  EXPECT_NO_THROW(lut::verify_signature(lut::LutFile::read(path), key.public_key()));
  std::remove(path.c_str());
}

TEST(SitePack, TheStreamedSignatureCheckAgreesWithTheContainers) {
  lut::FileWriter w = site_file_writer(varied_content());
  const auto key = lut::SecretKey::generate();
  const auto other = lut::SecretKey::generate();
  lut::sign(w, key);
  const std::string path = test::temp_path("streamed.site");
  w.write(path);
  EXPECT_NO_THROW(verify_site_signature(*SiteReader::open(path), key.public_key()));
  EXPECT_THROW(verify_site_signature(*SiteReader::open(path), other.public_key()),
               lut::SignatureError);
  // A tile altered after signing, its CRC made consistent again: the container accepts the
  // file, the signature does not (either check).
  {
    lut::LutFile f = lut::LutFile::read(path);
    lut::FileWriter again;
    for (const auto& s : f.sections()) {
      const auto b = f.bytes(s.tag);
      std::vector<std::uint8_t> bytes(b.begin(), b.end());
      if (s.tag == "T.2") bytes[10] ^= 1;
      again.add(s.tag, s.type, std::move(bytes));
    }
    again.write(path);
  }
  EXPECT_THROW(lut::verify_signature(lut::LutFile::read(path), key.public_key()),
               lut::SignatureError);
  try {
    verify_site_signature(*SiteReader::open(path, 4, true), key.public_key());
    FAIL();
  } catch (const lut::SignatureError& e) {
    EXPECT_NE(std::string(e.what()).find("altered after signing"), std::string::npos) << e.what();
  }
  // Unsigned.
  site_file_writer(varied_content()).write(path);
  EXPECT_THROW(verify_site_signature(*SiteReader::open(path), key.public_key()),
               lut::SignatureError);
  std::remove(path.c_str());
}

TEST(SitePack, MaterialNamesResolveAgainstATableOrAreRefusedWithTheMissingOnes) {
  const auto map =
      resolve_materials({"nickel", "paint"}, {"aluminium", "paint", "nickel"}, "a.site", "t.lut");
  EXPECT_EQ(map, (std::vector<std::uint8_t>{2, 1}));
  try {
    (void)resolve_materials({"paint", "granite", "asphalt"}, {"paint"}, "a.site", "t.lut");
    FAIL();
  } catch (const lut::FormatError& e) {
    EXPECT_STREQ(e.what(), "a.site: material(s) not in the table t.lut: granite, asphalt");
  }
}

TEST(SitePack, InconsistentContentIsRefusedByTheWriter) {
  SiteContent c = varied_content();
  c.material_names.push_back("none");
  EXPECT_THROW((void)site_file_writer(c), lut::FormatError);
  c = varied_content();
  c.material[3] = 7;  // no name
  EXPECT_THROW((void)site_file_writer(c), lut::FormatError);
  c = varied_content();
  c.grid.nx = 1;
  EXPECT_THROW((void)site_file_writer(c), lut::FormatError);
}

}  // namespace
}  // namespace brdf::site
