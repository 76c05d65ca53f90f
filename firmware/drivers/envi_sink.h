#pragma once
// ENVI BIL writer (the format GDAL's ENVI driver and Spectral Python read).
//
// A flight is written as numbered file sets, each holding for every product
//   DIR/PREFIX_NNNN_PRODUCT.bil   raw samples, band-interleaved-by-line, little-endian
//   DIR/PREFIX_NNNN_PRODUCT.hdr   ENVI header
// and one DIR/PREFIX_NNNN_lines.csv with a row per line (frame sequence, UTC, time quality,
// navigation, sun) and a row per marker (gap, timeout, PPS loss, table swap) in stream order.
// Time, position and attitude are printed round-trip exact (%.17g; the float attitude as the
// double it is promoted to), so a replay reads back the very values the geometry was computed
// from; the sun angles (informative) to float precision (%.9g).
// A set is closed and the next one opened when the next line would take it past rotate_bytes
// (all products together), past rotate_seconds of line time, or past max_lines_per_file.
//
// Header fields beyond the standard ones (samples, lines, bands, header offset, file type,
// data type, interleave, byte order, wavelength units, wavelength, fwhm, band names):
//   frame sequence = {...}    the frame sequence number of each line, in file order
//   line time utc = {...}     each line's exposure time, POSIX seconds (%.17g: exact)
//   time quality = {...}      0 PPS locked, 1 holdover, 2 free-running (per line)
//   gaps = {a-b, ...}         missing frame ranges inside or just before this set
//   gap lines = N             frames missing in those ranges
//   product units = {...}     units of the samples
// Lists are wrapped over several lines (readers join a braced value across lines).
// The header is written when a set opens (lines = 0) and rewritten through a temporary file
// and rename when it closes, so a reader never sees a half-written header. A write error
// truncates the files back to the last whole line and is reported; the set stays consistent.
//
// No allocation per line: per-line metadata goes into arrays reserved for max_lines_per_file
// lines, rows of the CSV are formatted into a fixed buffer. Rotation allocates (file names).
#include <string>
#include <vector>

#include "firmware/drivers/error_text.h"
#include "firmware/drivers/sink.h"

namespace brdf::fw {

struct EnviSinkConfig {
  std::string directory = ".";
  std::string prefix = "flight";
  std::uint64_t rotate_bytes = std::uint64_t{4} << 30;  // per file set
  double rotate_seconds = 600.0;
  std::uint32_t max_lines_per_file = 65536;
  std::uint32_t max_markers_per_file = 4096;
};

struct FileSetInfo {
  std::uint32_t index = 0;
  std::string lines_csv;
  std::vector<std::string> headers;  // one per product, in layout order
  std::vector<std::string> data;
  std::uint64_t lines = 0;
  std::uint64_t gap_lines = 0;
};

class EnviSink final : public Sink {
 public:
  explicit EnviSink(EnviSinkConfig config);
  ~EnviSink() override;
  EnviSink(const EnviSink&) = delete;
  EnviSink& operator=(const EnviSink&) = delete;

  Status open(const SinkLayout& layout) override;
  Status write_marker(const Marker& marker) override;
  Status write_line(const LineRecord& record, std::span<const void* const> data) override;
  Status close() override;
  const char* last_error() const override { return error_.c_str(); }

  // Closed file sets, in order (the current one is added when it closes).
  const std::vector<FileSetInfo>& file_sets() const { return finished_; }
  std::uint64_t lines_written() const { return lines_total_; }
  std::uint64_t write_errors() const { return write_errors_; }
  std::uint64_t markers_dropped() const { return markers_dropped_; }

 private:
  struct Product {
    ProductSpec spec;
    std::size_t line_bytes = 0;
    int fd = -1;
    std::string data_path;
    std::string header_path;
  };

  Status open_set();
  Status close_set();
  Status write_header(const Product& p, bool final_count);
  Status write_all(int fd, const void* data, std::size_t bytes, const char* path);
  Status write_csv_row(const char* row, std::size_t n);
  void format_line_row(const LineRecord& r);
  void format_marker_row(const Marker& m);

  EnviSinkConfig config_;
  SinkLayout layout_;
  std::vector<Product> products_;
  std::size_t set_line_bytes_ = 0;
  bool open_ = false;
  bool set_open_ = false;
  std::uint32_t set_index_ = 0;
  int csv_fd_ = -1;
  std::string csv_path_;
  std::vector<LineRecord> records_;  // this set's lines (reserved)
  std::vector<Marker> markers_;      // this set's gap markers (reserved)
  std::uint64_t set_gap_lines_ = 0;
  std::vector<FileSetInfo> finished_;
  std::uint64_t lines_total_ = 0;
  std::uint64_t write_errors_ = 0;
  std::uint64_t markers_dropped_ = 0;
  char row_[1024] = {};
  std::size_t row_len_ = 0;
  ErrorText error_;
};

}  // namespace brdf::fw
