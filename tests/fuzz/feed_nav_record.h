#pragma once
// Fuzz feed: navigation records (firmware/drivers/nav_source.h) the way the board receives them:
//  * line by line through parse_nav_record;
//  * through LineAssembler in chunks, as a byte stream and as datagrams (UdpNavSource's pattern:
//    each chunk ends its partial line), chunk sizes derived from the input length;
//  * through StreamNavSource reading a regular file (an in-memory file) to its end.
// Properties: a record parsed kOk has every field finite and inside its documented range;
// a corrupt record leaves a reason; the stream reaches kEndOfStream within one read per line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>

#include "firmware/drivers/nav_source.h"
#include "firmware/drivers/nav_transports.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline void check_nav_record(const fw::NavRecord& r) {
  const double v[7] = {r.t_utc_s,  r.lat_deg,   r.lon_deg, r.height_m,
                       r.roll_deg, r.pitch_deg, r.yaw_deg};
  for (double x : v)
    if (!std::isfinite(x)) property_failed("nav: accepted record has a non-finite field");
  if (!(r.t_utc_s > 0) || std::abs(r.lat_deg) > 90 || std::abs(r.lon_deg) > 180 ||
      r.height_m < -1000 || r.height_m > 1e5 || std::abs(r.roll_deg) > 180 ||
      std::abs(r.pitch_deg) > 90 || std::abs(r.yaw_deg) > 360)
    property_failed("nav: accepted record outside the documented ranges");
}

inline bool feed_nav_line(std::string_view line) {
  fw::NavRecord r;
  fw::ErrorText why;
  const fw::Status s = fw::parse_nav_record(line, r, why);
  if (s == fw::Status::kOk) {
    check_nav_record(r);
    return true;
  }
  if (s == fw::Status::kCorrupt && why.empty())
    property_failed("nav: corrupt record without a reason");
  if (s != fw::Status::kCorrupt && s != fw::Status::kWouldBlock)
    property_failed("nav: parse_nav_record returned an undocumented status");
  return false;
}

// Feeds `text` through a LineAssembler in chunks of `chunk` bytes.
inline void feed_nav_assembler(std::string_view text, std::size_t chunk, bool datagrams) {
  fw::LineAssembler lines;
  std::size_t at = 0;
  for (;;) {
    std::string_view line;
    bool overlong = false;
    while (lines.next_line(line, overlong)) {
      if (line.size() > fw::LineAssembler::kCapacity)
        property_failed("nav: line longer than the buffer");
      if (!overlong) feed_nav_line(line);
    }
    if (at >= text.size()) break;
    if (datagrams && lines.space_left() < 1500) lines.terminate_partial();
    const std::size_t room = datagrams ? lines.space_left() - 1 : lines.space_left();
    if (room == 0 || room > fw::LineAssembler::kCapacity)
      property_failed("nav: LineAssembler has no room after draining its lines");
    const std::size_t n = std::min({chunk, room, text.size() - at});
    std::copy_n(text.data() + at, n, lines.space());
    lines.commit(n);
    at += n;
    if (datagrams || at >= text.size()) lines.terminate_partial();
  }
}

inline Outcome feed_nav_record(Bytes data) {
  const std::string text = as_text(data);
  bool any_ok = false;
  std::string_view rest = text;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    any_ok |= feed_nav_line(rest.substr(0, nl));
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  const std::size_t chunk = 1 + (text.size() * 2654435761u >> 7) % 700;
  feed_nav_assembler(text, chunk, false);
  feed_nav_assembler(text, chunk, true);

  MemFile file;
  file.assign(data);
  fw::StreamNavSource source(file.path());
  if (source.open() != fw::Status::kOk) property_failed("nav: cannot open the in-memory file");
  const std::size_t max_reads = text.size() + 2;
  std::size_t reads = 0;
  for (;; ++reads) {
    if (reads > max_reads) property_failed("nav: StreamNavSource does not reach the end of a file");
    fw::NavRecord r;
    const fw::Status s = source.read(std::chrono::milliseconds{0}, r);
    if (s == fw::Status::kEndOfStream) break;
    if (s == fw::Status::kOk)
      check_nav_record(r);
    else if (s == fw::Status::kCorrupt) {
      if (source.last_error()[0] == '\0') property_failed("nav: kCorrupt without a message");
    } else {
      property_failed("nav: StreamNavSource returned an unexpected status on a regular file",
                      fw::status_name(s));
    }
  }
  return any_ok ? Outcome::kAccepted : Outcome::kRejected;
}

}  // namespace brdf::fuzz
