// scan_lb.glsl: the whole device-wide exclusive prefix sum in one dispatch, by decoupled look-back
// (Merrill and Garland, "Single-pass Parallel Prefix Scan with Decoupled Look-back", 2016): each
// workgroup takes a ticket (tiles are numbered in the order workgroups start, so a tile only ever
// waits on tiles that have started), computes and scans its 1024 elements with `produce`, publishes
// its sum, then walks back over the tiles before it, 256 at a time, adding their sums until it
// meets one that has published its inclusive prefix, and publishes its own. The level build uses it
// for the node scan (n_source 1, with the node counts: scan4_lb_counts) in place of the three passes of
// scan.glsl. (The reference scan by look-back was slower on the H100 and was removed.)
// Tiles live in scan_tiles, indexed by tile; a status names the ticket that wrote it, so no status
// from an earlier scan of the same build is mistaken for this one's (tickets only grow; the buffer
// is zeroed when a build starts). Forward progress between workgroups is not promised by Vulkan:
// a tile that waits too long flags BUILD_OVF_SCAN_STALL, publishes anyway (so nothing after it
// hangs), and the host re-runs the build with the 3-pass scans.
// Defines as for scan.glsl: SCAN_WIDTH, SCAN_DATA; the .comp defines produce() after the include.
// (With KD_TEST_HOOKS, a test-only variant, BUILD_FLAG_TEST_STALL makes every wait look for a
// ticket no tile has.)
#define SCAN_PRODUCE   // (declares produce())
#include "scan_common.glsl"

#define SCAN_LB_AGG 1u
#define SCAN_LB_INCL 2u
#define SCAN_LB_SPINS 1024u   // a tile waits at most SCAN_LB_SPINS^2 status reads for the tiles before it
#define SCAN_LB_TEST_SPINS 4u

shared uvec4 s_val[SCAN_BLOCK];
shared uint s_ticket;
shared uint s_stop[2];      // per step parity: the window's first entry that is no ready aggregate
shared uint s_done;

// the sums are written and read with atomics too: no ordering between plain and atomic accesses
// is then needed beyond the device scope of the atomics themselves
void publish(uint tile, uint ticket, uvec4 v, uint kind) {
    if (kind == SCAN_LB_AGG) {
        atomicExchange(scan_tiles[tile].agg.x, v.x); atomicExchange(scan_tiles[tile].agg.y, v.y);
        atomicExchange(scan_tiles[tile].agg.z, v.z); atomicExchange(scan_tiles[tile].agg.w, v.w);
    } else {
        atomicExchange(scan_tiles[tile].incl.x, v.x); atomicExchange(scan_tiles[tile].incl.y, v.y);
        atomicExchange(scan_tiles[tile].incl.z, v.z); atomicExchange(scan_tiles[tile].incl.w, v.w);
    }
    memoryBarrierBuffer();
    atomicExchange(scan_tiles[tile].status, ((ticket + 1u) << 2u) | kind);
}

void main() {
    uint n = scan_count();
    uint t = gl_LocalInvocationID.x;
    uint tiles = (n + SCAN_BLOCK - 1u) / SCAN_BLOCK;
    if (group_id() >= tiles) return;   // (the padding of a 2-D grid takes no ticket)
    if (t == 0u) s_ticket = atomicAdd(LB_TICKET, 1u);
    barrier();
    uint ticket = s_ticket;
    uint base = st.scan_base;
    uint tile = ticket - base;
    uint first = tile * SCAN_BLOCK;
    // produce coalesced (neighbouring threads, neighbouring elements) into shared memory
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        uint i = first + k * 256u + t;
        uvec4 x = uvec4(0u);
        if (i < n) x = produce(i);
        s_val[k * 256u + t] = x;
    }
    barrier();
    // each thread scans a run of SCAN_PER_THREAD consecutive elements
    uvec4 v[SCAN_PER_THREAD];
    uvec4 sum = uvec4(0u);
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) { v[k] = s_val[t * SCAN_PER_THREAD + k]; sum += v[k]; }
    s_scan[t] = sum;
    barrier();
    scan_shared();
    uvec4 incl = s_scan[t];
    uvec4 agg = s_scan[255];
    // the walk back reads a window of 256 tiles at once (thread w reads tile p - w): it adds the
    // ready aggregates nearest first and stops at the first inclusive prefix, or moves p past the
    // ready run and reads again. (All of a level's tiles start at once, so inclusive prefixes
    // spread back to front one window per step: a window of 32 left ~850-tile levels at ~55 us.)
    // The loop is uniform across the workgroup (barriers share each window): on lavapipe a lane
    // spinning alone in a loop was lost. s_scan, read into incl and agg above, holds the sums.
    if (t == 0u) publish(tile, ticket, agg, tile == 0u ? SCAN_LB_INCL : SCAN_LB_AGG);
    uvec4 excl = uvec4(0u);
    if (tile > 0u) {
        uint p = tile - 1u;
        bool done = false;
        // (the stall test waits for a ticket no tile has, SCAN_LB_TEST_SPINS^2 reads)
#ifdef KD_TEST_HOOKS
        bool test = (pc.flags & BUILD_FLAG_TEST_STALL) != 0u;
#else
        const bool test = false;
#endif
        uint spins = test ? SCAN_LB_TEST_SPINS : SCAN_LB_SPINS;
        uint want_off = test ? 1000000u : 1u;
        uint it = 0u;
        if (t == 0u) { s_stop[0] = 256u; s_stop[1] = 256u; }
        barrier();
        // lavapipe (gallivm) also ends any one loop after 65535 iterations: two nested loops
        for (uint round = 0u; round < spins && !done; ++round) {
            for (uint k = 0u; k < spins && !done; ++k) {
                uint slot = it & 1u;
                uint kind = 0u;   // 0: not ready (or before tile 0)
                uvec4 got = uvec4(0u);
                if (t <= p) {
                    uint q = p - t;
                    uint s = atomicAdd(scan_tiles[q].status, 0u);
                    if ((s >> 2u) == base + q + want_off) {   // tile q's ticket is base + q
                        memoryBarrierBuffer();
                        // (tile 0 publishes its inclusive prefix at once)
                        kind = q == 0u ? SCAN_LB_INCL : (s & 3u);
                        if (kind == SCAN_LB_INCL)
                            got = uvec4(atomicAdd(scan_tiles[q].incl.x, 0u), atomicAdd(scan_tiles[q].incl.y, 0u),
                                        atomicAdd(scan_tiles[q].incl.z, 0u), atomicAdd(scan_tiles[q].incl.w, 0u));
                        else
                            got = uvec4(atomicAdd(scan_tiles[q].agg.x, 0u), atomicAdd(scan_tiles[q].agg.y, 0u),
                                        atomicAdd(scan_tiles[q].agg.z, 0u), atomicAdd(scan_tiles[q].agg.w, 0u));
                    }
                    if (kind != SCAN_LB_AGG) atomicMin(s_stop[slot], t);
                }
                if (t == 0u) s_stop[slot ^ 1u] = 256u;
                barrier();
                // the window's first entry that is not a ready aggregate ends the run
                uint stop = s_stop[slot];
                s_scan[t] = (t < stop || (t == stop && kind == SCAN_LB_INCL)) ? got : uvec4(0u);
                if (t == stop) s_done = kind == SCAN_LB_INCL ? 1u : 0u;
                if (t == 0u && stop == 256u) s_done = 0u;
                barrier();
                for (uint off = 128u; off > 0u; off >>= 1u) {
                    if (t < off) s_scan[t] += s_scan[t + off];
                    barrier();
                }
                excl += s_scan[0];
                done = s_done != 0u;
                p -= done ? 0u : stop;   // (stop <= p unless done: tile 0 is inclusive)
                ++it;
                barrier();
            }
        }
        if (t == 0u) {
            if (!done) atomicOr(LB_STALL, BUILD_OVF_SCAN_STALL);
            publish(tile, ticket, excl + agg, SCAN_LB_INCL);
        }
    }
    if (t == 0u && tile == tiles - 1u) store4(n, excl + agg);   // the total, at SCAN_DATA[n]
    uvec4 run = excl + incl - sum;
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) { s_val[t * SCAN_PER_THREAD + k] = run; run += v[k]; }
    barrier();
    for (uint k = 0u; k < SCAN_PER_THREAD; ++k) {
        uint i = first + k * 256u + t;
        if (i < n) store4(i, s_val[k * 256u + t]);
    }
}
