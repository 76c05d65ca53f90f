# Project-wide warning set. Reference physics is never built with -ffast-math:
# expm1/log1p and IEEE inf/NaN semantics are relied upon.
function(brdf_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough -fno-fast-math)
endfunction()

# The table runtime (lut/runtime, linked by the firmware): -fno-trapping-math lets the compiler
# evaluate both sides of a per-band select (if-conversion), so that the kernel's block loops
# vectorize. The results are unchanged (no reassociation, no contraction beyond the default,
# IEEE inf/NaN kept): it only drops the promise that a floating-point exception is raised exactly
# where the source would raise it, and nothing in the runtime reads or traps on those flags.
function(brdf_runtime_options target)
  target_compile_options(${target} PRIVATE -fno-trapping-math)
endfunction()
