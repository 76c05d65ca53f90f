#pragma once
// Hyperspectral cube input and product output.
//
// Input (CubeReader): a recorded ENVI cube read through GDAL's ENVI driver (BIL, BIP or BSQ,
// either byte order; 16-bit counts or float radiance), with wavelength and fwhm from the header.
// Before GDAL sees the file, the header is parsed here (host/envi_header.h) and the data size is
// checked against it, so a short or long file is refused with the exact byte counts and the
// line at which the data ends instead of being read as a shifted image.
//
// Radiance: float samples are radiance as stored (W m^-2 sr^-1 um^-1). Integer samples are
// counts, converted with the header's "data gain values" / "data offset values":
//   L_b = float(gain_b * count + offset_b)   (in double, rounded once to float32),
// and refused when those fields are absent (counts are not radiance). A count equal to the
// saturation code (default 65535 for uint16, 32767 for int16) becomes +FLT_MAX, which the
// kernel reports as saturated (kFlagSaturated), never as a value.
//
// Lines are delivered band-interleaved-by-pixel (the kernel's order): value (l, x, b) of a block
// at out[(l * samples + x) * bands + b].
//
// Output (RasterWriter): ENVI (BIL, BIP or BSQ, little-endian, full header) written line by
// line in bounded memory, or GeoTIFF through GDAL's GTiff driver with band descriptions and
// wavelengths as band metadata.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/envi_header.h"

namespace brdf::host {

class CubeReader {
 public:
  struct Options {
    // Counts at or above this are saturated (0 = the type's maximum).
    std::int64_t saturation_count = 0;
    // Counts are converted by the caller (a calibration file): no header gain/offset needed.
    bool external_calibration = false;
  };
  // `path`: the data file or its .hdr. Throws InputError naming the file for every
  // problem (header, size, GDAL refusal).
  explicit CubeReader(const std::string& path);
  CubeReader(const std::string& path, const Options& options);
  ~CubeReader();
  CubeReader(const CubeReader&) = delete;
  CubeReader& operator=(const CubeReader&) = delete;

  const EnviHeader& header() const { return header_; }
  const std::string& data_path() const { return data_path_; }
  std::size_t samples() const { return header_.samples; }
  std::size_t lines() const { return header_.lines; }
  std::size_t bands() const { return header_.bands; }
  bool is_counts() const;

  // Lines [first, first + count) as float radiance, BIP (see above). out.size() must be
  // count * samples * bands. Returns the number of saturated samples in the block.
  std::size_t read_lines(std::size_t first, std::size_t count, std::span<float> out);
  // Raw 16-bit counts of lines [first, first + count) in the sensor's frame order (BIL within
  // each line: [(l * bands + b) * samples + x]), for the firmware's calibration. Counts cubes
  // only (int16 values are taken as their uint16 bit pattern).
  void read_counts_bil(std::size_t first, std::size_t count, std::span<std::uint16_t> out);

 private:
  EnviHeader header_;
  std::string data_path_;
  Options options_;
  void* dataset_ = nullptr;  // GDALDatasetH
  std::vector<double> raw_;  // one block of samples as read (counts)
};

// A recorded `flags` product (one band: the board's PREFIX_flags.bil, `brdf replay`'s): uint32
// (ENVI data type 13, since the flag word grew beyond 16 bits, docs/per-pixel-inputs.md) or
// uint16 (data type 12, older recordings: bits 0-15, the upper half read as 0), either byte
// order, any interleave (one band), returned widened to uint32, line after line
// (out[line * samples + x]). Throws InputError naming the file for another type, more than one
// band, or a data size that is not the header's.
std::vector<std::uint32_t> read_flags_product(const std::string& path);

enum class RasterFormat { kEnvi, kGeoTiff };

struct RasterSpec {
  std::string path;  // data file (".bil"/".bip"/".bsq" for ENVI; ".tif" for GeoTIFF)
  RasterFormat format = RasterFormat::kEnvi;
  Interleave interleave = Interleave::kBil;
  std::size_t samples = 0, lines = 0, bands = 0;
  EnviDataType type = EnviDataType::kF32;  // kF32, kU8, kU16 (and kI16, kU32) supported
  std::string description, units;
  std::vector<double> wavelength_um, fwhm_um;  // spectral products: one per band
  std::vector<std::string> band_names;
  std::vector<std::pair<std::string, std::string>> extra;  // extra ENVI header fields
};

class RasterWriter {
 public:
  // Creates the file (and, for ENVI, its header). Throws InputError naming the path.
  explicit RasterWriter(RasterSpec spec);
  ~RasterWriter();
  RasterWriter(const RasterWriter&) = delete;
  RasterWriter& operator=(const RasterWriter&) = delete;

  const RasterSpec& spec() const { return spec_; }
  // Lines [first, first + count) in BIP order, of the spec's type (float for kF32, uint8_t for
  // kU8, uint16_t for kU16 ...): bip.size() == count * samples * bands * type size.
  void write_lines(std::size_t first, std::size_t count, std::span<const std::uint8_t> bip);
  template <class T>
  void write_lines(std::size_t first, std::size_t count, std::span<const T> bip) {
    write_lines(first, count,
                std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bip.data()),
                                              bip.size() * sizeof(T)));
  }
  // Flushes and writes the final header. Idempotent; the destructor calls it (and swallows
  // errors there: call it explicitly to see them).
  void close();
  // The header path (ENVI) or the data path (GeoTIFF).
  std::string header_path() const;

 private:
  RasterSpec spec_;
  int fd_ = -1;
  void* dataset_ = nullptr;  // GDALDatasetH for GeoTIFF
  bool closed_ = false;
  std::vector<std::uint8_t> scratch_;
};

// Registers GDAL's drivers once (thread-safe).
void ensure_gdal_registered();

}  // namespace brdf::host
