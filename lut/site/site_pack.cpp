#include "lut/site/site_pack.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <utility>

#include "lut/format/crc32.h"
#include "lut/format/signature.h"

namespace brdf::site {

namespace {

using lut::ByteReader;
using lut::ByteWriter;
using lut::ElementType;
using lut::FormatError;

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'L', 'U', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::uint32_t kByteOrderMark = 0x04030201u;
constexpr std::size_t kMetadataSections = 8;  // SITE, TILE.BOUNDS, PROV, CLASSES, SIGN, spare

std::string tile_tag(std::size_t n) { return "T." + std::to_string(n); }

std::size_t height_index(std::uint32_t t, std::uint32_t li, std::uint32_t lj) {
  return std::size_t{lj} * (t + 1) + li;
}

// The min and max of the heights a tile's patches touch (cells i0..i0+T clipped, likewise j).
std::array<float, 2> tile_bounds(const SiteContent& c, std::uint32_t ti, std::uint32_t tj) {
  const SiteGrid& g = c.grid;
  const std::uint32_t i0 = ti * g.tile_cells, j0 = tj * g.tile_cells;
  const std::uint32_t i1 = std::min(i0 + g.tile_cells, g.nx - 1);
  const std::uint32_t j1 = std::min(j0 + g.tile_cells, g.ny - 1);
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::uint32_t j = j0; j <= j1; ++j)
    for (std::uint32_t i = i0; i <= i1; ++i) {
      const float h = c.height_m[std::size_t{j} * g.nx + i];
      if (std::isnan(h)) continue;
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  return {lo, hi};
}

std::vector<std::uint8_t> encode_tile(const SiteContent& c, std::uint32_t ti, std::uint32_t tj) {
  const SiteGrid& g = c.grid;
  const std::uint32_t t = g.tile_cells, s = g.sectors;
  const std::uint32_t i0 = ti * t, j0 = tj * t;
  ByteWriter w;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t lj = 0; lj <= t; ++lj)
    for (std::uint32_t li = 0; li <= t; ++li) {
      const std::uint32_t i = i0 + li, j = j0 + lj;
      w.put(i < g.nx && j < g.ny ? c.height_m[std::size_t{j} * g.nx + i] : nan);
    }
  auto each_cell = [&](auto put_cell) {
    for (std::uint32_t lj = 0; lj < t; ++lj)
      for (std::uint32_t li = 0; li < t; ++li) {
        const std::uint32_t i = i0 + li, j = j0 + lj;
        put_cell(i < g.nx && j < g.ny, std::size_t{j} * g.nx + i);
      }
  };
  each_cell([&](bool in, std::size_t k) {
    w.put(in ? encode_normal_component(c.normal_enu[3 * k]) : std::int16_t{0});
  });
  each_cell([&](bool in, std::size_t k) {
    w.put(in ? encode_normal_component(c.normal_enu[3 * k + 1]) : std::int16_t{0});
  });
  each_cell([&](bool in, std::size_t k) {
    w.put(in ? encode_sky_view(c.sky_view[k]) : std::uint16_t{0});
  });
  each_cell([&](bool in, std::size_t k) { w.put(in ? c.material[k] : kMaterialNone); });
  each_cell([&](bool in, std::size_t k) {
    for (std::uint32_t sk = 0; sk < s; ++sk)
      w.put(in ? encode_horizon(c.horizon_deg[k * s + sk]) : std::uint8_t{0});
  });
  return w.take();
}

void check_grid(const SiteGrid& g, const std::string& src) {
  auto fail = [&](const std::string& what) { throw FormatError(src + ": " + what); };
  if (!(g.cell_m > 0.0) || !std::isfinite(g.cell_m)) fail("cell size is not a positive number");
  if (!std::isfinite(g.x0_m) || !std::isfinite(g.y0_m)) fail("grid origin is not finite");
  if (!(std::fabs(g.lat0_deg) <= 89.0) || !(std::fabs(g.lon0_deg) <= 180.0))
    fail("tangent point outside |lat| <= 89, |lon| <= 180 deg");
  if (g.nx < 2 || g.ny < 2 || g.nx > 1000000 || g.ny > 1000000)
    fail("grid of " + std::to_string(g.nx) + " x " + std::to_string(g.ny) +
         " cells outside 2..1000000 per side");
  if (g.tile_cells < 8 || g.tile_cells > 8192) fail("tile size outside 8..8192 cells");
  if (g.sectors < 4 || g.sectors > kMaxSectors)
    fail("horizon sector count outside 4.." + std::to_string(kMaxSectors));
  if (std::uint64_t{g.tiles_x()} * g.tiles_y() + kMetadataSections > lut::kMaxSections)
    fail(std::to_string(std::uint64_t{g.tiles_x()} * g.tiles_y()) +
         " tiles is more than a file holds (use larger tiles)");
}

void check_names(const std::vector<std::string>& names, const std::string& src) {
  if (names.size() > kMaxMaterials)
    throw FormatError(src + ": more than " + std::to_string(kMaxMaterials) + " material names");
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (n.empty() || n == "none") throw FormatError(src + ": invalid material name '" + n + "'");
    if (!seen.insert(n).second) throw FormatError(src + ": material name '" + n + "' twice");
  }
}

bool valid_tag(std::string_view tag) {
  if (tag.empty() || tag.size() > lut::kTagBytes) return false;
  return std::all_of(tag.begin(), tag.end(), [](char c) { return c > 0x20 && c < 0x7F; });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Codes

std::int16_t encode_normal_component(double v) {
  const double q = std::round(std::clamp(v, -1.0, 1.0) * 32767.0);
  return static_cast<std::int16_t>(q);
}
double decode_normal_component(std::int16_t q) { return q / 32767.0; }

std::uint8_t encode_horizon(double elevation_deg) {
  if (!(elevation_deg > 0.0)) return 0;  // NaN (no terrain seen) and below 0: 0
  return static_cast<std::uint8_t>(std::round(std::min(elevation_deg, 90.0) / kHorizonStep_deg));
}
double decode_horizon(std::uint8_t code) { return code * kHorizonStep_deg; }

std::uint16_t encode_sky_view(double v) {
  if (!(v > 0.0)) return 0;
  return static_cast<std::uint16_t>(std::round(std::min(v, 1.0) * 65535.0));
}
double decode_sky_view(std::uint16_t code) { return code / 65535.0; }

std::size_t tile_bytes(const SiteGrid& g) {
  const std::size_t t = g.tile_cells;
  return 4 * (t + 1) * (t + 1) + t * t * (2 + 2 + 2 + 1 + std::size_t{g.sectors});
}

// ---------------------------------------------------------------------------------------------
// Writer

lut::FileWriter site_file_writer(const SiteContent& c) {
  const SiteGrid& g = c.grid;
  check_grid(g, "site");
  check_names(c.material_names, "site");
  const std::size_t n = g.cells();
  if (c.height_m.size() != n || c.normal_enu.size() != 3 * n || c.sky_view.size() != n ||
      c.material.size() != n || c.horizon_deg.size() != n * g.sectors)
    throw FormatError("site: per-cell arrays do not match the " + std::to_string(g.nx) + " x " +
                      std::to_string(g.ny) + " grid");
  for (const std::uint8_t m : c.material)
    if (m != kMaterialNone && m >= c.material_names.size())
      throw FormatError("site: material index " + std::to_string(m) + " without a name");

  float h_lo = std::numeric_limits<float>::infinity(), h_hi = -h_lo;
  for (const float h : c.height_m)
    if (!std::isnan(h)) h_lo = std::min(h_lo, h), h_hi = std::max(h_hi, h);
  if (!(h_lo <= h_hi)) throw FormatError("site: no cell has a height");

  ByteWriter head;
  head.put_string(kSiteMarker);
  head.put(kSiteVersion);
  for (const double v : {g.lat0_deg, g.lon0_deg, g.x0_m, g.y0_m, g.cell_m}) head.put(v);
  for (const std::uint32_t v : {g.nx, g.ny, g.tile_cells, g.sectors}) head.put(v);
  head.put(h_lo);
  head.put(h_hi);
  head.put(static_cast<std::uint32_t>(c.material_names.size()));
  for (const auto& name : c.material_names) head.put_string(name);

  lut::FileWriter w;
  w.add("SITE", ElementType::kBytes, head.take());
  std::vector<float> bounds;
  for (std::uint32_t tj = 0; tj < g.tiles_y(); ++tj)
    for (std::uint32_t ti = 0; ti < g.tiles_x(); ++ti) {
      const auto b = tile_bounds(c, ti, tj);
      bounds.push_back(b[0]);
      bounds.push_back(b[1]);
    }
  w.add_array<float>("TILE.BOUNDS", bounds);
  for (std::uint32_t tj = 0; tj < g.tiles_y(); ++tj)
    for (std::uint32_t ti = 0; ti < g.tiles_x(); ++ti)
      w.add(tile_tag(std::size_t{tj} * g.tiles_x() + ti), ElementType::kBytes,
            encode_tile(c, ti, tj));
  w.add_text("PROV", c.provenance);
  w.add_text("CLASSES", c.classes_text);
  return w;
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int release() { return std::exchange(fd_, -1); }
  int get() const { return fd_; }

 private:
  int fd_;
};

// Reads exactly out.size() bytes at `offset`, retrying on EINTR and short reads.
void pread_exact(int fd, std::uint64_t offset, std::span<std::uint8_t> out, const std::string& src,
                 const std::string& what) {
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t r =
        ::pread(fd, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw FormatError(src + ": read of " + what + " failed: " + std::strerror(errno));
    if (r == 0) throw FormatError(src + ": truncated reading " + what);
    done += static_cast<std::size_t>(r);
  }
}

std::vector<std::uint8_t> read_section(int fd, const lut::SectionInfo& s, const std::string& src) {
  std::vector<std::uint8_t> b(s.size);
  pread_exact(fd, s.offset, b, src, "section '" + s.tag + "'");
  const std::uint32_t now = lut::crc32(b);
  if (now != s.crc)
    throw FormatError(src + ": section '" + s.tag + "' checksum mismatch (damaged pack)");
  return b;
}

// The header and the directory, validated as lut::LutFile::parse validates them (the padding
// between sections is not read: it carries nothing, and reading it would read the whole file).
std::vector<lut::SectionInfo> read_directory(int fd, std::uint64_t file_size,
                                             const std::string& src, std::uint16_t& minor) {
  auto fail = [&](const std::string& what) -> FormatError {
    return FormatError(src + ": " + what);
  };
  if (file_size < lut::kHeaderBytes) throw fail("truncated: shorter than the 64-byte header");
  std::array<std::uint8_t, lut::kHeaderBytes> h{};
  pread_exact(fd, 0, h, src, "the header");
  if (!std::equal(kMagic.begin(), kMagic.end(), h.begin()))
    throw fail("not a site pack (not a table-container file: bad magic number)");
  if (lut::crc32(std::span(h).first(60)) != lut::load_le<std::uint32_t>(h.data() + 60))
    throw fail("header checksum mismatch");
  const auto major = lut::load_le<std::uint16_t>(h.data() + 8);
  minor = lut::load_le<std::uint16_t>(h.data() + 10);
  if (major < lut::kFormatVersionMajorOldest || major > lut::kFormatVersionMajor)
    throw fail("unsupported container version " + std::to_string(major) + "." +
               std::to_string(minor));
  if (lut::load_le<std::uint32_t>(h.data() + 12) != lut::kHeaderBytes ||
      lut::load_le<std::uint32_t>(h.data() + 32) != kByteOrderMark ||
      lut::load_le<std::uint32_t>(h.data() + 36) != lut::kSectionAlignment ||
      !std::all_of(h.begin() + 40, h.begin() + 60, [](std::uint8_t x) { return x == 0; }))
    throw fail("invalid header fields");
  const auto file_bytes = lut::load_le<std::uint64_t>(h.data() + 16);
  if (file_bytes != file_size)
    throw fail("header says " + std::to_string(file_bytes) + " bytes, file has " +
               std::to_string(file_size) + (file_bytes > file_size ? " (truncated)" : ""));
  const auto count = lut::load_le<std::uint32_t>(h.data() + 24);
  if (count > lut::kMaxSections) throw fail("too many sections");
  const std::uint64_t dir_end =
      lut::kHeaderBytes + std::uint64_t{lut::kDirectoryEntryBytes} * count;
  if (dir_end > file_size) throw fail("truncated directory");
  std::vector<std::uint8_t> dir(dir_end - lut::kHeaderBytes);
  pread_exact(fd, lut::kHeaderBytes, dir, src, "the directory");
  if (lut::crc32(dir) != lut::load_le<std::uint32_t>(h.data() + 28))
    throw fail("directory checksum mismatch");
  std::vector<lut::SectionInfo> out;
  std::set<std::string> tags;
  std::uint64_t previous_end = dir_end;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint8_t* e = dir.data() + lut::kDirectoryEntryBytes * i;
    std::size_t len = 0;
    while (len < lut::kTagBytes && e[len] != 0) ++len;
    lut::SectionInfo s;
    s.tag.assign(reinterpret_cast<const char*>(e), len);
    if (!valid_tag(s.tag) ||
        !std::all_of(e + len, e + lut::kTagBytes, [](std::uint8_t x) { return x == 0; }))
      throw fail("directory entry " + std::to_string(i) + ": invalid tag");
    const auto type = lut::load_le<std::uint32_t>(e + 16);
    if (type >= lut::kElementTypeCount) throw fail("section '" + s.tag + "': unknown element type");
    s.type = static_cast<ElementType>(type);
    s.offset = lut::load_le<std::uint64_t>(e + 24);
    s.size = lut::load_le<std::uint64_t>(e + 32);
    s.crc = lut::load_le<std::uint32_t>(e + 40);
    if (lut::load_le<std::uint32_t>(e + 20) != 0 || lut::load_le<std::uint32_t>(e + 44) != 0)
      throw fail("section '" + s.tag + "': reserved directory bytes are not zero");
    if (!tags.insert(s.tag).second) throw fail("section '" + s.tag + "' appears twice");
    if (s.offset % lut::kSectionAlignment != 0 || s.offset < previous_end)
      throw fail("section '" + s.tag + "' is misaligned or overlaps the previous one");
    if (s.offset > file_size || s.size > file_size - s.offset)
      throw fail("section '" + s.tag + "' extends past the end of the file (truncated)");
    if (s.size % lut::element_size(s.type) != 0)
      throw fail("section '" + s.tag + "': size is not a multiple of its element size");
    previous_end = s.offset + s.size;
    out.push_back(std::move(s));
  }
  if (previous_end != file_size) throw fail("unreferenced bytes after the last section");
  return out;
}

const lut::SectionInfo* find(const std::vector<lut::SectionInfo>& dir, const std::string& tag) {
  for (const auto& s : dir)
    if (s.tag == tag) return &s;
  return nullptr;
}

}  // namespace

SiteReader::~SiteReader() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<SiteReader> SiteReader::open(const std::string& path, std::size_t cache_tiles,
                                             bool verify_all_tiles) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw FormatError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw FormatError(path + ": cannot stat: " + std::strerror(errno));
  std::unique_ptr<SiteReader> r(new SiteReader());
  r->path_ = path;
  const auto dir =
      read_directory(fd.get(), static_cast<std::uint64_t>(st.st_size), path, r->minor_);
  auto fail = [&](const std::string& what) -> FormatError {
    return FormatError(path + ": " + what);
  };

  const lut::SectionInfo* site = find(dir, "SITE");
  if (site == nullptr)
    throw fail("not a site pack (no SITE section; a correction table is read with --lut)");
  const auto site_bytes = read_section(fd.get(), *site, path);
  ByteReader h(site_bytes, "SITE");
  if (h.get_string("marker") != kSiteMarker)
    throw fail("section 'SITE' does not start with the site marker");
  const auto version = h.get<std::uint32_t>("site version");
  if (version != kSiteVersion)
    throw fail("site version " + std::to_string(version) + " (this reader reads version " +
               std::to_string(kSiteVersion) + ")");
  SiteGrid& g = r->grid_;
  g.lat0_deg = h.get<double>("lat0");
  g.lon0_deg = h.get<double>("lon0");
  g.x0_m = h.get<double>("x0");
  g.y0_m = h.get<double>("y0");
  g.cell_m = h.get<double>("cell");
  g.nx = h.get<std::uint32_t>("nx");
  g.ny = h.get<std::uint32_t>("ny");
  g.tile_cells = h.get<std::uint32_t>("tile cells");
  g.sectors = h.get<std::uint32_t>("sectors");
  r->h_min_ = h.get<float>("height min");
  r->h_max_ = h.get<float>("height max");
  const auto n_names = h.get<std::uint32_t>("material count");
  if (n_names > kMaxMaterials) throw fail("material count " + std::to_string(n_names) + " > 254");
  for (std::uint32_t k = 0; k < n_names; ++k) r->names_.push_back(h.get_string("material name"));
  h.expect_end();
  check_grid(g, path);
  check_names(r->names_, path);
  if (!(r->h_min_ <= r->h_max_) || !std::isfinite(r->h_min_) || !std::isfinite(r->h_max_))
    throw fail("invalid height range");
  r->frame_ = LocalFrame(g.lat0_deg, g.lon0_deg);

  const std::size_t n_tiles = std::size_t{g.tiles_x()} * g.tiles_y();
  const lut::SectionInfo* bounds = find(dir, "TILE.BOUNDS");
  if (bounds == nullptr || bounds->type != ElementType::kF32 || bounds->size != 8 * n_tiles)
    throw fail("section 'TILE.BOUNDS' missing or not 2 f32 per tile");
  const auto bb = read_section(fd.get(), *bounds, path);
  ByteReader br(bb, "TILE.BOUNDS");
  r->bounds_ = br.get_array<float>(2 * n_tiles, "bounds");
  for (std::size_t k = 0; k < n_tiles; ++k) {
    const float lo = r->bounds_[2 * k], hi = r->bounds_[2 * k + 1];
    const bool empty = lo == std::numeric_limits<float>::infinity() && hi == -lo;
    if (!empty && !(lo >= r->h_min_ && lo <= hi && hi <= r->h_max_))
      throw fail("tile " + std::to_string(k) + ": height bounds outside the site's range");
  }
  const std::size_t want = tile_bytes(g);
  for (std::size_t k = 0; k < n_tiles; ++k) {
    const lut::SectionInfo* t = find(dir, tile_tag(k));
    if (t == nullptr) throw fail("missing section '" + tile_tag(k) + "'");
    if (t->type != ElementType::kBytes || t->size != want)
      throw fail("section '" + t->tag + "' is " + std::to_string(t->size) + " bytes, expected " +
                 std::to_string(want));
    r->tile_sections_.push_back(*t);
  }
  if (const auto* p = find(dir, "PROV")) {
    const auto b = read_section(fd.get(), *p, path);
    r->provenance_.assign(b.begin(), b.end());
  }
  if (const auto* p = find(dir, "CLASSES")) {
    const auto b = read_section(fd.get(), *p, path);
    r->classes_.assign(b.begin(), b.end());
  }
  if (const auto* p = find(dir, lut::kSignTag)) {
    if (p != &dir.back() || p->size != lut::kSignSectionBytes)
      throw fail("malformed SIGN section (not last, or not 80 bytes)");
    const auto b = read_section(fd.get(), *p, path);
    r->signed_ = true;
    r->key_id_hex_ = lut::hex_lower(std::span(b).subspan(8, lut::kKeyIdBytes));
  }
  r->directory_ = dir;
  r->fd_ = fd.release();
  r->cache_capacity_ = std::max<std::size_t>(cache_tiles, 2);
  if (verify_all_tiles)
    for (const auto& t : r->tile_sections_) (void)read_section(r->fd_, t, path);
  return r;
}

std::shared_ptr<Tile> SiteReader::read_tile(std::uint32_t ti, std::uint32_t tj) const {
  const SiteGrid& g = grid_;
  const auto& sec = tile_sections_[std::size_t{tj} * g.tiles_x() + ti];
  const auto b = read_section(fd_, sec, path_);
  ByteReader r(b, sec.tag);
  const std::size_t t = g.tile_cells, cells = t * t;
  auto tile = std::make_shared<Tile>();
  tile->ti = ti;
  tile->tj = tj;
  tile->height_m = r.get_array<float>((t + 1) * (t + 1), "heights");
  tile->normal_e = r.get_array<std::int16_t>(cells, "normal east");
  tile->normal_n = r.get_array<std::int16_t>(cells, "normal north");
  tile->sky_view = r.get_array<std::uint16_t>(cells, "sky view");
  tile->material = r.get_array<std::uint8_t>(cells, "material");
  tile->horizon = r.get_array<std::uint8_t>(cells * g.sectors, "horizon");
  r.expect_end();
  for (const std::uint8_t m : tile->material)
    if (m != kMaterialNone && m >= names_.size())
      throw FormatError(path_ + ": section '" + sec.tag + "': material index " + std::to_string(m) +
                        " without a name");
  return tile;
}

std::shared_ptr<const Tile> SiteReader::tile(std::uint32_t ti, std::uint32_t tj) const {
  const std::uint64_t key = std::uint64_t{tj} * grid_.tiles_x() + ti;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& e : cache_)
      if (e.key == key) {
        e.last_use = ++clock_;
        ++hits_;
        return e.tile;
      }
  }
  std::shared_ptr<const Tile> loaded = read_tile(ti, tj);  // outside the lock: I/O
  std::lock_guard<std::mutex> lock(mutex_);
  ++reads_;
  for (auto& e : cache_)
    if (e.key == key) return e.tile;  // another thread loaded it meanwhile
  if (cache_.size() < cache_capacity_) {
    cache_.push_back({key, ++clock_, loaded});
  } else {
    auto lru = std::min_element(cache_.begin(), cache_.end(), [](const Entry& a, const Entry& b) {
      return a.last_use < b.last_use;
    });
    *lru = {key, ++clock_, loaded};
  }
  return loaded;
}

CellAttributes SiteReader::cell(std::uint32_t i, std::uint32_t j) const {
  const std::uint32_t t = grid_.tile_cells;
  const auto tl = tile(i / t, j / t);
  const std::uint32_t li = i % t, lj = j % t;
  const std::size_t k = std::size_t{lj} * t + li;
  CellAttributes c;
  c.height_m = tl->height_m[height_index(t, li, lj)];
  const double e = decode_normal_component(tl->normal_e[k]);
  const double n = decode_normal_component(tl->normal_n[k]);
  const double u2 = 1.0 - e * e - n * n;
  // Guard: rounding can push e^2 + n^2 a hair above 1 for a vertical facet; keep the normal unit.
  const double u = u2 > 0.0 ? std::sqrt(u2) : 0.0;
  const double len = std::sqrt(e * e + n * n + u * u);
  c.normal_enu = {e / len, n / len, u / len};
  c.sky_view = decode_sky_view(tl->sky_view[k]);
  c.material = tl->material[k];
  c.sectors = grid_.sectors;
  std::copy_n(tl->horizon.begin() + static_cast<std::ptrdiff_t>(k * grid_.sectors), grid_.sectors,
              c.horizon.begin());
  return c;
}

void SiteReader::read_bytes(std::uint64_t offset, std::span<std::uint8_t> out) const {
  pread_exact(fd_, offset, out, path_, "bytes at offset " + std::to_string(offset));
}

std::uint64_t SiteReader::tile_reads() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reads_;
}

std::uint64_t SiteReader::cache_hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

std::vector<std::uint8_t> resolve_materials(const std::vector<std::string>& site_names,
                                            const std::vector<std::string>& table_names,
                                            const std::string& site_source,
                                            const std::string& table_source) {
  std::vector<std::uint8_t> out;
  std::string missing;
  for (const auto& n : site_names) {
    const auto it = std::find(table_names.begin(), table_names.end(), n);
    if (it == table_names.end() || it - table_names.begin() >= kMaterialNone) {
      missing += (missing.empty() ? "" : ", ") + n;
      out.push_back(kMaterialNone);
    } else {
      out.push_back(static_cast<std::uint8_t>(it - table_names.begin()));
    }
  }
  if (!missing.empty())
    throw FormatError(site_source + ": material(s) not in the table " + table_source + ": " +
                      missing);
  return out;
}

}  // namespace brdf::site
