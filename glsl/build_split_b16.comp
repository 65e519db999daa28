#version 460
// build_split_b16.comp: build_split.glsl with 16 bins per axis.
#define BUILD_BINS 16
#include "build_split.glsl"
