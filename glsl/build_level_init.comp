#version 460
// build_level_init.comp (one thread): the root record, counters and dispatch arguments of level 0;
// with BUILD_FLAG_RESUME, the dispatch arguments of a paused build's next level.
layout(local_size_x = 1) in;
#include "build_common.glsl"
void main() {
    if ((pc.flags & BUILD_FLAG_RESUME) != 0u) {
        // a paused build's continuation (build_level_end.glsl): the next level's counts and lists,
        // which the pause kept aside, and their dispatches
        st.overflow &= ~BUILD_OVF_LEVELS;
        st.level_nodes = st.paused_nodes;
        st.level_refs = st.paused_refs;
        st.level_large = st.paused_large;
        st.group_nodes = st.paused_group;
        st.mid_nodes = st.paused_mid;
        st.paused_nodes = 0u;
        level_dispatches();
        return;
    }
    st.paused_nodes = 0u;
    uint valid = valid_prefix(pc.tri_count);
    st.valid_tris = valid;
    st.depth = 0u;
    st.total_nodes = 1u;
    st.leaf_refs = 0u;
    st.root_refs = 0u;
    st.large_counter = 0u;
    st.group_nodes = 0u;
    st.level_large = 0u;
    st.group_next = 0u;
    st.mid_nodes = 0u;
    st.mid_next = 0u;
    // (directly dispatched levels: level 0's dispatches cover BuildPush::dir_refs references)
    bool wide = (pc.flags & BUILD_FLAG_DIRECT_LEVELS) != 0u && valid > pc.dir_refs;
    if (valid == 0u || valid > pc.cap_refs || wide) {
        if (valid > pc.cap_refs) st.overflow |= BUILD_OVF_REFS;
        if (wide) st.overflow |= BUILD_OVF_BOUNDS;
        tree_nodes[0] = KdNode(0u, KD_LEAF);
        st.level_nodes = 0u;
        st.level_refs = 0u;
    } else {
        BuildNode r;
        r.bmin = vec4(o2f(st.root_min.x), o2f(st.root_min.y), o2f(st.root_min.z), 0.0);
        r.bmax = vec4(o2f(st.root_max.x), o2f(st.root_max.y), o2f(st.root_max.z), 0.0);
        r.first_ref = 0u;
        r.ref_count = valid;
        r.global_index = 0u;
        r.depth = 0u;
        r.bad_refines = 0u;
        r.bin_slot = valid > BUILD_SMALL ? (bins_inline(valid) ? BUILD_BIN_INLINE : 0u) : BUILD_NONE;
        st.level_large = r.bin_slot == 0u ? 1u : 0u;
        r.axis = BUILD_AXIS_LEAF;
        r.split = 0.0;
        level[0] = r;
        list_node(r, 0u);   // counted as "next", moved to the current level's counts below
        st.group_nodes = st.group_next; st.mid_nodes = st.mid_next;
        st.group_next = 0u; st.mid_next = 0u;
        st.level_nodes = 1u;
        st.level_refs = valid;
    }
    level_dispatches();
}
