// The MERL reader against the MERL format's published layout (Matusik et al. 2003, the
// database's BRDFRead.cpp), with a full-size file written here byte by byte, not by the
// project's writer:
//   header  three little-endian int32: 90, 90, 180 (theta_h, theta_d, phi_d bins);
//   body    90 * 90 * 180 float64 per channel, the red block, then green, then blue; within a
//           block the index is phi_d + 180 * (theta_d + 90 * theta_h);
//   scale   stored value times 1/1500 (red), 1.15/1500 (green), 1.66/1500 (blue) is 1/sr;
//   bins    theta_h index = floor(sqrt(theta_h / (pi/2)) * 90), theta_d index =
//           floor(theta_d / (pi/2) * 90), phi_d index = floor(phi_d / pi * 180) with phi_d
//           folded into [0, pi) (phi_d and phi_d + pi are the same sample); negative = not
//           measured.
// Every stored value encodes its own position (channel, theta_h, theta_d, phi_d bin), so a
// lookup names the bin and channel it read. Directions are built here from Rusinkiewicz angles
// in the half-vector frame t = (cos th cos ph, cos th sin ph, -sin th), b = (-sin ph, cos ph, 0),
// h. Tolerance: exact (the stored values are integers, the scale one multiplication).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "lut/fit/merl.h"
#include "lut/physics/errors.h"

namespace brdf::fit {
namespace {

constexpr int kTh = 90, kTd = 90, kPd = 180;
constexpr std::size_t kBlock = std::size_t{kTh} * kTd * kPd;
constexpr double kPiHere = 3.14159265358979323846;
constexpr double kDeg = kPiHere / 180.0;
// The published scale factors, written out here (not the header's constants).
constexpr double kScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

// The value stored at (channel, theta_h bin, theta_d bin, phi_d bin): unique, exact in double.
double code(int c, int ih, int id, int ip) { return c * 1e7 + ih * 1e5 + id * 1e3 + ip; }

void put_i32(std::FILE* f, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  const unsigned char b[4] = {static_cast<unsigned char>(u), static_cast<unsigned char>(u >> 8),
                              static_cast<unsigned char>(u >> 16),
                              static_cast<unsigned char>(u >> 24)};
  std::fwrite(b, 1, 4, f);
}

void put_f64(std::vector<unsigned char>& out, double v) {
  std::uint64_t u;
  static_assert(sizeof u == sizeof v);
  std::memcpy(&u, &v, sizeof u);
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<unsigned char>(u >> (8 * k)));
}

// The file of the layout above; `not_measured` bins (channel, ih, id, ip) hold -1. `drop` values
// are left off the end (a truncated file).
struct Bin {
  int c, ih, id, ip;
};
std::string write_merl_file(const std::string& path, const std::vector<Bin>& not_measured,
                            std::size_t drop = 0) {
  std::vector<unsigned char> body;
  body.reserve(3 * kBlock * 8);
  for (int c = 0; c < 3; ++c)
    for (int ih = 0; ih < kTh; ++ih)
      for (int id = 0; id < kTd; ++id)
        for (int ip = 0; ip < kPd; ++ip) {
          double v = code(c, ih, id, ip);
          for (const Bin& b : not_measured)
            if (b.c == c && b.ih == ih && b.id == id && b.ip == ip) v = -1.0;
          put_f64(body, v);
        }
  body.resize(body.size() - 8 * drop);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return path;
  put_i32(f, kTh);
  put_i32(f, kTd);
  put_i32(f, kPd);
  std::fwrite(body.data(), 1, body.size(), f);
  std::fclose(f);
  return path;
}

struct Dirs {
  phys::Vec3 wi, ws;
};

// w_i at (theta_d, phi_d) about the half vector h = (theta_h, phi_h); w_s its mirror about h.
Dirs from_half_difference(double th, double ph, double td, double pd) {
  const phys::Vec3 h{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
  const phys::Vec3 t{std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), -std::sin(th)};
  const phys::Vec3 b{-std::sin(ph), std::cos(ph), 0.0};
  const double ct = std::cos(td), st = std::sin(td);
  const phys::Vec3 wi{ct * h.x + st * (std::cos(pd) * t.x + std::sin(pd) * b.x),
                      ct * h.y + st * (std::cos(pd) * t.y + std::sin(pd) * b.y),
                      ct * h.z + st * (std::cos(pd) * t.z + std::sin(pd) * b.z)};
  const double c2 = 2.0 * (wi.x * h.x + wi.y * h.y + wi.z * h.z);
  return {wi, {c2 * h.x - wi.x, c2 * h.y - wi.y, c2 * h.z - wi.z}};
}

// The published bin formulas.
int theta_h_bin(double th) { return static_cast<int>(std::sqrt(th / (kPiHere / 2)) * kTh); }
int theta_d_bin(double td) { return static_cast<int>(td / (kPiHere / 2) * kTd); }
int phi_d_bin(double pd) {
  if (pd < 0) pd += kPiHere;
  if (pd >= kPiHere) pd -= kPiHere;
  return static_cast<int>(pd / kPiHere * kPd);
}

class MerlLayout : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // This process's own file (ctest runs the tests in parallel processes).
    path_ = new std::string((std::filesystem::temp_directory_path() /
                             ("brdf_merl_layout_" + std::to_string(::getpid()) + ".binary"))
                                .string());
    write_merl_file(*path_, {{1, 42, 30, 100}});
    brdf_ = new MerlBrdf(read_merl_binary(*path_));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete brdf_;
    delete path_;
  }
  static std::string* path_;
  static MerlBrdf* brdf_;
};
std::string* MerlLayout::path_ = nullptr;
MerlBrdf* MerlLayout::brdf_ = nullptr;

TEST_F(MerlLayout, HeaderDimensionsAndChannelBlocks) {
  EXPECT_EQ(brdf_->dims[0], 90);
  EXPECT_EQ(brdf_->dims[1], 90);
  EXPECT_EQ(brdf_->dims[2], 180);
  ASSERT_EQ(brdf_->stored.size(), 3u * 1'458'000u);
  // The first value of each block, and the last of the file, in file order.
  EXPECT_EQ(brdf_->stored[0], code(0, 0, 0, 0));
  EXPECT_EQ(brdf_->stored[kBlock], code(1, 0, 0, 0));
  EXPECT_EQ(brdf_->stored[2 * kBlock], code(2, 0, 0, 0));
  EXPECT_EQ(brdf_->stored[3 * kBlock - 1], code(2, 89, 89, 179));
}

// theta_h = 20 deg, theta_d = 30.7 deg, phi_d = 100.2 deg (phi_h = 37 deg: isotropy):
// sqrt(20/90) * 90 = 42.43, 30.7, 100.2 -> bins 42, 30, 100; green is "not measured" there.
TEST_F(MerlLayout, AKnownDirectionReadsItsBinTimesTheChannelScale) {
  const double th = 20 * kDeg, td = 30.7 * kDeg, pd = 100.2 * kDeg;
  ASSERT_EQ(theta_h_bin(th), 42);
  ASSERT_EQ(theta_d_bin(td), 30);
  ASSERT_EQ(phi_d_bin(pd), 100);
  const Dirs d = from_half_difference(th, 37 * kDeg, td, pd);
  ASSERT_GT(d.ws.z, 0.0);
  EXPECT_EQ(merl_lookup(*brdf_, 0, d.wi, d.ws), code(0, 42, 30, 100) * kScale[0]);
  EXPECT_TRUE(std::isnan(merl_lookup(*brdf_, 1, d.wi, d.ws)));
  EXPECT_EQ(merl_lookup(*brdf_, 2, d.wi, d.ws), code(2, 42, 30, 100) * kScale[2]);
  // Reciprocity: exchanging w_i and w_s is phi_d + pi, the same sample after folding.
  EXPECT_EQ(merl_lookup(*brdf_, 0, d.ws, d.wi), code(0, 42, 30, 100) * kScale[0]);
}

// In-plane specular at 45.3 deg: theta_h = 0 (bin 0), theta_d = theta_i (bin 45), phi_d = 0.
TEST_F(MerlLayout, InPlaneSpecularIsTheFirstThetaHBin) {
  const double ti = 45.3 * kDeg;
  const phys::Vec3 wi{std::sin(ti), 0.0, std::cos(ti)}, ws{-std::sin(ti), 0.0, std::cos(ti)};
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(merl_lookup(*brdf_, c, wi, ws), code(c, 0, 45, 0) * kScale[c]) << c;
}

// A sweep of bin centres over the whole grid (every 7th theta_h, 11th theta_d, 13th phi_d bin,
// with w_s above the horizon): each reads its own bin in every channel, scaled.
TEST_F(MerlLayout, BinCentresOverTheGridReadTheirOwnValues) {
  int checked = 0;
  for (int ih = 0; ih < kTh; ih += 7)
    for (int id = 0; id < kTd; id += 11)
      for (int ip = 0; ip < kPd; ip += 13) {
        const double u = (ih + 0.5) / kTh;
        const double th = u * u * kPiHere / 2, td = (id + 0.5) / kTd * kPiHere / 2,
                     pd = (ip + 0.5) / kPd * kPiHere;
        const Dirs d = from_half_difference(th, 0.3, td, pd);
        if (!(d.ws.z > 1e-3 && d.wi.z > 1e-3)) continue;
        ASSERT_EQ(theta_h_bin(th), ih);
        ASSERT_EQ(theta_d_bin(td), id);
        ASSERT_EQ(phi_d_bin(pd), ip);
        for (int c = 0; c < 3; ++c) {
          if (c == 1 && ih == 42 && id == 30 && ip == 100) continue;
          EXPECT_EQ(merl_lookup(*brdf_, c, d.wi, d.ws), code(c, ih, id, ip) * kScale[c])
              << c << " " << ih << " " << id << " " << ip;
        }
        ++checked;
      }
  EXPECT_GT(checked, 500);
}

// A file one double short of the layout is refused, naming the file.
TEST(MerlLayoutErrors, ATruncatedFileIsRefused) {
  const std::string p = (std::filesystem::temp_directory_path() /
                         ("brdf_merl_layout_short_" + std::to_string(::getpid()) + ".binary"))
                            .string();
  write_merl_file(p, {}, 1);
  try {
    read_merl_binary(p);
    ADD_FAILURE() << "no error";
  } catch (const phys::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::filesystem::remove(p);
}

}  // namespace
}  // namespace brdf::fit
