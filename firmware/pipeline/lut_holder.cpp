#include "firmware/pipeline/lut_holder.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"

namespace brdf::fw {

LutHolder::LutHolder(LutRequirements requirements, std::optional<lut::PublicKey> trust_key)
    : req_(std::move(requirements)), trust_key_(std::move(trust_key)) {}

LutHolder::~LutHolder() = default;

std::uint32_t LutHolder::generation() const {
  const LoadedLut* t = current_.load(std::memory_order_acquire);
  return t != nullptr ? t->generation : 0;
}

void LutHolder::free_retired() {
  const LoadedLut* cur = current_.load(std::memory_order_acquire);
  const std::uint32_t in_use = in_use_.load(std::memory_order_acquire);
  // A table older than the one the correction thread has acknowledged is no longer read.
  std::erase_if(owned_, [&](const std::unique_ptr<LoadedLut>& t) {
    return t.get() != cur && t->generation < in_use;
  });
}

void LutHolder::set_trust_key(std::optional<lut::PublicKey> key) {
  std::lock_guard<std::mutex> lock(load_mutex_);
  trust_key_ = std::move(key);
}

bool LutHolder::requires_signature() const {
  std::lock_guard<std::mutex> lock(load_mutex_);
  return trust_key_.has_value();
}

bool LutHolder::load(const std::string& path, std::string& message) {
  std::lock_guard<std::mutex> lock(load_mutex_);
  auto entry = std::make_unique<LoadedLut>();
  try {
    const lut::LutFile file = lut::LutFile::read(path);
    // Authenticity before content: nothing of an unverified table is interpreted.
    if (trust_key_) {
      try {
        lut::verify_signature(file, *trust_key_);
      } catch (const lut::SignatureError&) {
        signature_refused_.fetch_add(1, std::memory_order_relaxed);
        throw;
      }
      entry->signed_by = trust_key_->id_hex();
    }
    entry->table = rt::load_table(file);
    std::uint32_t id = 0;
    for (const lut::SectionInfo& s : file.sections()) {
      std::uint8_t le[4];
      lut::store_le(le, s.crc);
      id = lut::crc32(le, id);
    }
    entry->identity = id;
  } catch (const std::exception& e) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    message = std::string("table refused, previous one stays in use: ") + e.what();
    return false;
  }
  const rt::CorrectionTable& t = entry->table;
  char why[256] = {};
  if (req_.bands != 0 && t.bands() != req_.bands) {
    std::snprintf(why, sizeof why, "%s has %u bands, the sensor %u", path.c_str(), t.bands(),
                  req_.bands);
  } else if (!req_.center_um.empty()) {
    if (req_.center_um.size() != t.bands()) {
      std::snprintf(why, sizeof why, "%s has %u bands, the sensor's wavelength list %zu",
                    path.c_str(), t.bands(), req_.center_um.size());
    } else {
      for (std::uint32_t b = 0; b < t.bands(); ++b) {
        if (!(std::abs(t.center_um[b] - req_.center_um[b]) <= req_.center_tolerance_um)) {
          std::snprintf(why, sizeof why,
                        "%s band %u is centred at %.6f um, the sensor's at %.6f um", path.c_str(),
                        b, t.center_um[b], req_.center_um[b]);
          break;
        }
      }
    }
  }
  if (why[0] == '\0') {
    // The material: by name, else by decimal index.
    bool found = false;
    for (std::uint32_t m = 0; m < t.materials.size(); ++m) {
      if (t.materials[m].name == req_.material) {
        entry->material = m;
        found = true;
      }
    }
    if (!found) {
      std::uint32_t index = 0;
      const char* end = req_.material.data() + req_.material.size();
      const auto [p, ec] = std::from_chars(req_.material.data(), end, index);
      if (ec == std::errc{} && p == end && index < t.materials.size()) {
        entry->material = index;
        found = true;
      }
    }
    if (!found)
      std::snprintf(why, sizeof why, "%s has no material '%s' (%zu materials)", path.c_str(),
                    req_.material.c_str(), t.materials.size());
  }
  if (why[0] != '\0') {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    message = std::string("table refused, previous one stays in use: ") + why;
    return false;
  }
  entry->material_name = t.materials[entry->material].name;
  entry->path = path;
  entry->corrector = std::make_unique<rt::Corrector>(entry->table);
  entry->generation = next_generation_++;
  const bool first = current_.load(std::memory_order_acquire) == nullptr;
  const LoadedLut* published = entry.get();
  owned_.push_back(std::move(entry));
  current_.store(published, std::memory_order_release);
  if (!first) swaps_.fetch_add(1, std::memory_order_relaxed);
  free_retired();
  char text[640];
  std::snprintf(text, sizeof text,
                "table %s generation %u in use from the next line (%u bands, material '%s'%s%s)",
                path.c_str(), published->generation, published->table.bands(),
                published->material_name.c_str(),
                published->signed_by.empty() ? "" : ", signed by key ",
                published->signed_by.c_str());
  message = text;
  return true;
}

double radiance_for_temperature(const rt::CorrectionTable& table, std::uint32_t band,
                                double temperature_K) {
  const rt::BrightnessTable& bt = table.bt;
  if (band >= bt.first.size()) return std::numeric_limits<double>::quiet_NaN();
  const std::uint32_t count = bt.count[band];
  const std::uint32_t* v = bt.values.data() + bt.offset[band];
  const double target = temperature_K * 65536.0;  // UQ16.16
  if (count < 2 || !(target >= v[0]) || !(target <= v[count - 1]))
    return std::numeric_limits<double>::quiet_NaN();
  // Nodes are monotone in temperature: bisection for the segment holding `target`.
  std::uint32_t lo = 0, hi = count - 1;
  while (hi - lo > 1) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (static_cast<double>(v[mid]) <= target)
      lo = mid;
    else
      hi = mid;
  }
  const double t0 = v[lo], t1 = v[hi];
  const double l0 = rt::bt_node_radiance(bt, band, lo), l1 = rt::bt_node_radiance(bt, band, hi);
  const double f = t1 > t0 ? (target - t0) / (t1 - t0) : 0.0;
  // The kernel interpolates linearly in the float's low mantissa bits within a segment, which
  // is linear in radiance there: the same straight line inverted.
  return l0 + f * (l1 - l0);
}

}  // namespace brdf::fw
