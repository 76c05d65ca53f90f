#pragma once
// The correction table in use, replaced atomically between lines.
//
// load() runs off the hot path (the control thread): it reads the file, validates it
// completely (lut/runtime's load_table: checksums, layout, ranges), checks it against the
// sensor (band count, band centres within tolerance, the configured material present), and,
// when a trusted public key is configured, verifies the file's Ed25519 signature
// (lut/format/signature.h) before any table content is interpreted; then it builds
// the kernel's Corrector, and only then publishes it with one atomic pointer store. A file that
// fails any check is refused with a message and the table in use stays in use.
//
// acquire() is called by the one correction thread at the start of every line; the line is
// processed entirely with the table it returned. Retired tables are freed by the loader once the
// correction thread has moved past them (it publishes the generation it uses), so the worker
// never frees memory and never waits for the loader.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lut/format/signature.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"

namespace brdf::fw {

struct LoadedLut {
  rt::CorrectionTable table;
  std::unique_ptr<rt::Corrector> corrector;  // refers to `table`
  std::uint32_t generation = 0;              // 1 for the first table, +1 per swap
  std::uint32_t material = 0;                // index of the configured material
  std::string material_name;
  std::string path;
  std::uint32_t identity = 0;  // CRC-32 over the file's section checksums (header field)
  std::string signed_by;       // key id of the verified signature; empty when none was required
};

struct LutRequirements {
  std::uint32_t bands = 0;        // the sensor's band count (0: take the table's)
  std::vector<double> center_um;  // expected band centres (empty: take the table's)
  double center_tolerance_um = 1e-3;
  std::string material = "0";  // material name, or its index in decimal
};

class LutHolder {
 public:
  // trust_key set: only tables signed by this key are accepted (unsigned, altered or signed by
  // another key: refused, counted in rejected() and signature_refused()). Unset: no signature
  // is needed (a signature present is not checked).
  explicit LutHolder(LutRequirements requirements,
                     std::optional<lut::PublicKey> trust_key = std::nullopt);
  ~LutHolder();
  LutHolder(const LutHolder&) = delete;
  LutHolder& operator=(const LutHolder&) = delete;

  // Control thread. true: published (message says what); false: refused (message says why)
  // and the current table is unchanged.
  bool load(const std::string& path, std::string& message);

  // Correction thread, between lines. nullptr until the first successful load.
  const LoadedLut* acquire() {
    const LoadedLut* t = current_.load(std::memory_order_acquire);
    if (t != nullptr) in_use_.store(t->generation, std::memory_order_release);
    return t;
  }

  std::uint32_t generation() const;
  std::uint64_t swaps() const { return swaps_.load(std::memory_order_relaxed); }
  std::uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }
  // The part of rejected() refused by the signature check (unsigned, wrong key, altered).
  std::uint64_t signature_refused() const {
    return signature_refused_.load(std::memory_order_relaxed);
  }
  // Control thread: from the next load() on, accept only tables signed by `key` (nullopt: any).
  void set_trust_key(std::optional<lut::PublicKey> key);
  bool requires_signature() const;
  // The table as loaded (for building the simulator or the sink layout); nullptr before load.
  const LoadedLut* current() const { return current_.load(std::memory_order_acquire); }

 private:
  void free_retired();

  LutRequirements req_;
  std::optional<lut::PublicKey> trust_key_;
  mutable std::mutex load_mutex_;  // serializes loaders; never taken by the correction thread
  std::vector<std::unique_ptr<LoadedLut>> owned_;
  std::atomic<const LoadedLut*> current_{nullptr};
  std::atomic<std::uint32_t> in_use_{0};
  std::uint32_t next_generation_ = 1;
  std::atomic<std::uint64_t> swaps_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> signature_refused_{0};
};

// Band radiance (W m^-2 sr^-1 um^-1) whose brightness temperature is temperature_K in `band`,
// by inverting the table's monotone brightness-temperature nodes (the inverse of its own
// interpolation, so brightness_temperature(radiance_for_temperature(T)) == T within the
// rounding of float). NaN outside the table's temperature range.
double radiance_for_temperature(const rt::CorrectionTable& table, std::uint32_t band,
                                double temperature_K);

}  // namespace brdf::fw
