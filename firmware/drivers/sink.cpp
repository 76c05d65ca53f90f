#include "firmware/drivers/sink.h"

namespace brdf::fw {

std::size_t envi_type_size(EnviType t) {
  switch (t) {
    case EnviType::kU8: return 1;
    case EnviType::kI16: return 2;
    case EnviType::kU16: return 2;
    case EnviType::kU32: return 4;
    case EnviType::kF32: return 4;
    case EnviType::kF64: return 8;
  }
  return 0;
}

const char* time_quality_name(TimeQuality q) {
  switch (q) {
    case TimeQuality::kPpsLocked: return "pps_locked";
    case TimeQuality::kHoldover: return "holdover";
    case TimeQuality::kFreeRun: return "free_run";
  }
  return "unknown";
}

const char* nav_quality_name(NavQuality q) {
  switch (q) {
    case NavQuality::kInterpolated: return "interpolated";
    case NavQuality::kExtrapolated: return "extrapolated";
    case NavQuality::kStale: return "stale";
    case NavQuality::kNone: return "none";
  }
  return "unknown";
}

const char* marker_kind_name(MarkerKind k) {
  switch (k) {
    case MarkerKind::kGap: return "gap";
    case MarkerKind::kTimeout: return "timeout";
    case MarkerKind::kPpsLost: return "pps_lost";
    case MarkerKind::kPpsRegained: return "pps_regained";
    case MarkerKind::kLutSwap: return "lut_swap";
    case MarkerKind::kLutRejected: return "lut_rejected";
    case MarkerKind::kStreamRestart: return "stream_restart";
    case MarkerKind::kLowSpace: return "low_space";
  }
  return "unknown";
}

}  // namespace brdf::fw
