// ENVI header reading and writing (host/envi_header.h). Reference: the ENVI header format as
// documented by L3Harris ("ENVI Header Files") and read by GDAL's ENVI driver.
#include <gtest/gtest.h>

#include <string>

#include "host/envi_header.h"
#include "lut/physics/errors.h"

namespace brdf::host {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_envi_header(text, "x.hdr");
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(EnviHeader, ReadsBracedListsOverLinesAndConvertsNanometres) {
  const EnviHeader h = parse_envi_header(
      "ENVI\n"
      "description = {a cube\n  over two lines}\n"
      "samples = 4\nlines = 3\nbands = 3\nheader offset = 0\n"
      "data type = 12\ninterleave = BIL\nbyte order = 1\n"
      "wavelength units = Nanometers\n"
      "wavelength = {8000.5,\n 9000, 10000}\n"
      "fwhm = {50, 50, 60}\n"
      "data gain values = {0.001, 0.002, 0.003}\n"
      "; a comment\n"
      "line time utc = {1.5, 2.5, 3.5}\n",
      "x.hdr");
  EXPECT_EQ(h.samples, 4u);
  EXPECT_EQ(h.lines, 3u);
  EXPECT_EQ(h.bands, 3u);
  EXPECT_EQ(h.data_type, EnviDataType::kU16);
  EXPECT_EQ(h.interleave, Interleave::kBil);
  EXPECT_EQ(h.byte_order, 1);
  ASSERT_EQ(h.wavelength_um.size(), 3u);
  EXPECT_DOUBLE_EQ(h.wavelength_um[0], 8.0005);  // nm -> um, exact to 1 ulp
  EXPECT_DOUBLE_EQ(h.fwhm_um[2], 0.06);
  EXPECT_DOUBLE_EQ(h.data_gain[1], 0.002);
  EXPECT_EQ(h.description, "a cube\nover two lines");
  ASSERT_TRUE(h.field("line time utc"));
  EXPECT_EQ(parse_number_list(*h.field("line time utc"), "t").size(), 3u);
  EXPECT_EQ(h.line_of("interleave"), 9);
}

TEST(EnviHeader, RoundTripsThroughItsOwnWriterExactly) {
  EnviHeader h;
  h.samples = 7;
  h.lines = 2;
  h.bands = 2;
  h.data_type = EnviDataType::kF32;
  h.interleave = Interleave::kBsq;
  h.wavelength_um = {7.6, 12.300000000000001};
  h.fwhm_um = {0.1, 0.1};
  h.band_names = {"a", "b"};
  h.extra = {{"product units", "{K}"}};
  const EnviHeader r = parse_envi_header(format_envi_header(h), "rt.hdr");
  EXPECT_EQ(r.samples, 7u);
  EXPECT_EQ(r.interleave, Interleave::kBsq);
  EXPECT_EQ(r.wavelength_um, h.wavelength_um);  // shortest round-trip text: bit exact
  EXPECT_EQ(r.band_names, h.band_names);
  EXPECT_EQ(*r.field("product units"), "{K}");
}

TEST(EnviHeader, BadHeadersNameTheFileLineAndProblem) {
  EXPECT_EQ(error_of("ENV\nsamples = 1\n"),
            "x.hdr:1: not an ENVI header (the first line must be 'ENVI')");
  EXPECT_EQ(error_of("ENVI\nsamples = 2\nlines = 2\nbands = 1\ndata type = 4\ninterleave = bsx\n"),
            "x.hdr:6: interleave 'bsx' is not supported (bsq, bil or bip)");
  EXPECT_EQ(error_of("ENVI\nsamples = 2\nlines = 2\nbands = 1\ndata type = 6\ninterleave = bil\n"),
            "x.hdr:5: data type 6 (complex64) is not supported (1, 2, 3, 4, 5, 12, 13 are)");
  EXPECT_EQ(error_of("ENVI\nsamples = 2\nlines = 2\nbands = 2\ndata type = 4\ninterleave = bil\n"
                     "wavelength = {8, 9, 10}\n"),
            "x.hdr:7: 'wavelength' has 3 values, the header says bands = 2");
  EXPECT_EQ(error_of("ENVI\nsamples = 2\nlines = 2\ndata type = 4\ninterleave = bil\n"),
            "x.hdr: missing required field 'bands'");
  EXPECT_EQ(error_of("ENVI\nsamples = -3\n"),
            "x.hdr:2: 'samples' = '-3' is not a non-negative integer");
  EXPECT_EQ(error_of("ENVI\nwavelength = {8, 9\n"),
            "x.hdr:2: the '{' of 'wavelength' is never closed");
}

}  // namespace
}  // namespace brdf::host
