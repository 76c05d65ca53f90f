#include "firmware/drivers/envi_sink.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <chrono>
#include <cstdio>
#include <cstring>

namespace brdf::fw {
namespace {

constexpr int kItemsPerHeaderLine = 16;

const char* kCsvColumns =
    "kind,sequence,last,count,reasons,t_utc_s,time_quality,drift_ppm,since_pps_s,trigger,nav_"
    "quality,"
    "lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg,sun_zenith_deg,sun_azimuth_deg,"
    "masked_pixels,lut_generation\n";

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Appends printf output to `s` (open and rotation only: it allocates).
__attribute__((format(printf, 2, 3))) void append(std::string& s, const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  s += buf;
}

// printf into out[n..capacity), advancing n (never past capacity - 1); no allocation.
__attribute__((format(printf, 4, 5))) void put_text(char* out, std::size_t capacity, std::size_t& n,
                                                    const char* fmt, ...) {
  if (n + 1 >= capacity) return;
  va_list args;
  va_start(args, fmt);
  const int k = std::vsnprintf(out + n, capacity - n, fmt, args);
  va_end(args);
  if (k > 0) n = std::min(capacity - 1, n + static_cast<std::size_t>(k));
}

// "key = {v0, v1, ...}" wrapped every kItemsPerHeaderLine items.
template <class F>
void put_list(std::string& s, const char* key, std::size_t n, F&& item) {
  append(s, "%s = {", key);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) s += ",";
    if (i % kItemsPerHeaderLine == 0 && n > kItemsPerHeaderLine)
      s += "\n ";
    else if (i > 0)
      s += " ";
    item(s, i);
  }
  s += "}\n";
}

// The value of "key = value" in header text (first occurrence at a line start), or -1.
long long header_number(const std::string& text, const char* key) {
  const std::string k = std::string(key) + " = ";
  std::size_t at = 0;
  for (;;) {
    at = text.find(k, at);
    if (at == std::string::npos) return -1;
    if (at == 0 || text[at - 1] == '\n') break;
    ++at;
  }
  return std::strtoll(text.c_str() + at + k.size(), nullptr, 10);
}

// Reads a whole open file (recovery only).
bool read_all(FileIo& io, int fd, std::string& out) {
  const off_t n = io.size(fd);
  if (n < 0) return false;
  out.assign(static_cast<std::size_t>(n), '\0');
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t r = io.pread(fd, out.data() + got, out.size() - got, static_cast<off_t>(got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

}  // namespace

EnviSink::EnviSink(EnviSinkConfig config)
    : config_(std::move(config)), io_(config_.io != nullptr ? *config_.io : posix_file_io()) {}

EnviSink::~EnviSink() { close(); }

Status EnviSink::io_error(const char* op, const std::string& path, int err) {
  error_.set("envi sink: %s %s: %s (errno %d)", op, path.c_str(), std::strerror(err), err);
  return status_from_errno(err);
}

Status EnviSink::open(const SinkLayout& layout) {
  if (open_) close();
  error_.clear();
  if (layout.samples == 0 || layout.products.empty()) {
    error_.set("envi sink: layout has %u samples and %zu products", layout.samples,
               layout.products.size());
    return Status::kInvalid;
  }
  if (layout.fwhm_um.size() != layout.wavelength_um.size()) {
    error_.set("envi sink: %zu wavelengths but %zu fwhm", layout.wavelength_um.size(),
               layout.fwhm_um.size());
    return Status::kInvalid;
  }
  layout_ = layout;
  products_.clear();
  set_line_bytes_ = 0;
  for (const ProductSpec& spec : layout_.products) {
    if (spec.spectral && spec.bands != layout_.wavelength_um.size()) {
      error_.set("envi sink: spectral product '%s' has %u bands, the sensor %zu", spec.name.c_str(),
                 spec.bands, layout_.wavelength_um.size());
      return Status::kInvalid;
    }
    Product p;
    p.spec = spec;
    p.line_bytes = std::size_t{layout_.samples} * spec.bands * envi_type_size(spec.type);
    set_line_bytes_ += p.line_bytes;
    products_.push_back(std::move(p));
  }
  if (io_.mkdir(config_.directory.c_str(), 0755) < 0 && errno != EEXIST)
    return io_error("mkdir", config_.directory, errno);
  recovery_note_.clear();
  bool found = false;
  const std::uint32_t highest = highest_index_on_disk(found);
  if (found) recover_set(highest);
  set_index_ = found ? highest + 1 : 0;
  lines_total_ = 0;
  finished_.clear();
  events_ = SinkEvents{};
  low_space_ = false;
  open_ = true;
  return open_set();
}

std::uint32_t EnviSink::highest_index_on_disk(bool& found) {
  found = false;
  std::vector<std::string> names;
  if (io_.list(config_.directory.c_str(), names) < 0) return 0;
  const std::string head = config_.prefix + "_";
  std::uint32_t best = 0;
  for (const std::string& n : names) {
    if (n.compare(0, head.size(), head) != 0) continue;
    std::size_t i = head.size(), digits = 0;
    std::uint64_t v = 0;
    while (i < n.size() && n[i] >= '0' && n[i] <= '9' && digits < 9) {
      v = v * 10 + static_cast<std::uint64_t>(n[i] - '0');
      ++i;
      ++digits;
    }
    if (digits < 4 || i >= n.size() || n[i] != '_') continue;
    if (!found || v > best) best = static_cast<std::uint32_t>(v);
    found = true;
  }
  return best;
}

void EnviSink::recover_set(std::uint32_t index) {
  char tag[32];
  std::snprintf(tag, sizeof tag, "_%04u_", index);
  const std::string dir = config_.directory + "/";
  const std::string base = config_.prefix + tag;
  std::vector<std::string> names;
  if (io_.list(config_.directory.c_str(), names) < 0) return;
  struct Part {
    std::string header_path, data_path, header_text;
    std::uint64_t line_bytes = 0;
    long long header_lines = 0;
    std::uint64_t data_size = 0;
  };
  std::vector<Part> parts;
  for (const std::string& n : names) {
    if (n.compare(0, base.size(), base) != 0 || n.size() < 4 ||
        n.compare(n.size() - 4, 4, ".hdr") != 0)
      continue;
    Part p;
    p.header_path = dir + n;
    p.data_path = dir + n.substr(0, n.size() - 4) + ".bil";
    const int hfd = io_.open(p.header_path.c_str(), O_RDONLY, 0);
    if (hfd < 0) continue;
    const bool ok = read_all(io_, hfd, p.header_text);
    io_.close(hfd);
    if (!ok) continue;
    const long long samples = header_number(p.header_text, "samples");
    const long long bands = header_number(p.header_text, "bands");
    const long long type = header_number(p.header_text, "data type");
    p.header_lines = header_number(p.header_text, "lines");
    const std::size_t ts = envi_type_size(static_cast<EnviType>(type));
    if (samples <= 0 || bands <= 0 || ts == 0 || p.header_lines < 0) continue;
    p.line_bytes = static_cast<std::uint64_t>(samples) * static_cast<std::uint64_t>(bands) * ts;
    const int dfd = io_.open(p.data_path.c_str(), O_RDONLY, 0);
    if (dfd < 0) continue;
    const off_t size = io_.size(dfd);
    io_.close(dfd);
    p.data_size = size < 0 ? 0 : static_cast<std::uint64_t>(size);
    parts.push_back(std::move(p));
  }
  // The CSV: whole rows only, and the offsets where line rows start.
  const std::string csv_path = dir + base + "lines.csv";
  std::string csv;
  const int cfd = io_.open(csv_path.c_str(), O_RDONLY, 0);
  const bool have_csv = cfd >= 0 && read_all(io_, cfd, csv);
  if (cfd >= 0) io_.close(cfd);
  const std::size_t whole = have_csv ? csv.rfind('\n') + 1 : 0;  // npos + 1 == 0
  std::vector<std::size_t> line_rows;
  for (std::size_t at = 0; at < whole;) {
    const std::size_t end = csv.find('\n', at);
    if (csv.compare(at, 5, "line,") == 0) line_rows.push_back(at);
    at = end + 1;
  }
  std::uint64_t keep = line_rows.size();
  for (const Part& p : parts) keep = std::min(keep, p.data_size / p.line_bytes);
  bool consistent = !have_csv || whole == csv.size();
  for (const Part& p : parts)
    consistent = consistent && p.data_size == keep * p.line_bytes &&
                 static_cast<std::uint64_t>(p.header_lines) == keep;
  if (keep < line_rows.size()) consistent = false;
  if (consistent) return;
  // Cut everything to `keep` lines and say so in every header.
  std::uint64_t cut = 0;
  if (have_csv) {
    const std::size_t csv_keep = keep < line_rows.size() ? line_rows[keep] : whole;
    cut += csv.size() - csv_keep;
    const int fd = io_.open(csv_path.c_str(), O_WRONLY, 0);
    if (fd >= 0) {
      io_.ftruncate(fd, static_cast<off_t>(csv_keep));
      io_.fdatasync(fd);
      io_.close(fd);
    }
  }
  for (Part& p : parts) {
    const std::uint64_t bytes = keep * p.line_bytes;
    cut += p.data_size - std::min(p.data_size, bytes);
    const int fd = io_.open(p.data_path.c_str(), O_WRONLY, 0);
    if (fd >= 0) {
      io_.ftruncate(fd, static_cast<off_t>(std::min(p.data_size, bytes)));
      io_.fdatasync(fd);
      io_.close(fd);
    }
    // Replace the "lines = " line.
    std::string& t = p.header_text;
    const std::size_t at = t.find("\nlines = ");
    if (at == std::string::npos) continue;
    const std::size_t end = t.find('\n', at + 1);
    t.replace(at + 1, end - at - 1, "lines = " + std::to_string(keep));
    const std::string tmp = p.header_path + ".tmp";
    const int hfd = io_.open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (hfd < 0) continue;
    const bool ok = io_.write(hfd, t.data(), t.size()) == static_cast<ssize_t>(t.size()) &&
                    io_.fdatasync(hfd) == 0;
    io_.close(hfd);
    if (ok) io_.rename(tmp.c_str(), p.header_path.c_str());
  }
  io_.fsync_dir(config_.directory.c_str());
  ++stats_.recovered_sets;
  stats_.recovered_cut_bytes += cut;
  char note[256];
  std::snprintf(note, sizeof note,
                "set %s%04u was left open (a crash): kept %llu whole lines, cut %llu bytes",
                config_.prefix.c_str(), index, static_cast<unsigned long long>(keep),
                static_cast<unsigned long long>(cut));
  recovery_note_ = note;
}

void EnviSink::prepare_header_head(Product& p) {
  std::string& s = p.header_head;
  s.clear();
  s += "ENVI\n";
  append(s, "description = {brdf-sensor %s [%s], file set %u of %s}\n", p.spec.description.c_str(),
         p.spec.units.c_str(), set_index_, config_.prefix.c_str());
  append(s, "samples = %u\nbands = %u\n", layout_.samples, p.spec.bands);
  append(s, "header offset = 0\nfile type = ENVI Standard\ndata type = %d\n",
         static_cast<int>(p.spec.type));
  s += "interleave = bil\nbyte order = 0\n";
  append(s, "product units = {%s}\n", p.spec.units.c_str());
  if (p.spec.spectral) {
    s += "wavelength units = Micrometers\n";
    put_list(s, "wavelength", layout_.wavelength_um.size(),
             [&](std::string& o, std::size_t i) { append(o, "%.6f", layout_.wavelength_um[i]); });
    put_list(s, "fwhm", layout_.fwhm_um.size(),
             [&](std::string& o, std::size_t i) { append(o, "%.6f", layout_.fwhm_um[i]); });
    put_list(s, "band names", p.spec.bands, [&](std::string& o, std::size_t i) {
      append(o, "%s %.4f um", p.spec.name.c_str(), layout_.wavelength_um[i]);
    });
  } else {
    put_list(s, "band names", p.spec.bands, [&](std::string& o, std::size_t i) {
      if (i < p.spec.band_names.size())
        o += p.spec.band_names[i];
      else
        append(o, "%s %zu", p.spec.name.c_str(), i + 1);
    });
  }
  for (const auto& [key, value] : layout_.header_fields) s += key + " = " + value + "\n";
  append(s, "lines csv = {%s}\n", csv_path_.substr(csv_path_.rfind('/') + 1).c_str());
}

std::size_t EnviSink::format_header_tail(char* out, std::size_t capacity) const {
  std::size_t n = 0;
  put_text(out, capacity, n, "lines = %llu\ngaps = {",
           static_cast<unsigned long long>(synced_lines_));
  for (std::size_t i = 0; i < synced_gaps_.listed_count; ++i)
    put_text(out, capacity, n, "%s%llu-%llu", i == 0 ? "" : ", ",
             static_cast<unsigned long long>(synced_gaps_.listed[i][0]),
             static_cast<unsigned long long>(synced_gaps_.listed[i][1]));
  put_text(out, capacity, n, "}\ngap count = %llu\ngap lines = %llu\n",
           static_cast<unsigned long long>(synced_gaps_.count),
           static_cast<unsigned long long>(synced_gaps_.lines));
  return n;
}

Status EnviSink::open_set() {
  char name[64];
  std::snprintf(name, sizeof name, "_%04u_lines.csv", set_index_);
  // The next free index: every file of a set is created with O_EXCL (never an earlier one's).
  for (int attempt = 0;; ++attempt) {
    std::snprintf(name, sizeof name, "_%04u_lines.csv", set_index_);
    csv_path_ = config_.directory + "/" + config_.prefix + name;
    csv_fd_ = io_.open(csv_path_.c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
    if (csv_fd_ >= 0) break;
    if (errno != EEXIST || attempt >= 1000) return io_error("open", csv_path_, errno);
    ++set_index_;
  }
  for (Product& p : products_) {
    std::snprintf(name, sizeof name, "_%04u_", set_index_);
    const std::string base = config_.directory + "/" + config_.prefix + name + p.spec.name;
    p.data_path = base + ".bil";
    p.header_path = base + ".hdr";
    p.header_tmp = p.header_path + ".tmp";
    prepare_header_head(p);
  }
  lines_ = synced_lines_ = 0;
  csv_offset_ = synced_csv_offset_ = 0;
  covered_any_ = false;
  markers_since_sync_ = 0;
  gaps_ = synced_gaps_ = GapState{};
  lines_at_last_sync_ = 0;
  first_t_utc_s_ = last_sync_t_utc_s_ = 0;
  set_open_ = true;
  int err = 0;
  const std::size_t n = std::strlen(kCsvColumns);
  if (const Status s = write_exact(csv_fd_, kCsvColumns, n, 0, csv_path_.c_str(), err);
      s != Status::kOk)
    return s;
  csv_offset_ = static_cast<off_t>(n);
  // Headers (lines = 0) before the data files: a data file on disk always has its header.
  for (const Product& p : products_)
    if (const Status s = rewrite_header(p); s != Status::kOk) return s;
  for (Product& p : products_) {
    p.fd = io_.open(p.data_path.c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
    if (p.fd < 0) return io_error("open", p.data_path, errno);
  }
  return sync_set();
}

Status EnviSink::rewrite_header(const Product& p) {
  const std::int64_t t0 = now_ns();
  const std::size_t tail = format_header_tail(tail_, sizeof tail_);
  const int fd = io_.open(p.header_tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    ++stats_.header_errors;
    return io_error("open", p.header_tmp, errno);
  }
  int err = 0;
  Status s =
      write_exact(fd, p.header_head.data(), p.header_head.size(), 0, p.header_tmp.c_str(), err);
  if (s == Status::kOk)
    s = write_exact(fd, tail_, tail, static_cast<off_t>(p.header_head.size()), p.header_tmp.c_str(),
                    err);
  if (s == Status::kOk && io_.fdatasync(fd) < 0) s = io_error("fdatasync", p.header_tmp, errno);
  io_.close(fd);
  if (s == Status::kOk && io_.rename(p.header_tmp.c_str(), p.header_path.c_str()) < 0)
    s = io_error("rename", p.header_tmp, errno);
  if (s != Status::kOk) {
    ++stats_.header_errors;
    return s;
  }
  const std::int64_t dt = now_ns() - t0;
  ++stats_.header_rewrites;
  stats_.header_rewrite_ns_total += dt;
  stats_.header_rewrite_ns_max = std::max(stats_.header_rewrite_ns_max, dt);
  return Status::kOk;
}

Status EnviSink::sync_set() {
  if (!set_open_) return Status::kOk;
  const std::int64_t t0 = now_ns();
  for (const Product& p : products_)
    if (p.fd >= 0 && io_.fdatasync(p.fd) < 0) {
      io_error("fdatasync", p.data_path, errno);
      return lose_unsynced();
    }
  if (io_.fdatasync(csv_fd_) < 0) {
    io_error("fdatasync", csv_path_, errno);
    return lose_unsynced();
  }
  synced_lines_ = lines_;
  synced_csv_offset_ = csv_offset_;
  synced_covered_next_ = covered_next_;
  synced_gaps_ = gaps_;
  markers_since_sync_ = 0;
  lines_at_last_sync_ = lines_;
  ++stats_.syncs;
  // Headers: a failed rewrite leaves the previous one, which still describes durable data.
  Status result = Status::kOk;
  for (const Product& p : products_)
    if (const Status s = rewrite_header(p); s != Status::kOk && result == Status::kOk) result = s;
  if (io_.fsync_dir(config_.directory.c_str()) < 0) {
    ++stats_.header_errors;
    io_error("fsync", config_.directory, errno);
  }
  if (config_.low_space_bytes > 0) {
    SpaceInfo space;
    if (io_.statvfs(config_.directory.c_str(), space) == 0) {
      const bool low = space.free_bytes < config_.low_space_bytes;
      if (low && !low_space_) {
        events_.low_space = true;
        events_.free_bytes = space.free_bytes;
        ++stats_.low_space_alarms;
      }
      low_space_ = low;
    }
  }
  stats_.sync_ns_max = std::max(stats_.sync_ns_max, now_ns() - t0);
  (void)result;  // header errors are counted; the data are durable
  return Status::kOk;
}

// The write-back failed: what was written since the last good sync may be gone. Every file is
// cut back to that sync and the loss is reported; then the cut is made durable.
Status EnviSink::lose_unsynced() {
  ++stats_.sync_failures;
  char saved[ErrorText::kCapacity];
  std::memcpy(saved, error_.c_str(), sizeof saved);
  const std::uint64_t lost = lines_ - synced_lines_;
  if (covered_next_ > synced_covered_next_) {
    if (!events_.lost) {
      events_.lost = true;
      events_.lost_first = synced_covered_next_;
      events_.lost_last = covered_next_ - 1;
    }
    events_.lost_first = std::min(events_.lost_first, synced_covered_next_);
    events_.lost_last = std::max(events_.lost_last, covered_next_ - 1);
  }
  events_.lost_lines += lost;
  events_.lost_markers += markers_since_sync_;
  stats_.lines_sync_lost += lost;
  lines_total_ -= lost;
  lines_ = synced_lines_;
  csv_offset_ = synced_csv_offset_;
  covered_next_ = synced_covered_next_;
  gaps_ = synced_gaps_;
  markers_since_sync_ = 0;
  Status result = Status::kOk;
  for (const Product& p : products_) {
    if (p.fd < 0) continue;
    if (io_.ftruncate(p.fd, static_cast<off_t>(synced_lines_ * p.line_bytes)) < 0 ||
        io_.fdatasync(p.fd) < 0)
      result = status_from_errno(errno);
  }
  if (io_.ftruncate(csv_fd_, synced_csv_offset_) < 0 || io_.fdatasync(csv_fd_) < 0)
    result = status_from_errno(errno);
  error_.set("%s", saved);
  return result == Status::kOk ? Status::kOk : Status::kIoError;
}

Status EnviSink::sync() {
  if (!open_ || !set_open_) return Status::kOk;
  return sync_set();
}

SinkEvents EnviSink::take_events() {
  const SinkEvents e = events_;
  events_ = SinkEvents{};
  return e;
}

Status EnviSink::close_set() {
  if (!set_open_) return Status::kOk;
  Status result = sync_set();
  FileSetInfo info;
  info.index = set_index_;
  info.lines = lines_;
  info.gap_lines = gaps_.lines;
  info.lines_csv = csv_path_;
  for (Product& p : products_) {
    if (p.fd >= 0 && io_.close(p.fd) < 0 && result == Status::kOk)
      result = io_error("close", p.data_path, errno);
    p.fd = -1;
    info.headers.push_back(p.header_path);
    info.data.push_back(p.data_path);
  }
  if (csv_fd_ >= 0) io_.close(csv_fd_);
  csv_fd_ = -1;
  finished_.push_back(std::move(info));
  set_open_ = false;
  ++set_index_;
  return result;
}

Status EnviSink::close() {
  if (!open_) return Status::kOk;
  const Status s = close_set();
  open_ = false;
  return s;
}

Status EnviSink::write_exact(int fd, const void* data, std::size_t bytes, off_t offset,
                             const char* path, int& err) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (bytes > 0) {
    const ssize_t n = io_.pwrite(fd, p, bytes, offset);
    if (n < 0) {
      err = errno;
      if (err == EINTR) continue;
      error_.set("envi sink: write %s: %s (errno %d)", path, std::strerror(err), err);
      return status_from_errno(err);
    }
    p += n;
    offset += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return Status::kOk;
}

void EnviSink::format_line_row(const LineRecord& r) {
  const int n = std::snprintf(
      row_, sizeof row_,
      "line,%llu,,,,%.17g,%s,%.3f,%.3f,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.9g,%.9g,%u,%u\n",
      static_cast<unsigned long long>(r.sequence), r.t_utc_s, time_quality_name(r.time_quality),
      static_cast<double>(r.drift_ppm), static_cast<double>(r.since_pps_s),
      r.trigger_matched ? 1 : 0, nav_quality_name(r.nav_quality), r.lat_deg, r.lon_deg, r.height_m,
      static_cast<double>(r.roll_deg), static_cast<double>(r.pitch_deg),
      static_cast<double>(r.yaw_deg), static_cast<double>(r.sun_zenith_deg),
      static_cast<double>(r.sun_azimuth_deg), r.masked_pixels, r.lut_generation);
  row_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof row_ - 1);
}

void EnviSink::format_marker_row(const Marker& m) {
  const int n = std::snprintf(row_, sizeof row_, "%s,%llu,%llu,%llu,%u,%.6f,,,,,,,,,,,,,,,\n",
                              marker_kind_name(m.kind), static_cast<unsigned long long>(m.first),
                              static_cast<unsigned long long>(m.last),
                              static_cast<unsigned long long>(m.count), m.reasons, m.t_utc_s);
  row_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof row_ - 1);
}

Status EnviSink::write_marker(const Marker& marker) {
  if (!open_ || !set_open_) return Status::kStopped;
  format_marker_row(marker);
  int err = 0;
  if (const Status s = write_exact(csv_fd_, row_, row_len_, csv_offset_, csv_path_.c_str(), err);
      s != Status::kOk) {
    ++write_errors_;
    io_.ftruncate(csv_fd_, csv_offset_);  // no partial row
    return s;
  }
  csv_offset_ += static_cast<off_t>(row_len_);
  if (marker.kind == MarkerKind::kGap) {
    if (gaps_.listed_count < kHeaderGaps) {
      gaps_.listed[gaps_.listed_count][0] = marker.first;
      gaps_.listed[gaps_.listed_count][1] = marker.last;
      ++gaps_.listed_count;
    }
    ++gaps_.count;
    gaps_.lines += marker.last - marker.first + 1;
    covered_next_ = std::max(covered_next_, marker.last + 1);
  } else {
    ++markers_since_sync_;
  }
  return Status::kOk;
}

Status EnviSink::write_line(const LineRecord& record, std::span<const void* const> data) {
  if (!open_ || !set_open_) return Status::kStopped;
  if (data.size() != products_.size()) {
    error_.set("envi sink: %zu product lines given, layout has %zu", data.size(), products_.size());
    return Status::kInvalid;
  }
  if (lines_ > 0) {
    const bool full = lines_ >= config_.max_lines_per_file;
    const bool big = (lines_ + 1) * set_line_bytes_ > config_.rotate_bytes;
    const bool old = record.t_utc_s - first_t_utc_s_ >= config_.rotate_seconds;
    if (full || big || old) {
      if (const Status s = close_set(); s != Status::kOk) return s;
      if (const Status s = open_set(); s != Status::kOk) return s;
    }
  }
  const std::uint64_t at = lines_;
  int err = 0;
  Status s = Status::kOk;
  std::size_t written = 0;
  for (; written < products_.size() && s == Status::kOk; ++written) {
    const Product& p = products_[written];
    s = write_exact(p.fd, data[written], p.line_bytes, static_cast<off_t>(at * p.line_bytes),
                    p.data_path.c_str(), err);
  }
  if (s == Status::kOk) {
    format_line_row(record);
    s = write_exact(csv_fd_, row_, row_len_, csv_offset_, csv_path_.c_str(), err);
  }
  if (s != Status::kOk) {
    ++write_errors_;
    // Every file back to the last whole line (a partial CSV row included).
    for (std::size_t j = 0; j < written; ++j)
      io_.ftruncate(products_[j].fd, static_cast<off_t>(at * products_[j].line_bytes));
    io_.ftruncate(csv_fd_, csv_offset_);
    if (err == EIO) {
      // The disk itself failed: what the page cache holds since the last sync is suspect.
      char saved[ErrorText::kCapacity];
      std::memcpy(saved, error_.c_str(), sizeof saved);
      lose_unsynced();
      error_.set("%s", saved);
    }
    return s;
  }
  csv_offset_ += static_cast<off_t>(row_len_);
  if (lines_ == 0) first_t_utc_s_ = last_sync_t_utc_s_ = record.t_utc_s;
  ++lines_;
  ++lines_total_;
  covered_next_ = std::max(covered_next_, record.sequence + 1);
  const bool due = record.t_utc_s - last_sync_t_utc_s_ >= config_.sync_seconds ||
                   lines_ - lines_at_last_sync_ >= config_.sync_max_lines;
  if (due) {
    last_sync_t_utc_s_ = record.t_utc_s;
    sync_set();  // a failure is reported through take_events(); this line was accepted
  }
  return Status::kOk;
}

}  // namespace brdf::fw
