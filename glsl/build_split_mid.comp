#version 460
// build_split_mid.comp: build_split.glsl for the nodes of pc.tiny_refs+1 to pc.mid_refs references
// (the mid list): 64 threads, shared memory for BUILD_MID_MAX references.
#define SPLIT_MID
#include "build_split.glsl"
