#pragma once
// Fuzz feed: model files (lut/io/model_toml.h), spectral laws included, then the model they
// describe. Property of an accepted file: the writer's text reads back, and writing that again
// gives the same text (format_model_toml is a fixed point after one round trip).
#include <memory>
#include <string>

#include "lut/io/model_toml.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_model_toml(Bytes data) {
  const std::string text = as_text(data);
  io::ModelFile file;
  try {
    file = io::parse_model_file(text, "fuzz.toml", data_dir());
    const std::unique_ptr<phys::BrdfModel> model = io::make_model(file);
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  const std::string once = io::format_model_toml(file, file.nk_file);
  io::ModelFile again;
  try {
    again = io::parse_model_file(once, "fuzz-rewritten.toml", data_dir());
  } catch (const phys::InputError& e) {
    property_failed("an accepted model file, rewritten by format_model_toml, is refused",
                    std::string(e.what()) + "\n--- rewritten text:\n" + once);
  }
  const std::string twice = io::format_model_toml(again, again.nk_file);
  if (twice != once)
    property_failed("format_model_toml(parse(format_model_toml(x))) differs",
                    "\n--- first:\n" + once + "\n--- second:\n" + twice);
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
