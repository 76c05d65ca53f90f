#pragma once
// Replay of a recorded flight line through the firmware's correction kernel.
//
// The kernel is lut/runtime's rt::Corrector, the same library and the same fixed-point table
// the board runs (never re-implemented here): given the same float32 radiances, the same
// double direction vectors and the same material index it produces the same bits.
//
// Streaming: the cube is processed in blocks of `block_lines` lines. For each block the main
// thread reads the cube (GDAL), the optional geometry/normals/materials rasters, then `threads`
// workers take lines of the block (geometry from navigation is computed per line by the
// worker), run the per-line correction the board runs (lut/line/line_correction.h: the same
// code, so board and host cannot drift) and, when a LineObserver is given (validation), hand it
// each finished line; then the main thread writes the block's products. Memory is bounded by
// the block: about block_lines * samples * bands * 24 bytes, independent of the cube's length,
// plus the picture maps (at most MapStyle::max_rows lines are kept: every k-th line of a long
// flight).
//
// Products (named as the firmware names them, PREFIX_NAME.EXT):
//   emission         L_e per band (float32, W m-2 sr-1 um-1)
//   temperature      T_o per band (float32, K)
//   glint            tau L_S / L_p per band (float32, 1)
//   lambertian_delta T(Lambertian treatment) - T(BRDF) per band (float32, K)
//   glint_mask       1 where the glint fraction exceeds the table's threshold (uint8)
//   flags            pixel flags (uint32, ENVI data type 13): the kernel's bits (lut/runtime/kernel.h) and
//                    firmware/pipeline/pixel_flags.h's: saturated input (+FLT_MAX or the
//                    saturation count) -> kFwSaturatedCounts, NaN input (bad element) ->
//                    kFwBadPixel, the firmware CSV's nav/time quality -> kFwNavStale / kFwTimeNotLocked.
// Pictures (PNG): temperature map (band mean of T_o), glint map (band maximum), Lambertian
// difference map (band mean), and a spectrum plot (at-sensor brightness temperature, T_o and
// the Lambertian treatment's T per band) for chosen pixels.
//
// Bad input never crashes or shifts the image: header/data mismatches, unsupported types or
// interleaves, short navigation are refused up front (InputError naming the file); NaN
// or negative radiances are masked per pixel by the kernel (kFlagInvalidInput) and counted,
// the first few locations reported.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "host/cube_io.h"
#include "host/pictures.h"
#include "lut/runtime/correction_table.h"

namespace brdf::host {

struct ReplayInputs {
  std::string cube;       // radiance (float) or counts cube: data file or .hdr
  std::string lut;        // correction table file
  std::string nav;        // navigation file (see flight_inputs.h); or
  std::string geometry;   // the firmware's 6-band geometry product (exact inputs)
  std::string normals;    // optional normals raster
  std::string materials;  // optional material index raster
  std::string material;   // the whole cube's material: a name or an index in the table
                          // (default: the header's "lut material", else the only material)
  // Optional site pack (brdf site; docs/site.md), with --nav: every pixel georeferenced on the
  // terrain, its facet frame from the cell's normal, its material from the pack (resolved
  // against the table by name), the terrain shadow; PREFIX_igm and PREFIX_material written.
  std::string site;
  std::string calibration;  // counts cubes: the firmware's calibration file (per pixel-band
                            // gain/offset, bad elements); default: the header's
                            // "calibration file", else its data gain/offset values
  // With --nav: the sensor model. A firmware product header declares its own (flight_inputs.h:
  // "sensor fov deg", ...), which is used unless sensor_explicit (options given: they win, and
  // a difference from the header is reported as a warning). Pixels are taken from the cube.
  fw::SensorModelConfig sensor;
  double delta_t_s = -1.0;  // TT - UT1 for the ephemeris (< 0: built-in)
  bool sensor_explicit = false;
};

struct ReplayOptions {
  std::string out_dir = ".";
  std::string prefix = "replay";
  RasterFormat format = RasterFormat::kEnvi;
  Interleave interleave = Interleave::kBil;
  bool geotiff_too = false;  // also write GeoTIFF copies of the products
  std::size_t block_lines = 64;
  unsigned threads = 0;       // 0: std::thread::hardware_concurrency()
  std::size_t max_lines = 0;  // 0: the whole cube
  bool pictures = true;
  // Spectrum pixels (sample, line); empty: the pixel of largest glint fraction and the pixel of
  // largest |Lambertian difference|.
  std::vector<std::pair<std::size_t, std::size_t>> spectrum_pixels;
  bool progress = true;  // progress bar (drawn only on a terminal)
  std::string label = "replay";
};

// One corrected line, for observers (validation). Arrays are BIP: [x * bands + b].
struct LineView {
  std::size_t line = 0, samples = 0, bands = 0;
  const float* radiance = nullptr;
  const double* wi = nullptr;  // 3 * samples
  const double* ws = nullptr;
  const std::uint32_t* material = nullptr;  // samples
  const float* emission = nullptr;
  const float* temperature = nullptr;
  const float* glint = nullptr;
  const float* lambertian_delta = nullptr;
  const std::uint32_t* flags = nullptr;  // samples, full 32-bit flags
};

class LineObserver {
 public:
  virtual ~LineObserver() = default;
  // Called once before the run with the number of worker threads.
  virtual void start(unsigned threads, const rt::CorrectionTable& table) = 0;
  // Called by worker `thread` for each finished line (lines of a block in any order).
  virtual void on_line(const LineView& line, unsigned thread) = 0;
};

struct ReplayStats {
  std::size_t lines = 0, samples = 0, bands = 0;
  std::uint64_t pixels = 0;
  std::uint64_t masked_pixels = 0;         // any masking flag
  std::uint64_t invalid_input_pixels = 0;  // NaN/negative radiance or unknown material
  std::uint64_t saturated_pixels = 0;
  std::uint64_t outside_domain_pixels = 0;
  std::uint64_t nonphysical_pixels = 0;
  std::uint64_t glint_pixels = 0;
  std::uint64_t saturated_samples = 0;
  std::array<std::uint64_t, 32> flag_counts{};  // pixels with flag bit i
  // With a site pack: pixels by the look ray's fate (lut/line/site_line.h).
  std::uint64_t site_hits = 0, off_site_pixels = 0, no_data_pixels = 0, no_material_pixels = 0,
                shadowed_pixels = 0;
  std::vector<std::string> first_invalid;  // "line L sample X band B: value"
  double seconds_total = 0, seconds_kernel = 0, seconds_read = 0, seconds_write = 0;
  double kernel_samples_per_s = 0;  // pixel-band samples / kernel CPU seconds, per core
  double total_samples_per_s = 0;   // pixel-band samples / wall seconds, end to end
  unsigned threads = 1;
  std::vector<std::string> products;  // paths written
  std::vector<std::string> pictures;
  std::string material_note;     // how the material was chosen
  std::string geometry_note;     // where the geometry came from (sensor model, geometry raster)
  std::string calibration_note;  // counts cubes: which calibration converted them
  std::vector<std::string> material_names;
  std::vector<std::pair<std::size_t, std::size_t>> spectrum_pixels;
  std::vector<std::string> warnings;
  // For the pictures' orientation: the across-track order and the mean heading (from the
  // navigation; unset without it).
  bool sample0_right_wing = false;
  std::optional<double> heading_deg;
};

// Pictures keep every map_step(lines)-th line (at most 1200 rows).
std::size_t map_step(std::size_t lines);

// The orientation of a run's map pictures (across-track order, heading; rows every
// line_step-th line).
MapStyle map_orientation(const ReplayStats& stats, std::size_t line_step);

ReplayStats replay(const ReplayInputs& inputs, const ReplayOptions& options,
                   LineObserver* observer = nullptr);

// Byte-for-byte comparison of two ENVI rasters of the same shape and type (e.g. a replay
// product and the firmware's): counts differing samples (NaNs compare by bit pattern).
struct ProductComparison {
  std::string ours, theirs;
  std::uint64_t samples = 0, differing = 0;
  std::string first_difference;  // "line L band B sample X: ours V1, theirs V2"
};
ProductComparison compare_products(const std::string& ours, const std::string& theirs);

// Text summary of a run (stdout of `brdf replay`).
std::string format_replay_summary(const ReplayStats& s);

}  // namespace brdf::host
