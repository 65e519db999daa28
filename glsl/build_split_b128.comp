#version 460
// build_split_b128.comp: build_split.glsl with 128 bins per axis.
#define BUILD_BINS 128
#include "build_split.glsl"
