#include "firmware/drivers/nav_source.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace brdf::fw {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

struct FieldSpec {
  const char* name;
  double min;
  double max;
};

constexpr FieldSpec kFields[7] = {
    {"t_utc_s", 0.0, 1e11},     {"lat_deg", -90.0, 90.0},    {"lon_deg", -180.0, 180.0},
    {"height_m", -1000.0, 1e5}, {"roll_deg", -180.0, 180.0}, {"pitch_deg", -90.0, 90.0},
    {"yaw_deg", -360.0, 360.0},
};

}  // namespace

Status parse_nav_record(std::string_view line, NavRecord& out, ErrorText& why) {
  line = trim(line);
  if (line.empty() || line.front() == '#') return Status::kWouldBlock;
  double v[7];
  std::size_t field = 0;
  std::string_view rest = line;
  for (;;) {
    const std::size_t comma = rest.find(',');
    const std::string_view text = trim(rest.substr(0, comma));
    if (field == 7) {
      why.set("nav record has more than 7 fields: '%.*s'", static_cast<int>(line.size()),
              line.data());
      return Status::kCorrupt;
    }
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v[field]);
    if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(v[field])) {
      why.set("nav record field %zu (%s) is not a finite number: '%.*s'", field + 1,
              kFields[field].name, static_cast<int>(text.size()), text.data());
      return Status::kCorrupt;
    }
    if (v[field] < kFields[field].min || v[field] > kFields[field].max ||
        (field == 0 && v[field] <= 0.0)) {
      why.set("nav record field %zu (%s) = %g is outside [%g, %g]", field + 1, kFields[field].name,
              v[field], kFields[field].min, kFields[field].max);
      return Status::kCorrupt;
    }
    ++field;
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (field != 7) {
    why.set(
        "nav record has %zu fields, expected 7 (t_utc_s,lat_deg,lon_deg,height_m,roll_deg,"
        "pitch_deg,yaw_deg)",
        field);
    return Status::kCorrupt;
  }
  out = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  return Status::kOk;
}

std::size_t format_nav_record(const NavRecord& r, char* buf, std::size_t capacity) {
  const int n = std::snprintf(buf, capacity, "%.6f,%.8f,%.8f,%.3f,%.5f,%.5f,%.5f\n", r.t_utc_s,
                              r.lat_deg, r.lon_deg, r.height_m, r.roll_deg, r.pitch_deg, r.yaw_deg);
  if (n < 0 || static_cast<std::size_t>(n) >= capacity) return 0;
  return static_cast<std::size_t>(n);
}

bool LineAssembler::next_line(std::string_view& line, bool& overlong) {
  for (;;) {
    const char* begin = buf_ + start_;
    const void* nl = std::memchr(begin, '\n', len_ - start_);
    if (nl != nullptr) {
      const auto end = static_cast<const char*>(nl);
      line = std::string_view(begin, static_cast<std::size_t>(end - begin));
      start_ = static_cast<std::size_t>(end - buf_) + 1;
      overlong = discarding_ || line.size() > kMaxLine;
      discarding_ = false;
      return true;
    }
    // No complete line: compact, and drop a partial line that can never fit.
    if (start_ > 0) {
      std::memmove(buf_, buf_ + start_, len_ - start_);
      len_ -= start_;
      start_ = 0;
    }
    if (len_ >= kMaxLine + 1) {
      discarding_ = true;
      len_ = 0;
    }
    return false;
  }
}

void LineAssembler::terminate_partial() {
  if (len_ > start_ && len_ < kCapacity) {
    buf_[len_++] = '\n';
  } else if (len_ >= kCapacity) {
    discarding_ = true;
    len_ = start_ = 0;
  }
}

}  // namespace brdf::fw
