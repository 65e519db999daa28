// scan_common.glsl: what the 3-pass scans (scan.glsl) and the look-back scan (scan_lb.glsl) share:
// 256 threads, 1024 elements a block, the count by pc.n_source, loads and stores of SCAN_WIDTH-wide
// elements, and an inclusive scan across the workgroup.
#ifndef SCAN_COMMON_GLSL
#define SCAN_COMMON_GLSL
layout(local_size_x = 256) in;
#include "build_common.glsl"

// (SCAN_BLOCK, build_common.glsl: BUILD_SCAN_BLOCK = 256 x SCAN_PER_THREAD elements)
#define SCAN_PER_THREAD (BUILD_SCAN_BLOCK / 256u)

shared uvec4 s_scan[256];

uint scan_count() {
    return pc.n_source == 0u ? st.level_refs
         : (pc.n_source == 1u ? st.level_nodes
         : (pc.n_source == 2u ? pc.tri_count : (pc.n_source == 3u ? st.subtrees : st.treelet_pairs)));
}

#ifdef SCAN_PRODUCE
uvec4 produce(uint i);
#endif
#ifdef SCAN_PRODUCE_INIT
void produce_init();
#endif
#ifdef SCAN_PRODUCE_FINISH
void produce_finish();
#endif

uvec4 load4(uint i, uint n) {
    if (i >= n) return uvec4(0u);
#if SCAN_WIDTH == 2
    return uvec4(SCAN_DATA[i], 0u, 0u);
#else
    return SCAN_DATA[i];
#endif
}

void store4(uint i, uvec4 v) {
#if SCAN_WIDTH == 2
    SCAN_DATA[i] = v.xy;
#else
    SCAN_DATA[i] = v;
#endif
}

// inclusive scan of s_scan[0..256) in place (Hillis-Steele)
void scan_shared() {
    uint t = gl_LocalInvocationID.x;
    for (uint off = 1u; off < 256u; off <<= 1u) {
        uvec4 add = t >= off ? s_scan[t - off] : uvec4(0u);
        barrier();
        s_scan[t] += add;
        barrier();
    }
}

#endif
