# Cross-compilation for the sensor processing board (aarch64 Linux, Debian 12) with Debian's
# g++-aarch64-linux-gnu. Target libraries (libgpiod, GoogleTest) come from Debian multiarch
# (dpkg --add-architecture arm64; apt-get install libgpiod-dev:arm64 ...), so they live in
# /usr/lib/aarch64-linux-gnu and share /usr/include with the host. Test binaries run under
# qemu-aarch64 (Debian's qemu-user) with the cross C library as the loader prefix.
#
#   cmake -S firmware -B build-aarch64 -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(BRDF_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${BRDF_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${BRDF_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${BRDF_CROSS_TRIPLE})

# The cross C library (/usr/aarch64-linux-gnu) and the multiarch tree (/usr/lib/aarch64-linux-gnu
# under /). Libraries, headers and CMake package files are searched only there; programs (the
# build tools) only on the host.
set(CMAKE_FIND_ROOT_PATH /usr/${BRDF_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config must report the target's .pc files, never the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${BRDF_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# ctest (and gtest_discover_tests) run target binaries through the emulator. -L makes the cross
# C library's loader (/usr/aarch64-linux-gnu/lib/ld-linux-aarch64.so.1) the interpreter; the
# library path then keeps the loader and libc.so.6 from that same C library (a loader of one
# glibc build with the libc.so.6 of another, e.g. the multiarch libc6:arm64 found through the
# host's ld.so.cache, hangs the first pthread_create), and finds the multiarch libraries
# (libgpiod, libstdc++) after it.
find_program(BRDF_QEMU_AARCH64 qemu-aarch64)
if(BRDF_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${BRDF_QEMU_AARCH64} -L /usr/${BRDF_CROSS_TRIPLE}
      -E LD_LIBRARY_PATH=/usr/${BRDF_CROSS_TRIPLE}/lib:/usr/lib/${BRDF_CROSS_TRIPLE})
endif()
