// lut/util/json_writer.h against RFC 8259: escapes, numbers (significant digits, non-finite as
// null), the layouts (one line; one element per line), and misuse refused rather than written as broken JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lut/util/json_writer.h"

namespace {

using brdf::util::JsonWriter;

TEST(JsonWriter, ObjectOnOneLineWithEveryValueKind) {
  JsonWriter w;
  w.begin_object()
      .field("s", "a\"b\\c\n\t\x01")
      .field("t", true)
      .field("f", false)
      .field("i", -42)
      .field("u", std::size_t{18446744073709551615u})
      .field("d", 0.1)
      .field("d6", 2.0 / 3.0, 6)
      .field("nan", std::nan(""))
      .field("inf", std::numeric_limits<double>::infinity(), 6);
  w.key("nested").begin_array().value(1).value("x").end_array();
  w.end_object();
  EXPECT_EQ(w.str(),
            "{\"s\": \"a\\\"b\\\\c\\n\\t\\u0001\", \"t\": true, \"f\": false, \"i\": -42, "
            "\"u\": 18446744073709551615, \"d\": 0.10000000000000001, \"d6\": 0.666667, "
            "\"nan\": null, \"inf\": null, \"nested\": [1, \"x\"]}\n");
}

TEST(JsonWriter, SeventeenDigitsRoundTripADouble) {
  const double v = 1.0 / 3.0;
  JsonWriter w;
  w.begin_array().value(v).end_array();
  const std::string s = w.str();
  EXPECT_EQ(std::stod(s.substr(1, s.size() - 3)), v);
}

TEST(JsonWriter, ArrayOnePerLine) {
  JsonWriter w;
  w.begin_array(true);
  w.begin_object().field("a", 1).end_object();
  w.begin_object().field("b", 2).end_object();
  w.end_array();
  EXPECT_EQ(w.str(), "[\n  {\"a\": 1},\n  {\"b\": 2}\n]\n");
  JsonWriter empty;
  empty.begin_array(true).end_array();
  EXPECT_EQ(empty.str(), "[]\n");
}

// The layout `brdf lut-check --json` has always written (one key per line, two-space indent,
// final newline), spelled out by hand.
TEST(JsonWriter, ObjectOnePerLine) {
  JsonWriter w;
  w.begin_object(true).field("worst_K", 0.00164, 9).field("n", 3L).field("ok", true);
  w.field("path", "x86-64-v3").end_object();
  EXPECT_EQ(w.str(),
            "{\n  \"worst_K\": 0.00164,\n  \"n\": 3,\n  \"ok\": true,\n"
            "  \"path\": \"x86-64-v3\"\n}\n");
  JsonWriter empty;
  empty.begin_object(true).end_object();
  EXPECT_EQ(empty.str(), "{}\n");
}

TEST(JsonWriter, MisuseIsRefused) {
  JsonWriter no_key;
  no_key.begin_object();
  EXPECT_THROW(no_key.value(1), std::logic_error);
  JsonWriter key_in_array;
  key_in_array.begin_array();
  EXPECT_THROW(key_in_array.key("k"), std::logic_error);
  JsonWriter unclosed;
  unclosed.begin_object();
  EXPECT_THROW((void)unclosed.str(), std::logic_error);
  JsonWriter mismatched;
  mismatched.begin_object();
  EXPECT_THROW(mismatched.end_array(), std::logic_error);
  JsonWriter two;
  two.value(1);
  EXPECT_THROW(two.value(2), std::logic_error);
}

}  // namespace
