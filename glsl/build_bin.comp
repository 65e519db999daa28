#version 460
// build_bin.comp: build_bin.glsl with 32 bins per axis.
#define BUILD_BINS 32
#include "build_bin.glsl"
