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
// Never overwritten: open() numbers on from the highest set index of PREFIX in DIR (a restart
// after a crash, a brown-out or an operator's stop continues at the next free index) and every
// file is created with O_EXCL, so an earlier recording is never truncated or reopened.
//
// Durable on a bounded cadence: once sync_seconds of line time (or sync_max_lines lines) have
// been written since the last sync, every data file and the CSV are fdatasync'ed, then every
// header is rewritten (a temporary file, fdatasync, rename) and the directory fsync'ed. A header
// on disk therefore always describes data that is on disk: its `lines` are durable, and after a
// power cut at most one cadence of lines (about a second) is missing behind it. The rewrite is
// O(1) in the set's length: what grows per line lives in the lines CSV only; the header carries
//   lines = N            durable lines
//   gaps = {a-b, ...}    the first 32 missing frame ranges of this set (all are in the CSV)
//   gap count = M        gap markers in this set
//   gap lines = G        frames missing in those ranges
//   product units = {...}
// besides the standard keys (samples, bands, header offset, file type, data type, interleave,
// byte order, wavelength units, wavelength, fwhm, band names) and the layout's extra fields.
//
// Order of a line: every product's samples (pwrite at the line's offset), then its CSV row;
// only then does it count as written. A failed write cuts every file back to the last whole
// line (a partial CSV row included) and refuses the line. A failed fdatasync, or an EIO write
// (the disk failing rather than full), cuts every file back to the last good sync and reports
// the lines since then through take_events() (the pipeline records them as a gap of reason
// kGapSyncLost and stops counting them as written).
//
// Restart recovery: open() checks the highest set on disk (the only one a crash can leave
// open): a partial last CSV row is cut, and when the data files, the CSV's line rows and the
// header disagree (a crash between a write and the next sync), every file is cut to the lines
// all three hold and the headers say so. A set closed cleanly is left byte for byte as it is.
//
// Low space: after each sync, statvfs; free space below low_space_bytes raises the alarm once
// per fall (take_events().low_space).
//
// No allocation per line: CSV rows and header rewrites are formatted into fixed buffers, file
// names and the headers' fixed part are prepared when a set opens (rotation allocates).
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/drivers/error_text.h"
#include "firmware/drivers/file_io.h"
#include "firmware/drivers/sink.h"

namespace brdf::fw {

struct EnviSinkConfig {
  std::string directory = ".";
  std::string prefix = "flight";
  std::uint64_t rotate_bytes = std::uint64_t{4} << 30;  // per file set
  double rotate_seconds = 600.0;
  std::uint32_t max_lines_per_file = 65536;
  double sync_seconds = 1.0;                                 // line time between syncs
  std::uint32_t sync_max_lines = 1000;                       // ... or at most this many lines
  std::uint64_t low_space_bytes = std::uint64_t{512} << 20;  // alarm threshold (0: none)
  FileIo* io = nullptr;                                      // nullptr: posix_file_io()
};

struct FileSetInfo {
  std::uint32_t index = 0;
  std::string lines_csv;
  std::vector<std::string> headers;  // one per product, in layout order
  std::vector<std::string> data;
  std::uint64_t lines = 0;
  std::uint64_t gap_lines = 0;
};

struct EnviSinkStats {
  std::uint64_t syncs = 0;
  std::uint64_t sync_failures = 0;         // failed fdatasync or EIO write: lines taken back
  std::uint64_t lines_sync_lost = 0;       // lines taken back by those
  std::uint64_t header_rewrites = 0;       // header files rewritten (all products)
  std::uint64_t header_errors = 0;         // rewrites that failed (the previous header stays)
  std::int64_t header_rewrite_ns_max = 0;  // one header: open, write, fdatasync, rename
  std::int64_t header_rewrite_ns_total = 0;
  std::int64_t sync_ns_max = 0;  // one whole sync: data, CSV, headers, directory
  std::uint64_t low_space_alarms = 0;
  std::uint64_t recovered_sets = 0;       // sets repaired at open (a crash left them open)
  std::uint64_t recovered_cut_bytes = 0;  // bytes cut from them (partial rows and lines)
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
  Status sync() override;
  SinkEvents take_events() override;
  Status close() override;
  const char* last_error() const override { return error_.c_str(); }

  // Closed file sets, in order (the current one is added when it closes).
  const std::vector<FileSetInfo>& file_sets() const { return finished_; }
  std::uint64_t lines_written() const { return lines_total_; }
  std::uint64_t write_errors() const { return write_errors_; }
  const EnviSinkStats& stats() const { return stats_; }
  // The index the next (or current) set has; what open() recovered, in words (empty: nothing).
  std::uint32_t set_index() const { return set_index_; }
  const std::string& recovery_note() const { return recovery_note_; }

  static constexpr std::size_t kHeaderGaps = 32;

 private:
  struct Product {
    ProductSpec spec;
    std::size_t line_bytes = 0;
    int fd = -1;
    std::string data_path;
    std::string header_path;
    std::string header_tmp;
    std::string header_head;  // the fixed part of the header
  };
  struct GapState {
    std::uint64_t listed[kHeaderGaps][2] = {};
    std::size_t listed_count = 0;
    std::uint64_t count = 0;
    std::uint64_t lines = 0;
  };

  Status open_set();
  Status close_set();
  Status sync_set();
  Status lose_unsynced();
  Status rewrite_header(const Product& p);
  Status write_exact(int fd, const void* data, std::size_t bytes, off_t offset, const char* path,
                     int& err);
  void prepare_header_head(Product& p);
  std::size_t format_header_tail(char* out, std::size_t capacity) const;
  std::uint32_t highest_index_on_disk(bool& found);
  void recover_set(std::uint32_t index);
  Status io_error(const char* op, const std::string& path, int err);
  void format_line_row(const LineRecord& r);
  void format_marker_row(const Marker& m);

  EnviSinkConfig config_;
  FileIo& io_;
  SinkLayout layout_;
  std::vector<Product> products_;
  std::size_t set_line_bytes_ = 0;
  bool open_ = false;
  bool set_open_ = false;
  std::uint32_t set_index_ = 0;
  int csv_fd_ = -1;
  std::string csv_path_;

  // This set, as written and as last made durable.
  std::uint64_t lines_ = 0, synced_lines_ = 0;
  off_t csv_offset_ = 0, synced_csv_offset_ = 0;
  std::uint64_t covered_next_ = 0, synced_covered_next_ = 0;  // frames below are lines or gaps
  bool covered_any_ = false;
  std::uint64_t markers_since_sync_ = 0;  // non-gap marker rows since the last sync
  GapState gaps_, synced_gaps_;
  double first_t_utc_s_ = 0, last_sync_t_utc_s_ = 0;
  std::uint64_t lines_at_last_sync_ = 0;

  SinkEvents events_;
  bool low_space_ = false;
  std::vector<FileSetInfo> finished_;
  std::uint64_t lines_total_ = 0;
  std::uint64_t write_errors_ = 0;
  EnviSinkStats stats_;
  std::string recovery_note_;
  char row_[1024] = {};
  std::size_t row_len_ = 0;
  char tail_[4096] = {};
  ErrorText error_;
};

}  // namespace brdf::fw
