#pragma once
// The site pack: the terrain, materials and illumination geometry of a survey area, in the
// table container (lut/format/lut_file.h), read tile by tile so that a survey-size site
// (20 x 20 km at 2 m, 1e8 cells, about 2.7 GB) never has to fit in memory. Standard library
// + lut/format only (the firmware links it). Normative description: docs/site.md.
//
// Grid. One local metric grid: the site grid of lut/site/geodesy.h (ellipsoidal orthographic
// about the tangent point lat0, lon0). Cell (i, j) has its centre at
//     x = x0 + i cell_m (east),   y = y0 + j cell_m (north),   i < nx, j < ny
// (j grows northward: row 0 is the southern edge). Rays meet the bilinear surface through
// the cell-centre heights; a cell's attributes hold over the square of side cell_m about its
// centre (nearest centre, ties to the larger index).
//
// Per cell:
//   height_m     f32  above the WGS-84 ellipsoid (NaN: no data, a hole in the DEM)
//   normal       2 x i16  east and north components of the unit normal in the cell's own local
//                ENU frame (true north), Q1.15 (value / 32767); up = sqrt(1 - e^2 - n^2) > 0
//   sky_view     u16  the cosine-weighted sky-view factor of the facet, value / 65535
//   material     u8   index into the pack's material names; 255 = none (no correction)
//   horizon      u8 x sectors  terrain horizon elevation in sector k (centred on azimuth
//                k 360/sectors deg, clockwise from true north): value x 90/255 deg, clamped to
//                [0, 90] deg (the sun test needs no negative horizon: a sun below 0 deg is
//                night). Quantization: +-0.18 deg.
//
// Sections (container format 1.1):
//   SITE         bytes  "brdf-site" marker, site version, tangent point, grid, tile size,
//                       sectors, height range, material names (the file kind: a table reader
//                       refuses a site pack for its missing META, this reader refuses a table
//                       for its missing SITE)
//   TILE.BOUNDS  f32    per tile (row-major, tile row 0 south): min and max height over the
//                       tile's patches (their corners reach one cell into the next tiles)
//   T.n          bytes  tile n = tj * tiles_x + ti (layout below)
//   PROV         text   provenance (tool, inputs with their CRC-32, datum, decisions)
//   CLASSES      text   the classes file, verbatim
//   SIGN         bytes  optional Ed25519ph signature (lut/format/signature.h)
// Tile layout (T = tile_cells, S = sectors; edge tiles are padded to full size with NaN
// heights and material 255):
//   f32 height[(T+1) x (T+1)]  cells i0..i0+T, j0..j0+T (one overlap row and column, so
//                              every patch of a tile is read from that tile alone)
//   i16 normal_e[T x T], i16 normal_n[T x T], u16 sky_view[T x T], u8 material[T x T],
//   u8 horizon[T x T x S] (cell-major)
// all row-major with j (north) as the row.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "lut/format/lut_file.h"
#include "lut/site/geodesy.h"

namespace brdf::site {

inline constexpr std::uint32_t kSiteVersion = 1;
inline constexpr const char* kSiteMarker = "brdf-site";
inline constexpr std::uint8_t kMaterialNone = 255;
inline constexpr std::size_t kMaxMaterials = 254;
inline constexpr std::uint32_t kMaxSectors = 64;
inline constexpr std::uint32_t kDefaultTileCells = 256;
inline constexpr std::uint32_t kDefaultSectors = 16;
inline constexpr double kHorizonStep_deg = 90.0 / 255.0;

struct SiteGrid {
  double lat0_deg = 0, lon0_deg = 0;  // tangent point of the grid (on the ellipsoid)
  double x0_m = 0, y0_m = 0;          // centre of cell (0, 0)
  double cell_m = 1;
  std::uint32_t nx = 0, ny = 0;
  std::uint32_t tile_cells = kDefaultTileCells;
  std::uint32_t sectors = kDefaultSectors;
  std::uint32_t tiles_x() const { return (nx + tile_cells - 1) / tile_cells; }
  std::uint32_t tiles_y() const { return (ny + tile_cells - 1) / tile_cells; }
  std::uint64_t cells() const { return std::uint64_t{nx} * ny; }
};

// A whole site in memory (the host builds it; row-major, j north as the row, nx per row).
struct SiteContent {
  SiteGrid grid;
  std::vector<float> height_m;         // nx * ny, NaN = no data
  std::vector<float> normal_enu;       // 3 * nx * ny, unit, up > 0
  std::vector<float> sky_view;         // nx * ny, 0..1
  std::vector<std::uint8_t> material;  // nx * ny, kMaterialNone = none
  std::vector<float> horizon_deg;      // sectors * nx * ny (cell-major)
  std::vector<std::string> material_names;
  std::string provenance;
  std::string classes_text;
};

// Q1.15 and the horizon/sky-view codes: one rounding each (the writer's and the tests').
std::int16_t encode_normal_component(double v);
double decode_normal_component(std::int16_t q);
std::uint8_t encode_horizon(double elevation_deg);
double decode_horizon(std::uint8_t code);
std::uint16_t encode_sky_view(double v);
double decode_sky_view(std::uint16_t code);

// The container sections of a site (unsigned; lut::sign may append SIGN). Throws FormatError
// for an inconsistent content (sizes, names, grid).
lut::FileWriter site_file_writer(const SiteContent& content);

// One decoded tile.
struct Tile {
  std::uint32_t ti = 0, tj = 0;
  std::vector<float> height_m;  // (T+1)^2
  std::vector<std::int16_t> normal_e, normal_n;
  std::vector<std::uint16_t> sky_view;
  std::vector<std::uint8_t> material;
  std::vector<std::uint8_t> horizon;  // T*T*S
};

// The attributes of one cell, decoded.
struct CellAttributes {
  double height_m = 0;
  Vec3 normal_enu{0, 0, 1};
  double sky_view = 1;
  std::uint8_t material = kMaterialNone;
  std::uint32_t sectors = 0;
  std::array<std::uint8_t, kMaxSectors> horizon{};  // codes (decode_horizon)
};

// A site pack opened for reading. The header, the directory, SITE, TILE.BOUNDS, PROV and
// CLASSES are read and validated when opened (one clear FormatError line naming the file and
// the problem); tiles are read with pread on demand, their CRC-32 checked at every read, and
// kept in a bounded cache of `cache_tiles` decoded tiles (least recently used evicted).
// verify_all_tiles = true also reads every tile once when opening (bounded memory) so that a
// damaged pack is refused before use rather than at its first bad tile.
// Thread-safe: the cache is guarded; tiles are shared_ptr<const Tile>, alive while held.
class SiteReader {
 public:
  static std::unique_ptr<SiteReader> open(const std::string& path, std::size_t cache_tiles = 16,
                                          bool verify_all_tiles = false);
  ~SiteReader();
  SiteReader(const SiteReader&) = delete;
  SiteReader& operator=(const SiteReader&) = delete;

  const std::string& path() const { return path_; }
  const SiteGrid& grid() const { return grid_; }
  const LocalFrame& frame() const { return frame_; }
  const std::vector<std::string>& material_names() const { return names_; }
  const std::string& provenance() const { return provenance_; }
  const std::string& classes_text() const { return classes_; }
  float height_min_m() const { return h_min_; }
  float height_max_m() const { return h_max_; }
  std::uint16_t version_minor() const { return minor_; }
  bool signed_pack() const { return signed_; }
  const std::string& signature_key_id() const { return key_id_hex_; }
  // Per tile [min, max] height of its patches (+inf, -inf when it has none).
  float tile_min_m(std::uint32_t ti, std::uint32_t tj) const {
    return bounds_[2 * (tj * grid_.tiles_x() + ti)];
  }
  float tile_max_m(std::uint32_t ti, std::uint32_t tj) const {
    return bounds_[2 * (tj * grid_.tiles_x() + ti) + 1];
  }

  // The tile (through the cache). Throws FormatError for a damaged tile or a read error.
  std::shared_ptr<const Tile> tile(std::uint32_t ti, std::uint32_t tj) const;
  // The cell's attributes (i < nx, j < ny).
  CellAttributes cell(std::uint32_t i, std::uint32_t j) const;

  // The container's directory (every section, in file order) and raw reads from the file
  // (FormatError on an I/O error), for the streamed signature check (lut/site/site_signature.h).
  const std::vector<lut::SectionInfo>& directory() const { return directory_; }
  void read_bytes(std::uint64_t offset, std::span<std::uint8_t> out) const;

  // Cache statistics.
  std::uint64_t tile_reads() const;
  std::uint64_t cache_hits() const;

 private:
  SiteReader() : frame_(0, 0) {}
  std::shared_ptr<Tile> read_tile(std::uint32_t ti, std::uint32_t tj) const;
  std::string path_;
  int fd_ = -1;
  SiteGrid grid_;
  LocalFrame frame_;
  std::vector<std::string> names_;
  std::string provenance_, classes_;
  float h_min_ = 0, h_max_ = 0;
  std::uint16_t minor_ = 0;
  bool signed_ = false;
  std::string key_id_hex_;
  std::vector<float> bounds_;
  std::vector<lut::SectionInfo> tile_sections_;  // index n = tj * tiles_x + ti
  std::vector<lut::SectionInfo> directory_;
  std::size_t cache_capacity_ = 16;
  mutable std::mutex mutex_;
  struct Entry {
    std::uint64_t key;
    std::uint64_t last_use;
    std::shared_ptr<const Tile> tile;
  };
  mutable std::vector<Entry> cache_;
  mutable std::uint64_t clock_ = 0, reads_ = 0, hits_ = 0;
};

// Resolves the pack's material names against a table's: out[k] = the table's index of the
// pack's material k. FormatError "SITE: material(s) not in the table TABLE: a, b" otherwise.
std::vector<std::uint8_t> resolve_materials(const std::vector<std::string>& site_names,
                                            const std::vector<std::string>& table_names,
                                            const std::string& site_source,
                                            const std::string& table_source);

std::size_t tile_bytes(const SiteGrid& g);

}  // namespace brdf::site
