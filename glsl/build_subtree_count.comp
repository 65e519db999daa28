#version 460
// build_subtree_count.comp: build_subtree.glsl's first pass - each subtree's node and leaf
// reference counts into scan_refs[root], for the scan that places the subtrees.
#include "build_subtree.glsl"
