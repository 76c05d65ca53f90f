#pragma once
// Error types of the physics layer. Environment/input problems throw InputError with a
// message a user can act on (it names the parameter, value and allowed range); programmer
// errors are asserts.
#include "lut/util/input_error.h"

namespace brdf::phys {

// Bad user input: unknown model or parameter, value out of its documented range, NaN,
// wavelength outside a material table. The message is complete (no prefix needed). The
// project's one input-error type (lut/util/input_error.h), named here for the physics layer.
using InputError = brdf::InputError;

}  // namespace brdf::phys
