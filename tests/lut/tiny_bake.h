#pragma once
// The test scene's bake, done once per test binary and shared by the tests that need a real
// table (examples/scenes/tiny_test.toml; check samples reduced to keep the suite fast).
#include <string>

#include "lut/bake/baker.h"
#include "lut/bake/scene.h"

namespace brdf::bake::testing {

inline const std::string& examples_dir() {
  static const std::string d = std::string(BRDF_SOURCE_DIR) + "/examples";
  return d;
}

inline const Scene& tiny_scene() {
  static const Scene s = read_scene(examples_dir() + "/scenes/tiny_test.toml");
  return s;
}

inline const BakeResult& tiny_bake() {
  static const BakeResult r = [] {
    BakeOptions opt;
    opt.check = {4, 10, 2, 1};
    return bake(tiny_scene(), opt);
  }();
  return r;
}

}  // namespace brdf::bake::testing
