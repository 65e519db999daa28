#version 460
// build_classify.comp: per reference, which children of its node it goes to (left, right, both, or
// none for a leaf), by the shared `classify` rule; the flags are the input of the reference scan.
layout(local_size_x = 256) in;
#include "build_common.glsl"
void main() {
    uint i = thread_id();
    if (i >= st.level_refs) return;
    BuildNode nd = level[cur_node[i]];
    uvec2 f = uvec2(0u);
    if (nd.axis != BUILD_AXIS_LEAF) {
        uint tri = cur_tri[i];
        bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
        f = uvec2(side.x ? 1u : 0u, side.y ? 1u : 0u);
    }
    scan_refs[i] = f;
}
