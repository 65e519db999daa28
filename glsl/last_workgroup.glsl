// last_workgroup.glsl: which workgroup of a dispatch finishes last, for work that must follow all
// of the dispatch's (the level's end in build_emit_scatter, a long scan's pass 2 in its pass 1).
// Each workgroup counts itself with one atomic after its work; the one that completes the count
// (over every workgroup of the grid, the padding of a 2-D one too) gets true in every invocation
// and sets the counter back to 0 for the next such dispatch. No workgroup waits for another, so
// this needs no forward progress between workgroups. Every invocation calls it once, in uniform
// control flow. (Included after build_common.glsl.)
// The counter is st.groups_done unless the kernel defines LAST_WG_COUNTER: every scan's pass 1
// counts in the block sums' last cell (REF_SCAN_DONE, build_common.glsl), so that the reference
// scan's writes nothing in the state buffer and the node scan may run beside it (record.rs).
#ifndef LAST_WG_COUNTER
#define LAST_WG_COUNTER st.groups_done
#endif
shared uint s_last_workgroup;

bool last_workgroup() {
    // (what this workgroup wrote to coherent buffers, before it counts itself)
    memoryBarrierBuffer();
    barrier();
    if (gl_LocalInvocationID.x == 0u) {
        uint groups = gl_NumWorkGroups.x * gl_NumWorkGroups.y * gl_NumWorkGroups.z;
        bool last = atomicAdd(LAST_WG_COUNTER, 1u) + 1u == groups;
        if (last) LAST_WG_COUNTER = 0u;
        s_last_workgroup = last ? 1u : 0u;
    }
    barrier();
    bool last = s_last_workgroup != 0u;
    // (and what the others wrote, before the last one reads it)
    if (last) memoryBarrierBuffer();
    return last;
}
