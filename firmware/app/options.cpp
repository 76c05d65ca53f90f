#include "firmware/app/options.h"

#include <charconv>
#include <cmath>
#include <fstream>

namespace brdf::fw {

const std::vector<OptionSpec>& Options::specs() {
  static const std::vector<OptionSpec> kSpecs = {
      {"config", nullptr, "general",
       "configuration file: lines 'name = value' for any option below"},
      {"lut", nullptr, "general", "correction table file (from `brdf bake`); SIGHUP reloads it"},
      {"trust-key", nullptr, "general",
       "public key file (`brdf keygen`, KEYBASE.pub): accept only "
       "tables signed by it, at start and on every reload"},
      {"material", "0", "general", "material of the table applied to every pixel: name or index"},
      {"calibration", nullptr, "general",
       "radiometric calibration file (gain/offset per pixel-band)"},
      {"out", ".", "output", "directory of the ENVI products"},
      {"prefix", "flight", "output", "file name prefix: PREFIX_NNNN_PRODUCT.bil/.hdr"},
      {"products", "raw,flags", "output",
       "comma list of raw,radiance,emission,temperature,glint,"
       "glint_mask,lambertian_delta,flags,geometry, or all. The default keeps what cannot be "
       "recomputed (raw counts, pixel flags; the lines CSV always): `brdf replay` recomputes the "
       "rest bit for bit, and all of them at 384 x 103 is 0.9 MB a line, 89 MB/s at 100 lines/s"},
      {"rotate-mb", "4096", "output", "start a new file set beyond this many MB (all products)"},
      {"rotate-seconds", "600", "output", "start a new file set after this many seconds of lines"},
      {"sync-seconds", "1", "output",
       "fdatasync the files and rewrite the headers after this many seconds of lines: after a "
       "power cut at most this much is missing behind a header that describes the data"},
      {"low-space-mb", "512", "output",
       "raise the low-space alarm (counted, a low_space marker) when the output file system has "
       "less than this many MiB free (0: never)"},
      {"threads", "3", "pipeline", "3: capture, correction and output threads; 1: one thread"},
      {"queue-seconds", "4", "pipeline",
       "seconds of lines (at --line-rate-hz) held in RAM while the disk or the correction is "
       "behind: a write stall that long loses nothing"},
      {"slots", "0", "pipeline",
       "line buffers in flight, the bound of every queue (0: --queue-seconds x --line-rate-hz, "
       "at least 8)"},
      {"dequeue-timeout-ms", "100", "pipeline", "wait for a frame before counting a timeout"},
      {"watchdog-timeouts", "5", "pipeline", "consecutive timeouts that restart the stream"},
      {"watchdog-errors", "3", "pipeline", "consecutive DQBUF errors that restart the stream"},
      {"status-period-ms", "1000", "pipeline",
       "period of the JSON status line on stderr (0: none)"},
      {"video", "/dev/video0", "sensor", "V4L2 capture device"},
      {"width", "384", "sensor", "spatial pixels per line (frame width)"},
      {"height", "103", "sensor", "bands per line (frame height)"},
      {"fourcc", "Y16 ", "sensor", "V4L2 pixel format, 4 characters (16-bit little-endian)"},
      {"buffers", "8", "sensor", "V4L2 buffers requested (at least 3 must be granted)"},
      {"line-rate-hz", "100", "sensor", "nominal line rate (carries the sequence over restarts)"},
      {"fov-deg", "40", "sensor", "full across-track field of view"},
      {"boresight-roll-deg", "0", "sensor", "sensor-to-body misalignment, roll"},
      {"boresight-pitch-deg", "0", "sensor", "sensor-to-body misalignment, pitch"},
      {"boresight-yaw-deg", "0", "sensor", "sensor-to-body misalignment, yaw"},
      {"flip-across-track", "off", "sensor", "pixel 0 is on the right wing side", true},
      {"slope-deg", "0", "terrain", "facet slope from horizontal (0: flat terrain)"},
      {"aspect-deg", "0", "terrain", "downslope azimuth of the facet, clockwise from north"},
      {"gpio", "on", "sync", "use the GPIO lines (off: time from the system clock only)", true},
      {"gpio-chip", "gpiochip0", "sync", "GPIO chip (name, path, label or number)"},
      {"trigger-line", "0", "sync", "frame trigger input line offset"},
      {"pps-line", "1", "sync", "GPS PPS input line offset"},
      {"trigger-eof-delay-us", "1000", "sync",
       "time from a frame's trigger edge to its buffer timestamp when the driver stamps the end "
       "of the frame (V4L2_BUF_FLAG_TSTAMP_SRC_EOF, the default): integration plus readout"},
      {"trigger-soe-delay-us", "0", "sync",
       "time from the trigger edge to the buffer timestamp when the driver stamps the start of "
       "exposure (V4L2_BUF_FLAG_TSTAMP_SRC_SOE)"},
      {"trigger-window-us", "0", "sync",
       "a frame pairs with the trigger edge within +- this of where its stamp puts it, under "
       "half a line period (0: a quarter period); no edge there: the line is unmatched "
       "(counted, trigger = 0 in the lines CSV) and timed from its stamp"},
      {"integration-us", "0", "sync",
       "integration (exposure) time: the line time is its middle, the edge + half of it"},
      {"healthy-line", "2", "sync", "\"LUT loaded / healthy\" output line offset"},
      {"nav", "none", "nav",
       "navigation input: file:PATH (file or named pipe), udp:PORT "
       "(127.0.0.1), - (stdin) or none"},
      {"nav-rate-hz", "100", "nav",
       "the navigation unit's record rate (INS: 100-200 Hz): sizes the record ring (0.5 s of "
       "records) and the default --nav-max-gap-ms"},
      {"nav-latency-ms", "50", "nav",
       "how late a record may arrive (INS latency 10-50 ms): the correction of a line waits for "
       "the first record after the line time until line time + one record period + this"},
      {"nav-extrapolation-limit-ms", "10", "nav",
       "a pose extrapolated past the last record by more than this is flagged (flags bit 13, "
       "nav extrapolated)"},
      {"nav-max-extrapolation-ms", "100", "nav",
       "beyond this past the last record the pose is stale (flags bit 11): the last record's"},
      {"nav-max-gap-ms", "0", "nav",
       "no interpolation between records further apart: stale (0: 4 record periods)"},
      {"delta-t-s", "-1", "nav", "TT - UT1 in seconds for the sun ephemeris (<0: built in)"},
      {"simulate", nullptr, "simulation", "run N_LINES of a simulated flight on the fake drivers"},
      {"fault-rate", "0", "simulation", "per-frame fault probability of the simulation"},
      {"seed", "1", "simulation", "seed of the simulated faults"},
      {"sim-pixels", "384", "simulation", "simulated sensor width"},
      {"sim-start-utc-s", "1718998200", "simulation", "start of the simulated line, POSIX s"},
      {"sim-lat-deg", "34.5", "simulation", "start latitude of the simulated line"},
      {"sim-lon-deg", "-117.25", "simulation", "start longitude of the simulated line"},
      {"sim-height-m", "1500", "simulation", "flight height of the simulated line"},
      {"sim-heading-deg", "70", "simulation", "heading of the simulated line"},
      {"sim-speed-m-s", "60", "simulation", "ground speed of the simulated line"},
      {"sim-temperature-k", "300", "simulation", "mean surface temperature of the scene"},
      {"bench", "off", "benchmark", "measure lines/s and latency on the fakes, print JSON", true},
      {"bench-lines", "3000", "benchmark", "lines per benchmark run"},
      {"bench-dir", "/dev/shm", "benchmark", "where the benchmark writes (tmpfs)"},
      {"bench-disk-mb-s", "0", "benchmark",
       "hold the benchmark's writes to this many MB/s, as a board's disk (0: as fast as the "
       "bench-dir takes them)"},
      {"bench-stall-s", "0", "benchmark",
       "measure a write stall of this many seconds in the paced run at the nominal line rate "
       "(the disk stops once, 1 s into the run): whether anything was lost"},
      {"help", "off", "general", "this text", true},
      {"version", "off", "general", "print the version", true},
  };
  return kSpecs;
}

std::string Options::help_text() {
  std::string s =
      "usage: brdf-sensor --lut S.lut --calibration C.cal [options]        (on the board)\n"
      "       brdf-sensor --simulate N_LINES --lut S.lut --out DIR [--fault-rate R] [--seed S]\n"
      "       brdf-sensor --bench --lut S.lut [--bench-lines N]\n"
      "\n"
      "The on-sensor module: captures push-broom lines from V4L2 (one frame = one line of\n"
      "WIDTH pixels x HEIGHT bands of 16-bit counts), stamps them from the GPS PPS and the frame\n"
      "trigger (libgpiod), takes position and attitude from the navigation input, calibrates\n"
      "counts to radiance, computes the sun-object-sensor geometry per pixel and applies the\n"
      "table's correction to every band, and writes ENVI BIL products rotated by size or time.\n"
      "Nothing is lost silently: missing frames, timeouts, PPS loss and table swaps are markers\n"
      "in the output (PREFIX_NNNN_lines.csv, header 'gaps'), and everything is counted.\n"
      "SIGTERM/SIGINT drain and close the files; SIGHUP reloads the table (a bad file is\n"
      "refused and the table in use stays). With --trust-key only tables signed by that key are\n"
      "accepted (unsigned, altered or signed by another key: refused, counted in lut_rejected\n"
      "and, of those, in lut_signature_refused).\n"
      "A JSON status line goes to stderr once a second,\n"
      "and one JSON object with the final counters to stdout at exit (keys: lines_captured,\n"
      "lines_written, gap_lines, gaps, timeouts, corrupt_buffers, dqbuf_errors, lut_swaps,\n"
      "lut_rejected, lut_signature_refused, pps_lost, p50_latency_ms, p99_latency_ms,\n"
      "lines_per_s, ...).\n"
      "\n"
      "--simulate runs the same program on the fake drivers: a straight flight line rendered\n"
      "from the table itself (the forward model of eqs 2-3), with faults at rate R.\n"
      "Units: angles in degrees, wavelengths in micrometres, radiance in W m-2 sr-1 um-1.\n"
      "Navigation records: t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg (one\n"
      "per line, see docs/firmware.md). Exit status: 0 done, 1 device or table failure, 2 usage.\n"
      "\n"
      "Options (also as 'name = value' lines of the --config file):\n";
  const char* section = "";
  for (const OptionSpec& o : specs()) {
    if (std::string(section) != o.section) {
      section = o.section;
      s += std::string("\n  [") + section + "]\n";
    }
    std::string left = std::string("  --") + o.name + (o.is_switch ? " [on|off]" : " VALUE");
    if (left.size() < 30) left.resize(30, ' ');
    s += left + " " + o.help;
    if (o.default_value != nullptr) s += std::string(" (default: ") + o.default_value + ")";
    s += "\n";
  }
  return s;
}

const OptionSpec& Options::spec(const std::string& name, const std::string& where) const {
  for (const OptionSpec& o : specs())
    if (name == o.name) return o;
  throw UsageError(where + "unknown option '" + name + "' (see --help)");
}

void Options::set(const std::string& name, const std::string& value, const std::string& where) {
  const OptionSpec& o = spec(name, where);
  if (o.is_switch && value != "on" && value != "off" && value != "true" && value != "false")
    throw UsageError(where + "option '" + name + "' takes on/off, got '" + value + "'");
  values_[name] = value;
}

void Options::parse(int argc, char** argv) {
  std::map<std::string, std::string> flags;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0)
      throw UsageError("unexpected argument '" + a + "' (options start with --)");
    a = a.substr(2);
    std::string value;
    const std::size_t eq = a.find('=');
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    } else if (spec(a, "").is_switch) {
      // A bare switch is on; "--name on|off" is accepted too.
      const std::string next = i + 1 < argc ? argv[i + 1] : "";
      if (next == "on" || next == "off" || next == "true" || next == "false") {
        value = next;
        ++i;
      } else {
        value = "on";
      }
    } else {
      if (i + 1 >= argc) throw UsageError("option --" + a + " needs a value");
      value = argv[++i];
    }
    spec(a, "");
    flags[a] = value;
  }
  if (flags.count("config") != 0) {
    const std::string path = flags["config"];
    std::ifstream in(path);
    if (!in) throw UsageError(path + ": cannot open the configuration file");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      const std::string where = path + ":" + std::to_string(number) + ": ";
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      auto trim = [](std::string s) {
        const std::size_t a = s.find_first_not_of(" \t\r");
        const std::size_t b = s.find_last_not_of(" \t\r");
        return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
      };
      line = trim(line);
      if (line.empty()) continue;
      const std::size_t eq = line.find('=');
      if (eq == std::string::npos)
        throw UsageError(where + "expected 'name = value', got '" + line + "'");
      const std::string name = trim(line.substr(0, eq));
      if (name == "config") throw UsageError(where + "a configuration file cannot name another");
      set(name, trim(line.substr(eq + 1)), where);
    }
  }
  for (const auto& [name, value] : flags) set(name, value, "--");
}

std::string Options::text(const std::string& name) const {
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const OptionSpec& o = spec(name, "");
  if (o.default_value == nullptr) throw UsageError("--" + name + " is required");
  return o.default_value;
}

long long Options::integer(const std::string& name, long long lo, long long hi) const {
  const std::string t = text(name);
  long long v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || p != t.data() + t.size())
    throw UsageError("--" + name + ": '" + t + "' is not an integer");
  if (v < lo || v > hi)
    throw UsageError("--" + name + ": " + t + " is outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return v;
}

double Options::real(const std::string& name, double lo, double hi) const {
  const std::string t = text(name);
  double v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || p != t.data() + t.size() || !std::isfinite(v))
    throw UsageError("--" + name + ": '" + t + "' is not a finite number");
  if (v < lo || v > hi)
    throw UsageError("--" + name + ": " + t + " is outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return v;
}

bool Options::on(const std::string& name) const {
  const std::string t = text(name);
  return t == "on" || t == "true";
}

}  // namespace brdf::fw
