#pragma once
// Fuzz feed: the command line's CSV tables (lut/io/csv.h): parse, then read every field as a
// number and look up columns, as `brdf eval`/`brdf scene` do. Property of an accepted table:
// every row has one field per column and a line number.
#include <string>

#include "lut/io/csv.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_csv(Bytes data) {
  io::CsvTable t;
  try {
    t = io::parse_csv(as_text(data), "fuzz.csv");
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  if (t.rows.size() != t.line_numbers.size())
    property_failed("csv: rows and line numbers differ in count");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.columns.size()) property_failed("csv: row with a wrong field count");
    (void)t.where(r);
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      try {
        (void)t.number(r, c);
      } catch (const phys::InputError&) {
        // A field that is not a number: the documented refusal.
      }
    }
  }
  for (const std::string& name : t.columns)
    if (t.require(name) >= t.columns.size()) property_failed("csv: require() out of range");
  try {
    (void)t.require("wavelength_um");
  } catch (const phys::InputError&) {
    // Absent column: the documented refusal.
  }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
