#pragma once
// Health counters and latency statistics of the pipeline. Counters are atomics written by the
// stage that owns the event and read by the status reporter; nothing here allocates after
// construction.
#include <array>
#include <atomic>
#include <cstdint>

namespace brdf::fw {

struct Counters {
  std::atomic<std::uint64_t> lines_captured{0};  // good frames taken from the source
  std::atomic<std::uint64_t> lines_corrected{0};
  std::atomic<std::uint64_t> lines_written{0};            // lines the sink accepted
  std::atomic<std::uint64_t> gaps{0};                     // gap markers (missing sequence ranges)
  std::atomic<std::uint64_t> gap_lines{0};                // frames inside those ranges
  std::atomic<std::uint64_t> timeouts{0};                 // dequeue waits that expired
  std::atomic<std::uint64_t> corrupt_buffers{0};          // error flag or short/oversized payload
  std::atomic<std::uint64_t> dqbuf_errors{0};             // DQBUF failed (EIO, POLLERR)
  std::atomic<std::uint64_t> stream_restarts{0};          // watchdog restarts
  std::atomic<std::uint64_t> sequence_errors{0};          // duplicates: no counter step, no time
  std::atomic<std::uint64_t> sequence_disagreements{0};   // timestamps/trigger saw more frames
  std::atomic<std::uint64_t> sequence_stuck{0};           // ... and the counter did not move
  std::atomic<std::uint64_t> lines_trigger_unmatched{0};  // no trigger edge in the window
  std::atomic<std::uint64_t> trigger_edges_unpaired{0};   // edges no frame came for
  std::atomic<std::uint64_t> pps_lost{0};                 // locked -> holdover/free-run transitions
  std::atomic<std::uint64_t> pps_missed_seconds{0};
  std::atomic<std::uint64_t> lines_not_pps_locked{0};
  std::atomic<std::uint64_t> gpio_errors{0};
  std::atomic<std::uint64_t> nav_records{0};
  std::atomic<std::uint64_t> nav_corrupt{0};             // malformed records skipped
  std::atomic<std::uint64_t> nav_rejected{0};            // records not after the previous one
  std::atomic<std::uint64_t> lines_nav_degraded{0};      // stale or absent nav
  std::atomic<std::uint64_t> lines_nav_extrapolated{0};  // beyond the limit (kFwNavExtrapolated)
  std::atomic<std::uint64_t> nav_waits{0};               // lines that waited for the next record
  std::atomic<std::uint64_t> nav_wait_timeouts{0};       // ... and it did not come in time
  std::atomic<std::uint64_t> saturated_samples{0};
  std::atomic<std::uint64_t> bad_pixel_samples{0};
  std::atomic<std::uint64_t> masked_pixels{0};  // pixels with a masking flag
  std::atomic<std::uint64_t> glint_pixels{0};
  std::atomic<std::uint64_t> write_errors{0};
  std::atomic<std::uint64_t> markers_written{0};
  std::atomic<std::uint64_t> lines_unwritten{0};  // captured lines the sink refused
  std::atomic<std::uint64_t> write_gaps{0};       // write-gap markers recorded after a refusal
  std::atomic<std::uint64_t> markers_lost{0};     // markers refused with the retry ring full
                                                  // (or cut back by a failed sync)
  std::atomic<std::uint64_t> lines_sync_lost{0};  // written, then taken back by a failed sync
  std::atomic<std::uint64_t> sync_failures{0};    // failed fdatasync / EIO writes in the sink
  std::atomic<std::uint64_t> low_space_alarms{0};
  std::atomic<std::uint64_t> backpressure_waits{0};  // capture found no free slot (20 ms waits)
};

// Latency histogram: 100 logarithmic bins per decade from 1 us to 100 s (bin width 2.3 %),
// plus under- and overflow. A percentile is the geometric centre of its bin: within 1.2 % of
// the true sample value.
class LatencyHistogram {
 public:
  static constexpr int kBinsPerDecade = 100;
  static constexpr int kDecades = 8;  // 1e-6 s .. 1e2 s
  static constexpr int kBins = kBinsPerDecade * kDecades + 2;

  void record(std::int64_t ns);
  std::uint64_t total() const { return total_.load(std::memory_order_relaxed); }

  struct Snapshot {
    std::array<std::uint64_t, kBins> counts{};
    std::uint64_t total = 0;
    // p in [0, 1]; 0 when empty. Milliseconds.
    double percentile_ms(double p) const;
    // Counts accumulated since `earlier`.
    Snapshot since(const Snapshot& earlier) const;
  };
  void snapshot(Snapshot& out) const;

 private:
  std::array<std::atomic<std::uint64_t>, kBins> bins_{};
  std::atomic<std::uint64_t> total_{0};
};

// CPU time of the process and of given threads (CLOCK_PROCESS_CPUTIME_ID, pthread CPU clocks).
std::int64_t process_cpu_ns();
std::int64_t thread_cpu_ns(unsigned long pthread_handle);
std::int64_t steady_ns();

}  // namespace brdf::fw
