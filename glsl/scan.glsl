// scan.glsl: device-wide exclusive prefix sum, three passes (reduce blocks, scan block sums in one
// workgroup, scan within blocks). Instantiated by tiny .comp files that define SCAN_WIDTH (2 or
// 4: uvec2 or uvec4 elements), SCAN_DATA (the buffer array) and SCAN_PASS (1, 2 or 3). The count n comes from the state
// (pc.n_source); the total lands at SCAN_DATA[n], so element i's run is [x[i], x[i+1]).
// With SCAN_PRODUCE defined, pass 1 computes each element with `uvec4 produce(uint i)` (defined by
// the .comp after this include), stores it and reduces it in one go: the pass that fills the array
// is fused into the scan.
// With BUILD_FLAG_SCAN_FUSED in the push constants, pass 1's last workgroup to finish runs pass 2
// (last_workgroup.glsl; sums read through the coherent block_sums): two dispatches at any
// length. With SCAN_SHORT defined, pass 3 needs no pass 2 either: each workgroup adds up the block sums before its
// own (one a thread: at most SCAN_SHORT_BLOCKS blocks, so at most 256 x 256 reads in all, from L2)
// and the last block writes the total: one dispatch and one barrier fewer, for scans the host knows
// to be short (BUILD_SCAN_SHORT_MAX elements).
// With SCAN_IN_BLOCK (pass 1 with SCAN_PRODUCE and BUILD_FLAG_SCAN_FUSED: the level's reference
// scan, `Tuning::one_pass_refs`), pass 1 stores each element's exclusive prefix within its block
// instead of the element, and no pass 3 runs: element i's prefix is SCAN_DATA[i] +
// block_sums[i / SCAN_BLOCK] (`ref_prefix`, build_common.glsl), position n included (the last
// block's sum there, or, where n is a whole number of blocks, 0 with the total as block nb's
// offset), so a reader adds the offset of its element's block and the scan costs one dispatch.
#include "scan_common.glsl"

// pass 2: the block sums' exclusive scan in place, by one workgroup; the total at SCAN_DATA[n]
void scan_block_sums(uint n) {
    uint t = gl_LocalInvocationID.x;
    uint nb = (n + SCAN_BLOCK - 1u) / SCAN_BLOCK;
    uvec4 carry = uvec4(0u);
    for (uint c = 0u; c < nb; c += 256u) {
        uint i = c + t;
        uvec4 v = i < nb ? block_sums[i] : uvec4(0u);
        s_scan[t] = v;
        barrier();
        scan_shared();
        uvec4 incl = s_scan[t];
        uvec4 chunk_total = s_scan[255];
        if (i < nb) block_sums[i] = carry + incl - v;
        carry += chunk_total;
        barrier();
    }
#ifdef SCAN_IN_BLOCK
    // position n: in the last block where n is no whole number of blocks (pass 1 stored it), else
    // the first of a block no workgroup ran
    if (t == 0u) {
        block_sums[nb] = carry;
        if (n % SCAN_BLOCK == 0u) store4(n, uvec4(0u));
    }
#else
    if (t == 0u) store4(n, carry);
#endif
}

#if SCAN_PASS == 1
// (its own count, not the state's: the level's reference scan runs beside the node scan)
#define LAST_WG_COUNTER REF_SCAN_DONE
#include "last_workgroup.glsl"
#endif
#ifdef SCAN_IN_BLOCK
#if SCAN_WIDTH != 2 || SCAN_PASS != 1 || !defined(SCAN_PRODUCE)
#error "SCAN_IN_BLOCK is a variant of the reference scan's pass 1"
#endif
shared uvec2 s_in[SCAN_BLOCK];
#endif

void main() {
#ifdef SCAN_PRODUCE_INIT
    // (what produce() reads from shared memory, in uniform control flow)
    produce_init();
#endif
    uint n = scan_count();
    uint t = gl_LocalInvocationID.x;
#if SCAN_PASS == 1
    // a block's sum does not depend on the order: neighbouring threads take neighbouring elements
    // (coalesced), unlike pass 3, where each thread scans a run of its own
    uint g = group_id();
#ifdef SCAN_IN_BLOCK
    // produced coalesced into shared memory, then scanned as pass 3 scans: a run of
    // SCAN_PER_THREAD consecutive elements a thread, one scan of the runs' sums across the
    // workgroup
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        uint i = g * SCAN_BLOCK + k * 256u + t;
        s_in[k * 256u + t] = i < n ? produce(i).xy : uvec2(0u);
    }
    barrier();
#ifdef SCAN_PRODUCE_FINISH
    // (what produce() left in shared memory, after the barrier)
    produce_finish();
#endif
    uvec2 v[SCAN_PER_THREAD];
    uvec2 sum = uvec2(0u);
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) { v[k] = s_in[t * SCAN_PER_THREAD + k]; sum += v[k]; }
    s_scan[t] = uvec4(sum, 0u, 0u);
    barrier();
    scan_shared();
    uvec2 run = s_scan[t].xy - sum;
    uint base = g * SCAN_BLOCK + t * SCAN_PER_THREAD;
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        if (base + k <= n) store4(base + k, uvec4(run, 0u, 0u));
        run += v[k];
    }
    // (a 2-D grid's padding and the block of position n alone write no sum: pass 2 writes block
    // nb's)
    if (t == 0u && g * SCAN_BLOCK < n) block_sums[g] = s_scan[255];
#else
    uvec4 sum = uvec4(0u);
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        uint i = g * SCAN_BLOCK + k * 256u + t;
#ifdef SCAN_PRODUCE
        if (i < n) {
            uvec4 x = produce(i);
            store4(i, x);
            sum += x;
        }
#else
        sum += load4(i, n);
#endif
    }
    s_scan[t] = sum;
    barrier();
    for (uint off = 128u; off > 0u; off >>= 1u) {
        if (t < off) s_scan[t] += s_scan[t + off];
        barrier();
    }
    if (t == 0u) block_sums[g] = s_scan[0];
#endif
    // pass 2 fused in: the workgroup that finishes last scans the sums
    if ((pc.flags & BUILD_FLAG_SCAN_FUSED) != 0u && last_workgroup()) scan_block_sums(n);
#elif SCAN_PASS == 2
    scan_block_sums(n);
#else
    uint g = group_id();
    uint base = g * SCAN_BLOCK + t * SCAN_PER_THREAD;
    if (g * SCAN_BLOCK >= n) return;   // (uniform over the workgroup)
#ifdef SCAN_SHORT
    // this block's offset: pass 1's sums of the blocks before it (g < 256 here)
    s_scan[t] = t < g ? block_sums[t] : uvec4(0u);
    barrier();
    for (uint off = 128u; off > 0u; off >>= 1u) {
        if (t < off) s_scan[t] += s_scan[t + off];
        barrier();
    }
    uvec4 offset = s_scan[0];
    barrier();
#else
    uvec4 offset = block_sums[g];
#endif
    uvec4 v[SCAN_PER_THREAD];
    uvec4 sum = uvec4(0u);
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) { v[k] = load4(base + k, n); sum += v[k]; }
    s_scan[t] = sum;
    barrier();
    scan_shared();
    uvec4 run = offset + s_scan[t] - sum;
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        if (base + k < n) store4(base + k, run);
        run += v[k];
    }
#ifdef SCAN_SHORT
    // the total: the last block's offset and its sum (elements past n loaded as 0)
    if (t == 255u && (g + 1u) * SCAN_BLOCK >= n) store4(n, offset + s_scan[255]);
#endif
#endif
}
