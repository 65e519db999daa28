// build_subtree_kept.glsl: the counting pass's record of each subtree root, which both subtree
// kernels (build_subtree_io.glsl) write and build_subtree_kept.comp reads. cur_node holds
// ST_ENTRY words per root: scratch node and reference offsets, deepest depth, 1 if kept, the
// root's own record in local numbering, as its other nodes' (a leaf's first reference, or the
// split and the children | axis word; ST_NO_ROOT: none made).
#define ST_NO_ROOT 0xFFFFFFFFu
#define ST_ENTRY 8u
// roots a workgroup of build_subtree_kept.comp copies (256 threads: 32 a root)
#define ST_KEPT_ROOTS 8u
// whether root g has a scratch entry (cur_node holds pc.cap_refs words)
bool has_entry(uint g) { return (g + 1u) * ST_ENTRY <= pc.cap_refs; }
// whether the counting pass kept root g's subtree in the scratch area (the write pass copies it)
bool subtree_kept(uint g) { return has_entry(g) && cur_node[g * ST_ENTRY + 3u] == 1u; }
