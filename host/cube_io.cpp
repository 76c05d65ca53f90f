#include "host/cube_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cfloat>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <cpl_error.h>
#include <gdal.h>

#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

// GDAL reports through CPLError (printed to stderr by default); the harness reports its own
// messages, so GDAL's go through this scope and are picked up with CPLGetLastErrorMsg.
struct QuietGdal {
  QuietGdal() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? std::string(m) : std::string("no reason given");
  }
};

GDALDataType gdal_type(EnviDataType t) {
  switch (t) {
    case EnviDataType::kU8: return GDT_Byte;
    case EnviDataType::kI16: return GDT_Int16;
    case EnviDataType::kU16: return GDT_UInt16;
    case EnviDataType::kI32: return GDT_Int32;
    case EnviDataType::kU32: return GDT_UInt32;
    case EnviDataType::kF32: return GDT_Float32;
    case EnviDataType::kF64: return GDT_Float64;
  }
  return GDT_Unknown;
}

std::string describe_size(const EnviHeader& h) {
  return "samples " + std::to_string(h.samples) + " x lines " + std::to_string(h.lines) +
         " x bands " + std::to_string(h.bands) + " x " + std::to_string(h.sample_bytes()) +
         " bytes (" + envi_data_type_name(static_cast<int>(h.data_type)) + ")" +
         (h.header_offset ? " + header offset " + std::to_string(h.header_offset) : "");
}

int checked_int(std::size_t v, const std::string& what, const std::string& path) {
  if (v > static_cast<std::size_t>(INT_MAX))
    throw InputError(path + ": " + what + " = " + std::to_string(v) + " is beyond GDAL's range");
  return static_cast<int>(v);
}

}  // namespace

void ensure_gdal_registered() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

CubeReader::CubeReader(const std::string& path) : CubeReader(path, Options{}) {}

CubeReader::CubeReader(const std::string& path, const Options& options) : options_(options) {
  const std::string hdr = header_path_for(path);
  header_ = read_envi_header(hdr);
  data_path_ = (hdr == path) ? data_path_for(hdr) : path;
  const EnviHeader& h = header_;

  // The data must hold exactly what the header describes: a shorter file would leave lines
  // undefined, a longer one means the header's sizes are not this file's (a shifted image).
  std::error_code ec;
  const std::uint64_t have = std::filesystem::file_size(data_path_, ec);
  if (ec) throw InputError(data_path_ + ": cannot read the data file (" + ec.message() + ")");
  const std::uint64_t need = h.header_offset + h.data_bytes();
  if (have != need) {
    std::string detail;
    const std::uint64_t body = have > h.header_offset ? have - h.header_offset : 0;
    if (h.interleave != Interleave::kBsq && h.lines > 0) {
      const std::uint64_t line_bytes = std::uint64_t{h.samples} * h.bands * h.sample_bytes();
      if (have < need)
        detail = "; the data ends inside line " + std::to_string(body / line_bytes) +
                 " (0-based), at byte offset " + std::to_string(have);
      else
        detail = "; the file is " + std::to_string(have - need) +
                 " bytes longer (is the header's 'lines' out of date?)";
    } else if (h.interleave == Interleave::kBsq && h.lines > 0 && have < need) {
      const std::uint64_t band_bytes = std::uint64_t{h.samples} * h.lines * h.sample_bytes();
      detail = "; the data ends in band " + std::to_string(body / band_bytes);
    }
    throw InputError(data_path_ + ": " + std::to_string(have) + " bytes, but " + hdr + " (" +
                     describe_size(h) + ") needs " + std::to_string(need) + " bytes" + detail);
  }
  if (h.data_type == EnviDataType::kU8 || h.data_type == EnviDataType::kI32 ||
      h.data_type == EnviDataType::kU32)
    throw InputError(hdr + ":" + std::to_string(h.line_of("data type")) + ": data type " +
                     std::to_string(static_cast<int>(h.data_type)) + " (" +
                     envi_data_type_name(static_cast<int>(h.data_type)) +
                     ") is not a cube format this harness reads (16-bit counts: 2, 12; "
                     "float radiance: 4, 5)");
  if (is_counts() && h.data_gain.empty() && !options_.external_calibration)
    throw InputError(hdr + ": the cube holds " +
                     std::string(envi_data_type_name(static_cast<int>(h.data_type))) +
                     " counts but no 'data gain values' (and 'data offset values') to convert "
                     "them to radiance");
  if (h.wavelength_um.empty())
    throw InputError(hdr + ": no 'wavelength' list (the band centres are needed)");
  checked_int(h.samples, "samples", hdr);
  checked_int(h.lines, "lines", hdr);
  checked_int(h.bands, "bands", hdr);

  ensure_gdal_registered();
  QuietGdal quiet;
  const char* drivers[] = {"ENVI", nullptr};
  dataset_ =
      GDALOpenEx(data_path_.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, nullptr, nullptr);
  if (!dataset_)
    throw InputError(data_path_ + ": GDAL's ENVI driver cannot open it: " + QuietGdal::last());
  auto* ds = static_cast<GDALDatasetH>(dataset_);
  if (static_cast<std::size_t>(GDALGetRasterXSize(ds)) != h.samples ||
      static_cast<std::size_t>(GDALGetRasterYSize(ds)) != h.lines ||
      static_cast<std::size_t>(GDALGetRasterCount(ds)) != h.bands) {
    GDALClose(ds);
    dataset_ = nullptr;
    throw InputError(data_path_ + ": GDAL reads it as " + std::to_string(GDALGetRasterXSize(ds)) +
                     " x " + std::to_string(GDALGetRasterYSize(ds)) + " x " +
                     std::to_string(GDALGetRasterCount(ds)) + ", the header says " +
                     describe_size(h));
  }
  if (options_.saturation_count == 0)
    options_.saturation_count = h.data_type == EnviDataType::kU16 ? 65535 : 32767;
}

std::vector<std::uint32_t> read_flags_product(const std::string& path) {
  const std::string hdr = header_path_for(path);
  const EnviHeader h = read_envi_header(hdr);
  const std::string data = (hdr == path) ? data_path_for(hdr) : path;
  if (h.bands != 1)
    throw InputError(hdr + ":" + std::to_string(h.line_of("bands")) +
                     ": a flags product has 1 band, not " + std::to_string(h.bands));
  if (h.data_type != EnviDataType::kU16 && h.data_type != EnviDataType::kU32)
    throw InputError(hdr + ":" + std::to_string(h.line_of("data type")) + ": data type " +
                     std::to_string(static_cast<int>(h.data_type)) + " (" +
                     envi_data_type_name(static_cast<int>(h.data_type)) +
                     ") is not a flags product (uint32: 13; uint16: 12, older recordings)");
  std::error_code ec;
  const std::uint64_t have = std::filesystem::file_size(data, ec);
  const std::uint64_t need = h.header_offset + h.data_bytes();
  if (ec || have != need)
    throw InputError(
        data + ": " + (ec ? std::string("cannot be read") : std::to_string(have) + " bytes") +
        ", but " + hdr + " (" + describe_size(h) + ") needs " + std::to_string(need) + " bytes");
  std::ifstream in(data, std::ios::binary);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(h.data_bytes()));
  in.seekg(static_cast<std::streamoff>(h.header_offset));
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  if (!in) throw InputError(data + ": read failed");
  const std::size_t n = h.samples * h.lines, w = h.sample_bytes();
  std::vector<std::uint32_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < w; ++k) {
      // Byte k of the value, from its least significant byte (little-endian, byte order 0) or
      // its most significant one (big-endian, byte order 1).
      const std::size_t at = i * w + (h.byte_order == 0 ? k : w - 1 - k);
      v |= std::uint32_t{raw[at]} << (8 * k);
    }
    out[i] = v;
  }
  return out;
}

CubeReader::~CubeReader() {
  if (dataset_) GDALClose(static_cast<GDALDatasetH>(dataset_));
}

bool CubeReader::is_counts() const {
  return header_.data_type == EnviDataType::kU16 || header_.data_type == EnviDataType::kI16;
}

std::size_t CubeReader::read_lines(std::size_t first, std::size_t count, std::span<float> out) {
  const std::size_t ns = samples(), nb = bands();
  if (first + count > lines() || out.size() != count * ns * nb)
    throw std::invalid_argument("CubeReader::read_lines: block outside the cube or wrong size");
  if (count == 0) return 0;
  auto* ds = static_cast<GDALDatasetH>(dataset_);
  QuietGdal quiet;
  std::size_t saturated = 0;
  if (!is_counts()) {
    // Float radiance: GDAL converts float64 to float32 by rounding to nearest.
    const CPLErr e = GDALDatasetRasterIO(
        ds, GF_Read, 0, static_cast<int>(first), static_cast<int>(ns), static_cast<int>(count),
        out.data(), static_cast<int>(ns), static_cast<int>(count), GDT_Float32,
        static_cast<int>(nb), nullptr, static_cast<int>(nb * sizeof(float)),
        static_cast<int>(ns * nb * sizeof(float)), static_cast<int>(sizeof(float)));
    if (e != CE_None)
      throw InputError(data_path_ + ": reading lines " + std::to_string(first) + ".." +
                       std::to_string(first + count - 1) + " failed: " + QuietGdal::last());
    return 0;
  }
  raw_.resize(out.size());
  const CPLErr e = GDALDatasetRasterIO(
      ds, GF_Read, 0, static_cast<int>(first), static_cast<int>(ns), static_cast<int>(count),
      raw_.data(), static_cast<int>(ns), static_cast<int>(count), GDT_Float64, static_cast<int>(nb),
      nullptr, static_cast<int>(nb * sizeof(double)), static_cast<int>(ns * nb * sizeof(double)),
      static_cast<int>(sizeof(double)));
  if (e != CE_None)
    throw InputError(data_path_ + ": reading lines " + std::to_string(first) + ".." +
                     std::to_string(first + count - 1) + " failed: " + QuietGdal::last());
  const auto& gain = header_.data_gain;
  const std::vector<double> zero(nb, 0.0);
  const auto& offset = header_.data_offset.empty() ? zero : header_.data_offset;
  const double sat = static_cast<double>(options_.saturation_count);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t b = i % nb;
    if (raw_[i] >= sat) {
      out[i] = FLT_MAX;
      ++saturated;
    } else {
      out[i] = static_cast<float>(gain[b] * raw_[i] + offset[b]);
    }
  }
  return saturated;
}

void CubeReader::read_counts_bil(std::size_t first, std::size_t count,
                                 std::span<std::uint16_t> out) {
  const std::size_t ns = samples(), nb = bands();
  if (!is_counts() || first + count > lines() || out.size() != count * ns * nb)
    throw std::invalid_argument("CubeReader::read_counts_bil: not counts, or a wrong block");
  if (count == 0) return;
  QuietGdal quiet;
  const CPLErr e = GDALDatasetRasterIO(
      static_cast<GDALDatasetH>(dataset_), GF_Read, 0, static_cast<int>(first),
      static_cast<int>(ns), static_cast<int>(count), out.data(), static_cast<int>(ns),
      static_cast<int>(count), GDT_UInt16, static_cast<int>(nb), nullptr,
      static_cast<int>(sizeof(std::uint16_t)), static_cast<int>(ns * nb * sizeof(std::uint16_t)),
      static_cast<int>(ns * sizeof(std::uint16_t)));
  if (e != CE_None)
    throw InputError(data_path_ + ": reading lines " + std::to_string(first) + ".." +
                     std::to_string(first + count - 1) + " failed: " + QuietGdal::last());
}

// ---------------------------------------------------------------------------------------------

RasterWriter::RasterWriter(RasterSpec spec) : spec_(std::move(spec)) {
  const RasterSpec& s = spec_;
  if (s.samples == 0 || s.bands == 0)
    throw InputError(s.path + ": a product needs samples > 0 and bands > 0");
  if (s.format == RasterFormat::kEnvi) {
    fd_ = ::open(s.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(s.path + ": cannot create (" + std::string(std::strerror(errno)) + ")");
    // Full size up front: BSQ writes land at band offsets, and a reader of a partial run sees
    // zeros, never a shorter file than the header.
    const auto bytes =
        static_cast<off_t>(s.samples * s.lines * s.bands * envi_data_type_size(s.type));
    if (::ftruncate(fd_, bytes) != 0)
      throw InputError(s.path + ": cannot size the file (" + std::string(std::strerror(errno)) +
                       ")");
    return;
  }
  ensure_gdal_registered();
  QuietGdal quiet;
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  if (!drv) throw InputError(s.path + ": GDAL has no GTiff driver");
  const char* options[] = {"INTERLEAVE=PIXEL", "TILED=NO", "COMPRESS=NONE", nullptr};
  dataset_ =
      GDALCreate(drv, s.path.c_str(), checked_int(s.samples, "samples", s.path),
                 checked_int(s.lines, "lines", s.path), checked_int(s.bands, "bands", s.path),
                 gdal_type(s.type), const_cast<char**>(options));
  if (!dataset_) throw InputError(s.path + ": GDAL cannot create it: " + QuietGdal::last());
  auto* ds = static_cast<GDALDatasetH>(dataset_);
  if (!s.description.empty())
    GDALSetMetadataItem(ds, "TIFFTAG_IMAGEDESCRIPTION", s.description.c_str(), nullptr);
  if (!s.units.empty()) GDALSetMetadataItem(ds, "units", s.units.c_str(), nullptr);
  for (std::size_t b = 0; b < s.bands; ++b) {
    GDALRasterBandH band = GDALGetRasterBand(ds, static_cast<int>(b + 1));
    if (b < s.band_names.size()) GDALSetDescription(band, s.band_names[b].c_str());
    if (b < s.wavelength_um.size()) {
      GDALSetMetadataItem(band, "wavelength", std::to_string(s.wavelength_um[b]).c_str(), nullptr);
      GDALSetMetadataItem(band, "wavelength_units", "Micrometers", nullptr);
    }
    if (b < s.fwhm_um.size())
      GDALSetMetadataItem(band, "fwhm", std::to_string(s.fwhm_um[b]).c_str(), nullptr);
    if (!s.units.empty()) GDALSetRasterUnitType(band, s.units.c_str());
  }
}

RasterWriter::~RasterWriter() {
  try {
    close();
  } catch (...) {
    // close() reports errors when called explicitly; a destructor cannot.
  }
}

std::string RasterWriter::header_path() const {
  if (spec_.format == RasterFormat::kGeoTiff) return spec_.path;
  return std::filesystem::path(spec_.path).replace_extension(".hdr").string();
}

void RasterWriter::write_lines(std::size_t first, std::size_t count,
                               std::span<const std::uint8_t> bip) {
  const RasterSpec& s = spec_;
  const std::size_t size = envi_data_type_size(s.type);
  const std::size_t line_items = s.samples * s.bands;
  if (closed_ || first + count > s.lines || bip.size() != count * line_items * size)
    throw std::invalid_argument(
        "RasterWriter::write_lines: block outside the raster or wrong size");
  if (count == 0) return;
  if (s.format == RasterFormat::kGeoTiff) {
    QuietGdal quiet;
    const CPLErr e = GDALDatasetRasterIO(
        static_cast<GDALDatasetH>(dataset_), GF_Write, 0, static_cast<int>(first),
        static_cast<int>(s.samples), static_cast<int>(count), const_cast<std::uint8_t*>(bip.data()),
        static_cast<int>(s.samples), static_cast<int>(count), gdal_type(s.type),
        static_cast<int>(s.bands), nullptr, static_cast<int>(s.bands * size),
        static_cast<int>(line_items * size), static_cast<int>(size));
    if (e != CE_None) throw InputError(s.path + ": write failed: " + QuietGdal::last());
    return;
  }
  auto put = [&](const void* data, std::size_t bytes, std::size_t offset) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    while (bytes > 0) {
      const ssize_t n = ::pwrite(fd_, p, bytes, static_cast<off_t>(offset));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw InputError(s.path + ": write at byte " + std::to_string(offset) + " failed (" +
                         std::string(std::strerror(errno)) + ")");
      p += n;
      offset += static_cast<std::size_t>(n);
      bytes -= static_cast<std::size_t>(n);
    }
  };
  const std::size_t line_bytes = line_items * size;
  switch (s.interleave) {
    case Interleave::kBip: put(bip.data(), bip.size(), first * line_bytes); break;
    case Interleave::kBil: {
      scratch_.resize(bip.size());
      for (std::size_t l = 0; l < count; ++l)
        for (std::size_t x = 0; x < s.samples; ++x)
          for (std::size_t b = 0; b < s.bands; ++b)
            std::memcpy(&scratch_[(l * line_items + b * s.samples + x) * size],
                        &bip[(l * line_items + x * s.bands + b) * size], size);
      put(scratch_.data(), scratch_.size(), first * line_bytes);
      break;
    }
    case Interleave::kBsq: {
      scratch_.resize(count * s.samples * size);
      for (std::size_t b = 0; b < s.bands; ++b) {
        for (std::size_t l = 0; l < count; ++l)
          for (std::size_t x = 0; x < s.samples; ++x)
            std::memcpy(&scratch_[(l * s.samples + x) * size],
                        &bip[(l * line_items + x * s.bands + b) * size], size);
        put(scratch_.data(), scratch_.size(), (b * s.lines + first) * s.samples * size);
      }
      break;
    }
  }
}

void RasterWriter::close() {
  if (closed_) return;
  closed_ = true;
  const RasterSpec& s = spec_;
  if (s.format == RasterFormat::kGeoTiff) {
    if (dataset_) GDALClose(static_cast<GDALDatasetH>(dataset_));
    dataset_ = nullptr;
    return;
  }
  const bool ok = ::close(fd_) == 0;
  fd_ = -1;
  if (!ok) throw InputError(s.path + ": flush failed (" + std::string(std::strerror(errno)) + ")");
  EnviHeader h;
  h.samples = s.samples;
  h.lines = s.lines;
  h.bands = s.bands;
  h.data_type = s.type;
  h.interleave = s.interleave;
  h.byte_order = 0;
  h.description = s.description;
  h.wavelength_um = s.wavelength_um;
  h.fwhm_um = s.fwhm_um;
  h.band_names = s.band_names;
  if (!s.units.empty()) h.extra.push_back({"data units", s.units});
  for (const auto& kv : s.extra) h.extra.push_back(kv);
  write_envi_header(header_path(), h);
}

}  // namespace brdf::host
