#include "firmware/drivers/envi_sink.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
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

// Writes "key = {v0, v1, ...}" wrapped every kItemsPerHeaderLine items.
template <class F>
void put_list(std::FILE* f, const char* key, std::size_t n, F&& item) {
  std::fprintf(f, "%s = {", key);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) std::fputs(",", f);
    if (i % kItemsPerHeaderLine == 0 && n > kItemsPerHeaderLine)
      std::fputs("\n ", f);
    else if (i > 0)
      std::fputs(" ", f);
    item(f, i);
  }
  std::fputs("}\n", f);
}

}  // namespace

EnviSink::EnviSink(EnviSinkConfig config) : config_(std::move(config)) {}

EnviSink::~EnviSink() { close(); }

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
  if (::mkdir(config_.directory.c_str(), 0755) < 0 && errno != EEXIST) {
    const int err = errno;
    error_.set("envi sink: mkdir %s: %s (errno %d)", config_.directory.c_str(), std::strerror(err),
               err);
    return status_from_errno(err);
  }
  records_.clear();
  records_.reserve(config_.max_lines_per_file);
  markers_.clear();
  markers_.reserve(config_.max_markers_per_file);
  set_index_ = 0;
  lines_total_ = 0;
  finished_.clear();
  open_ = true;
  return open_set();
}

Status EnviSink::open_set() {
  char name[64];
  for (Product& p : products_) {
    std::snprintf(name, sizeof name, "_%04u_", set_index_);
    const std::string base = config_.directory + "/" + config_.prefix + name + p.spec.name;
    p.data_path = base + ".bil";
    p.header_path = base + ".hdr";
    p.fd = ::open(p.data_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (p.fd < 0) {
      const int err = errno;
      error_.set("envi sink: open %s: %s (errno %d)", p.data_path.c_str(), std::strerror(err), err);
      return status_from_errno(err);
    }
  }
  std::snprintf(name, sizeof name, "_%04u_lines.csv", set_index_);
  csv_path_ = config_.directory + "/" + config_.prefix + name;
  csv_fd_ = ::open(csv_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (csv_fd_ < 0) {
    const int err = errno;
    error_.set("envi sink: open %s: %s (errno %d)", csv_path_.c_str(), std::strerror(err), err);
    return status_from_errno(err);
  }
  records_.clear();
  markers_.clear();
  set_gap_lines_ = 0;
  set_open_ = true;
  if (const Status s = write_csv_row(kCsvColumns, std::strlen(kCsvColumns)); s != Status::kOk)
    return s;
  for (const Product& p : products_)
    if (const Status s = write_header(p, false); s != Status::kOk) return s;
  return Status::kOk;
}

Status EnviSink::close_set() {
  if (!set_open_) return Status::kOk;
  Status result = Status::kOk;
  FileSetInfo info;
  info.index = set_index_;
  info.lines = records_.size();
  info.gap_lines = set_gap_lines_;
  info.lines_csv = csv_path_;
  for (Product& p : products_) {
    if (p.fd >= 0 && ::close(p.fd) < 0 && result == Status::kOk) {
      const int err = errno;
      error_.set("envi sink: close %s: %s (errno %d)", p.data_path.c_str(), std::strerror(err),
                 err);
      result = status_from_errno(err);
    }
    p.fd = -1;
    if (const Status s = write_header(p, true); s != Status::kOk && result == Status::kOk)
      result = s;
    info.headers.push_back(p.header_path);
    info.data.push_back(p.data_path);
  }
  if (csv_fd_ >= 0) ::close(csv_fd_);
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

Status EnviSink::write_header(const Product& p, bool final_count) {
  const std::string tmp = p.header_path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) {
    const int err = errno;
    error_.set("envi sink: write %s: %s (errno %d)", tmp.c_str(), std::strerror(err), err);
    return status_from_errno(err);
  }
  const std::size_t lines = final_count ? records_.size() : 0;
  std::fprintf(f, "ENVI\n");
  std::fprintf(f, "description = {brdf-sensor %s [%s], file set %u of %s}\n",
               p.spec.description.c_str(), p.spec.units.c_str(), set_index_,
               config_.prefix.c_str());
  std::fprintf(f, "samples = %u\nlines = %zu\nbands = %u\n", layout_.samples, lines, p.spec.bands);
  std::fprintf(f, "header offset = 0\nfile type = ENVI Standard\ndata type = %d\n",
               static_cast<int>(p.spec.type));
  std::fprintf(f, "interleave = bil\nbyte order = 0\n");
  std::fprintf(f, "product units = {%s}\n", p.spec.units.c_str());
  if (p.spec.spectral) {
    std::fprintf(f, "wavelength units = Micrometers\n");
    put_list(f, "wavelength", layout_.wavelength_um.size(), [&](std::FILE* o, std::size_t i) {
      std::fprintf(o, "%.6f", layout_.wavelength_um[i]);
    });
    put_list(f, "fwhm", layout_.fwhm_um.size(),
             [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%.6f", layout_.fwhm_um[i]); });
    put_list(f, "band names", p.spec.bands, [&](std::FILE* o, std::size_t i) {
      std::fprintf(o, "%s %.4f um", p.spec.name.c_str(), layout_.wavelength_um[i]);
    });
  } else {
    put_list(f, "band names", p.spec.bands, [&](std::FILE* o, std::size_t i) {
      if (i < p.spec.band_names.size())
        std::fputs(p.spec.band_names[i].c_str(), o);
      else
        std::fprintf(o, "%s %zu", p.spec.name.c_str(), i + 1);
    });
  }
  for (const auto& [key, value] : layout_.header_fields)
    std::fprintf(f, "%s = %s\n", key.c_str(), value.c_str());
  put_list(f, "frame sequence", lines, [&](std::FILE* o, std::size_t i) {
    std::fprintf(o, "%llu", static_cast<unsigned long long>(records_[i].sequence));
  });
  put_list(f, "line time utc", lines,
           [&](std::FILE* o, std::size_t i) { std::fprintf(o, "%.17g", records_[i].t_utc_s); });
  put_list(f, "time quality", lines, [&](std::FILE* o, std::size_t i) {
    std::fprintf(o, "%d", static_cast<int>(records_[i].time_quality));
  });
  std::fputs("gaps = {", f);
  std::size_t written = 0;
  for (const Marker& m : markers_) {
    if (m.kind != MarkerKind::kGap) continue;
    std::fprintf(f, "%s%llu-%llu", written == 0 ? "" : ", ",
                 static_cast<unsigned long long>(m.first), static_cast<unsigned long long>(m.last));
    ++written;
  }
  std::fputs("}\n", f);
  std::fprintf(f, "gap lines = %llu\n", static_cast<unsigned long long>(set_gap_lines_));
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    const int err = errno;
    error_.set("envi sink: write %s: %s (errno %d)", tmp.c_str(), std::strerror(err), err);
    return status_from_errno(err);
  }
  if (std::rename(tmp.c_str(), p.header_path.c_str()) != 0) {
    const int err = errno;
    error_.set("envi sink: rename %s: %s (errno %d)", tmp.c_str(), std::strerror(err), err);
    return status_from_errno(err);
  }
  return Status::kOk;
}

Status EnviSink::write_all(int fd, const void* data, std::size_t bytes, const char* path) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      error_.set("envi sink: write %s: %s (errno %d)", path, std::strerror(err), err);
      return status_from_errno(err);
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return Status::kOk;
}

Status EnviSink::write_csv_row(const char* row, std::size_t n) {
  return write_all(csv_fd_, row, n, csv_path_.c_str());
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
  if (markers_.size() < markers_.capacity())
    markers_.push_back(marker);
  else
    ++markers_dropped_;  // still in the CSV; the header list is bounded
  if (marker.kind == MarkerKind::kGap) set_gap_lines_ += marker.last - marker.first + 1;
  format_marker_row(marker);
  return write_csv_row(row_, row_len_);
}

Status EnviSink::write_line(const LineRecord& record, std::span<const void* const> data) {
  if (!open_ || !set_open_) return Status::kStopped;
  if (data.size() != products_.size()) {
    error_.set("envi sink: %zu product lines given, layout has %zu", data.size(), products_.size());
    return Status::kInvalid;
  }
  if (!records_.empty()) {
    const bool full = records_.size() >= config_.max_lines_per_file;
    const bool big = (records_.size() + 1) * set_line_bytes_ > config_.rotate_bytes;
    const bool old = record.t_utc_s - records_.front().t_utc_s >= config_.rotate_seconds;
    if (full || big || old) {
      if (const Status s = close_set(); s != Status::kOk) return s;
      if (const Status s = open_set(); s != Status::kOk) return s;
    }
  }
  const auto offset = static_cast<off_t>(records_.size());
  for (std::size_t i = 0; i < products_.size(); ++i) {
    const Product& p = products_[i];
    const Status s = write_all(p.fd, data[i], p.line_bytes, p.data_path.c_str());
    if (s != Status::kOk) {
      ++write_errors_;
      // Keep every file a whole number of lines: cut back what this line wrote.
      for (std::size_t j = 0; j <= i; ++j) {
        const off_t keep = offset * static_cast<off_t>(products_[j].line_bytes);
        if (::ftruncate(products_[j].fd, keep) == 0) ::lseek(products_[j].fd, keep, SEEK_SET);
      }
      return s;
    }
  }
  records_.push_back(record);
  ++lines_total_;
  format_line_row(record);
  return write_csv_row(row_, row_len_);
}

}  // namespace brdf::fw
