#version 460
// build_subtree_copy.comp: build_subtree.glsl's second pass with GpuBuildParams::subtree_once -
// copies each kept subtree to the scanned offsets; builds again (as build_subtree_write) the ones
// that did not fit.
#define SUBTREE_ONCE
#define SUBTREE_WRITE
#include "build_subtree.glsl"
