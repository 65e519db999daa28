#version 460
// build_subtree_write.comp: build_subtree.glsl's second pass - builds each subtree again and writes
// its nodes and leaf references at the offsets the scan gave.
#define SUBTREE_WRITE
#include "build_subtree.glsl"
