#version 460
// build_subtree_end.comp (one thread): between build_subtree's passes, after the scan of the
// roots' counts: `subtree_place` (build_subtree_kept.glsl).
layout(local_size_x = 1) in;
#include "build_common.glsl"
#include "build_subtree_kept.glsl"
void main() {
    // (no roots, no scan workgroups: nothing wrote the total)
    subtree_place(st.subtrees > 0u ? scan_refs[st.subtrees] : uvec2(0u));
}
