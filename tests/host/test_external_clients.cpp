// The products open in other tools: GDAL's own gdalinfo (gdal-bin) and Spectral Python
// (python3-spectral, Debian's /usr/bin/python3), with the right dimensions, interleave, data
// type, wavelengths and values. Tolerance: values exact (float32 read back as float32).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "tests/host/host_test_util.h"

namespace brdf::host {
namespace {

using testing::run;
using testing::temp_dir;

// A 6 x 4 x 3 float32 product, value(l, x, b) = 100 l + 10 x + b + 0.5.
std::string write_product(const std::string& dir, Interleave il,
                          RasterFormat fmt = RasterFormat::kEnvi) {
  RasterSpec s;
  s.format = fmt;
  s.interleave = il;
  s.path = dir + "/p_" + interleave_name(il) + (fmt == RasterFormat::kEnvi ? ".img" : ".tif");
  s.samples = 6;
  s.lines = 4;
  s.bands = 3;
  s.wavelength_um = {8.25, 9.5, 11.75};
  s.fwhm_um = {0.1, 0.1, 0.2};
  s.band_names = {"temperature 8.25 um", "temperature 9.5 um", "temperature 11.75 um"};
  s.units = "K";
  s.description = "test product";
  std::vector<float> v;
  for (int l = 0; l < 4; ++l)
    for (int x = 0; x < 6; ++x)
      for (int b = 0; b < 3; ++b) v.push_back(static_cast<float>(100 * l + 10 * x + b) + 0.5f);
  RasterWriter w(s);
  w.write_lines(0, 4, std::span<const float>(v));
  w.close();
  return s.path;
}

bool have(const std::string& what) {
  int st = 0;
  run(what + " >/dev/null 2>&1", &st);
  return st == 0;
}

TEST(ExternalClients, GdalinfoReadsEnviProducts) {
  if (!have("gdalinfo --version")) GTEST_SKIP() << "gdalinfo (gdal-bin) not installed";
  const std::string d = temp_dir();
  for (Interleave il : {Interleave::kBil, Interleave::kBip, Interleave::kBsq}) {
    const std::string p = write_product(d, il);
    const char* expect_il = il == Interleave::kBil   ? "LINE"
                            : il == Interleave::kBip ? "PIXEL"
                                                     : "BAND";
    const std::string script =
        "import json, subprocess, sys\n"
        "j = json.loads(subprocess.check_output(['gdalinfo', '-json', '-mm', sys.argv[1]]))\n"
        "assert j['driverShortName'] == 'ENVI', j['driverShortName']\n"
        "assert j['size'] == [6, 4], j['size']\n"
        "assert len(j['bands']) == 3\n"
        "assert j['metadata']['IMAGE_STRUCTURE']['INTERLEAVE'] == sys.argv[2], j['metadata']\n"
        "for k, b in enumerate(j['bands']):\n"
        "  assert b['type'] == 'Float32', b['type']\n"
        "  md = b['metadata']['']\n"
        "  assert abs(float(md['wavelength']) - [8.25, 9.5, 11.75][k]) < 1e-9, md\n"
        "  assert b['description'].startswith('temperature'), b['description']\n"
        "  assert b['computedMin'] == 0.5 + k and b['computedMax'] == 350.5 + k, b\n"
        "print('OK')\n";
    testing::write_file(d + "/check.py", script);
    int st = 0;
    const std::string out =
        run("/usr/bin/python3 " + d + "/check.py " + p + " " + expect_il + " 2>&1", &st);
    EXPECT_EQ(out, "OK\n") << interleave_name(il);
    EXPECT_EQ(st, 0);
  }
}

TEST(ExternalClients, GdalinfoReadsGeoTiffProducts) {
  if (!have("gdalinfo --version")) GTEST_SKIP() << "gdalinfo (gdal-bin) not installed";
  const std::string d = temp_dir();
  const std::string p = write_product(d, Interleave::kBip, RasterFormat::kGeoTiff);
  int st = 0;
  const std::string out = run("gdalinfo -mm " + p + " 2>&1", &st);
  EXPECT_EQ(st, 0) << out;
  EXPECT_NE(out.find("Driver: GTiff/GeoTIFF"), std::string::npos) << out;
  EXPECT_NE(out.find("Size is 6, 4"), std::string::npos) << out;
  // The strip height is GDAL's choice (6x1 or 6x4 by version); band count and type are ours.
  EXPECT_NE(out.find("Band 3 Block=6x"), std::string::npos) << out;
  EXPECT_NE(out.find("Type=Float32"), std::string::npos) << out;
  EXPECT_NE(out.find("wavelength=11.750000"), std::string::npos) << out;
  EXPECT_NE(out.find("Computed Min/Max=2.500,352.500"), std::string::npos) << out;
}

TEST(ExternalClients, SpectralPythonReadsEnviProducts) {
  if (!have("/usr/bin/python3 -c 'import spectral'"))
    GTEST_SKIP() << "Spectral Python (python3-spectral) not installed";
  const std::string d = temp_dir();
  for (Interleave il : {Interleave::kBil, Interleave::kBip, Interleave::kBsq}) {
    const std::string p = write_product(d, il);
    const std::string hdr = std::filesystem::path(p).replace_extension(".hdr").string();
    const std::string script =
        "import sys, numpy, spectral\n"
        "img = spectral.envi.open(sys.argv[1], sys.argv[2])\n"
        "assert img.shape == (4, 6, 3), img.shape\n"
        "assert img.interleave == {'bil': 1, 'bip': 2, 'bsq': 0}[sys.argv[3]], img.interleave\n"
        "assert img.dtype == numpy.float32 or numpy.dtype(img.dtype) == numpy.dtype('<f4'), "
        "img.dtype\n"
        "assert list(img.bands.centers) == [8.25, 9.5, 11.75], img.bands.centers\n"
        "assert list(img.bands.bandwidths) == [0.1, 0.1, 0.2], img.bands.bandwidths\n"
        "a = img.load()\n"
        "assert a[3, 5, 2] == 352.5 and a[1, 2, 0] == 120.5, (a[3, 5, 2], a[1, 2, 0])\n"
        "print('OK')\n";
    testing::write_file(d + "/check.py", script);
    int st = 0;
    const std::string out = run("/usr/bin/python3 " + d + "/check.py " + hdr + " " + p + " " +
                                    interleave_name(il) + " 2>&1",
                                &st);
    EXPECT_EQ(out, "OK\n") << interleave_name(il);
    EXPECT_EQ(st, 0);
  }
}

}  // namespace
}  // namespace brdf::host
