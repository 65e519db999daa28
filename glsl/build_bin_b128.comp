#version 460
// build_bin_b128.comp: build_bin.glsl with 128 bins per axis.
#define BUILD_BINS 128
#include "build_bin.glsl"
