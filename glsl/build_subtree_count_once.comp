#version 460
// build_subtree_count_once.comp: build_subtree.glsl's first pass with GpuBuildParams::subtree_once -
// the counts, and each subtree that fits kept in the scratch area for build_subtree_copy.
#define SUBTREE_ONCE
#include "build_subtree.glsl"
