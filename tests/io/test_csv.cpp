// CSV reading: comments, field counts and numeric fields with file:line messages.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "lut/io/csv.h"
#include "lut/physics/errors.h"

namespace brdf::io {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const phys::InputError& e) { return e.what(); }
  return "(no error)";
}

TEST(Csv, CommentsAndBlankLinesAreSkippedAndLinesAreTracked) {
  const CsvTable t = parse_csv("# comment\n\na, b\n1,2\n# mid\n 3 , 4 \n", "g.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[1], "b");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.number(1, 0), 3.0);
  EXPECT_EQ(t.where(1), "g.csv:6");
}

TEST(Csv, BadFieldsAreNamedByFileLineAndColumn) {
  const CsvTable t = parse_csv("a,b\n1,x\n2,nan\n3,\n", "g.csv");
  EXPECT_EQ(error_of([&] { (void)t.number(0, 1); }), "g.csv:2: field 'b' = 'x' is not a number");
  EXPECT_EQ(error_of([&] { (void)t.number(1, 1); }), "g.csv:3: field 'b' is NaN");
  EXPECT_EQ(error_of([&] { (void)t.number(2, 1); }), "g.csv:4: field 'b' is empty");
  EXPECT_EQ(error_of([] { (void)parse_csv("a,b\n1,2,3\n", "g.csv"); }),
            "g.csv:2: 3 fields, header has 2");
  EXPECT_EQ(error_of([&] { (void)t.require("c"); }), "g.csv: missing column 'c' (header: a,b)");
}

TEST(Csv, SeventeenDigitsRoundTrip) {
  const double v = 0.1 + 0.2;
  EXPECT_EQ(std::stod(format_double(v)), v);
  EXPECT_EQ(format_double(std::nan("")), "");
}

}  // namespace
}  // namespace brdf::io
