#version 460
// build_bin_b16.comp: build_bin.glsl with 16 bins per axis.
#define BUILD_BINS 16
#include "build_bin.glsl"
