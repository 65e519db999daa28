#version 460
// build_compact.comp: writes the valid triangles, in order, as the level-0 references (all in node 0),
// at the positions the exclusive scan of the valid flags gave.
layout(local_size_x = 256) in;
#include "build_common.glsl"
void main() {
    uint i = thread_id();
    if (i >= pc.tri_count) return;
    uint p = valid_prefix(i);
    if (valid_prefix(i + 1u) != p && p < pc.cap_refs) {
        cur_tri[p] = i;
        cur_node[p] = 0u;
    }
}
