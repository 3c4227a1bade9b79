# The compiled core: one nanobind extension, convexdecomp._core, from the sources in cpp/.
cmake_minimum_required(VERSION 3.18...3.31)
project(convexdecomp_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC NOMINSIZE
    cpp/module.cpp
    cpp/arrangement.cpp
    cpp/sweep.cpp
    cpp/band.cpp
    cpp/cover.cpp
    cpp/candidates.cpp
    cpp/chains.cpp
    cpp/contours.cpp
    cpp/depth.cpp
    cpp/nearest.cpp
    cpp/lattice.cpp
    cpp/merge.cpp
    cpp/partpairs.cpp
    cpp/parts.cpp
    cpp/paths.cpp
    cpp/pockets.cpp
    cpp/rounding.cpp
    cpp/slide.cpp
    cpp/recut.cpp
    cpp/refine.cpp
)
target_include_directories(_core PRIVATE cpp)
# The exact fallback of the orientation predicate needs IEEE double arithmetic with no
# fused or reordered operations, so no -ffast-math, and contraction off.
target_compile_options(_core PRIVATE -ffp-contract=off)
install(TARGETS _core LIBRARY DESTINATION convexdecomp)
