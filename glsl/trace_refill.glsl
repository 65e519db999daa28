// trace_refill.glsl (trace.glsl with KD_REFILL: the benchmark's `trace=refill`, `trace=f64refill`):
// the trace kernel with each subgroup tracing a batch of KD_REFILL_BATCH rays a lane, a lane that
// finishes its ray taking the batch's next one at once (Aila and Laine's persistent threads, within a
// subgroup and without a global counter). Why: a warp of one ray a lane issues as long as its longest
// ray, and the shipped kernel's lanes idle for the rest (lane use 0.38-0.66 on the dragon's rays,
// BENCHMARKS.md); here they work until the batch's last rays. Each ray is traced by one lane through
// the shipped loop's steps in their order: the same hits, bit for bit. The host launches one thread
// for KD_REFILL_BATCH rays (`TraceBinds::rays_per_thread`).
#ifndef KD_LEAF_TRIS
#error "trace=refill reads the leaf triangles"
#endif
#ifdef KD_COUNT
#error "trace=refill has no counting kernel"
#endif

#ifndef KD_REFILL_BATCH
#define KD_REFILL_BATCH TRACE_REFILL_BATCH
#endif

// The ray of index `gi` (trace.glsl's rules): its index in the hits, and whether there is one.
bool kd_rf_ray(uint gi, out uint i, out vec3 o, out vec3 d, out float tmin, out float tmax) {
    i = gi; o = vec3(0.0); d = vec3(0.0, 0.0, 1.0); tmin = 0.0; tmax = -1.0;
    if (pc.mode == TRACE_MODE_CAMERA) {
        uint tiles_x = (pc.width + 7u) / 8u;
        uint tile = gi / 64u, k = gi % 64u;
        uint x = (tile % tiles_x) * 8u + k % 8u, y = (tile / tiles_x) * 8u + k / 8u;
        if (x >= pc.width || y >= pc.height) return false;
        i = y * pc.width + x;
        o = pc.eye.xyz;
        d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
        tmax = 3.0e38;
        return true;
    }
    if (gi >= pc.ray_count) return false;
    Ray r = rays[gi];
    o = r.org_tmin.xyz; tmin = r.org_tmin.w;
    d = r.dir_tmax.xyz; tmax = r.dir_tmax.w;
    return true;
}

// the rays a launch covers: camera rays in whole 8x8 tiles (trace_threads), else the buffer's
uint kd_rf_count() {
    return pc.mode == TRACE_MODE_CAMERA ? ((pc.width + 7u) / 8u) * ((pc.height + 7u) / 8u) * 64u : pc.ray_count;
}

bool kd_rf_none(bool b) { return subgroupAdd(b ? 1u : 0u) == 0u; }

void main() {
    uint lane = gl_SubgroupInvocationID;
    bool any_hit = (pc.flags & TRACE_FLAG_ANY_HIT) != 0u;
    bool cull_back = (pc.flags & TRACE_FLAG_CULL_BACK) != 0u;
    KdView view = kd_root_view();
    uint node_count = view.node_count, ref_count = view.ref_count, tri_count = view.tri_count;
    // the subgroup's batch: KD_REFILL_BATCH rays a lane, consecutive
    uint sg = (gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x) * gl_NumSubgroups + gl_SubgroupID;
    uint batch_end = min((sg + 1u) * gl_SubgroupSize * KD_REFILL_BATCH, kd_rf_count());
    uint next = min(sg * gl_SubgroupSize * KD_REFILL_BATCH, batch_end);  // (subgroup-uniform)

    // the lane's ray and its traversal state (kd_trace_view's, between two of its steps)
    bool busy = false;
    uint gi = 0u, i = 0u;
    vec3 o = vec3(0.0), d = vec3(0.0, 0.0, 1.0), inv_d = vec3(0.0);
    float tmin = 0.0, tmax = -1.0, closest = 0.0, t_hit = -1.0, tn = 0.0, tf = 0.0;
    KdRayPre pre = KdRayPre(0u, 1u, 2u, 0.0, 0.0, 1.0);
    uint prim_hit = KD_MISS;
    vec2 uv_hit = vec2(0.0);
    KdNode nd = KdNode(0u, KD_LEAF);
    int sp = 0;
    uint step = 0u;
    uint stack_node[KD_STACK_SIZE];
    float stack_t0[KD_STACK_SIZE];
    float stack_t1[KD_STACK_SIZE];

    for (uint it = 0u; it < KD_MAX_STEPS; ++it) {
        // 1. idle lanes take the batch's next rays, in lane order; a ray with nothing to trace is
        // written at once and its lane stays idle for the next round
        bool idle = !busy;
        uint rank = subgroupExclusiveAdd(idle ? 1u : 0u);
        uint taken = min(subgroupAdd(idle ? 1u : 0u), batch_end - next);
        if (idle && rank < taken) {
            gi = next + rank;
            bool valid = kd_rf_ray(gi, i, o, d, tmin, tmax);
            t_hit = -1.0; uv_hit = vec2(0.0); prim_hit = KD_MISS;
            if (valid && !(tmax >= tmin)) {
                hits[i] = Hit(-1.0, KD_SKIPPED, 0.0, 0.0);
            } else if (valid) {
                // clip to the root cell (kd_trace_view's rule)
                float t0 = tmin, t1 = tmax;
                bool miss = !(view.bmin.x <= view.bmax.x) || node_count == 0u;
                for (uint k = 0u; k < 3u; ++k) {
                    float lo = view.bmin[k], hi = view.bmax[k];
                    if (d[k] == 0.0) {
                        if (o[k] < lo || o[k] > hi) miss = true;
                        inv_d[k] = 0.0;
                    } else {
                        inv_d[k] = 1.0 / d[k];
                        float ta = (lo - o[k]) * inv_d[k];
                        float tb = (hi - o[k]) * inv_d[k];
                        if (ta > tb) { float sw = ta; ta = tb; tb = sw; }
                        t0 = max(t0, ta - abs(ta) * KD_T_SLACK);
                        t1 = min(t1, tb + abs(tb) * KD_T_SLACK);
                    }
                }
                if (miss || !(t0 <= t1)) {
                    hits[i] = Hit(-1.0, KD_MISS, 0.0, 0.0);
                } else {
                    pre = kd_ray_pre(d);
                    closest = tmax; tn = t0; tf = t1;
                    sp = 0; step = 0u;
                    nd = kd_fetch(view, 0u);
                    busy = true;
                }
            }
        }
        next += taken;
        if (kd_rf_none(busy) && next >= batch_end) break;

        // 2. a leaf's worth of each busy lane's ray: down to a leaf, its tests, the pop
        if (busy) {
            bool fault = false, done = false;
            uint kind = nd.b & 3u;
            while (kind != KD_LEAF) {
                uint axis = kind;
                uint below = nd.b >> 2;
                float split = uintBitsToFloat(nd.a);
                float oa = o[axis], da = d[axis];
                bool below_first = (oa < split) || (oa == split && da <= 0.0);
                uint near_c = below_first ? below : below + 1u;
                uint far_c = below_first ? below + 1u : below;
                bool go_near, go_far;
                float near_t1 = tf, far_t0 = tn;
                if (da == 0.0) {
                    go_near = true;
                    go_far = (oa == split);
                } else {
                    float tp = (split - oa) * inv_d[axis];
                    float slack = abs(tp) * KD_T_SLACK;
                    if (tp <= 0.0) {
                        go_near = true;
                        go_far = false;
                    } else {
                        near_t1 = min(tf, tp + slack);
                        far_t0 = max(tn, tp - slack);
                        go_near = near_t1 >= tn;
                        go_far = far_t0 <= tf;
                    }
                }
                uint nx;
                if (go_near && go_far) {
                    if (sp >= KD_STACK_SIZE || below + 1u >= node_count) { fault = true; break; }
                    stack_node[sp] = far_c; stack_t0[sp] = far_t0; stack_t1[sp] = tf;
                    ++sp;
                    nx = near_c; tf = near_t1;
                } else if (go_near) {
                    nx = near_c; tf = near_t1;
                } else if (go_far) {
                    nx = far_c; tn = far_t0;
                } else {
                    break;
                }
                if (nx >= node_count) { fault = true; break; }
                nd = kd_fetch(view, nx);
                ++step;
                if (step >= KD_MAX_STEPS) { fault = true; break; }
                kind = nd.b & 3u;
            }
            if (!fault && kind == KD_LEAF) {
                uint first = nd.a;
                uint count = nd.b >> 2;
                if (first > ref_count || count > ref_count - first) fault = true;
                for (uint k = 0u; k < count && !fault; ++k) {
                    uint cell = 3u * (view.ref_base + first + k);
                    uvec4 c0 = kd_leaf_tris[cell];
                    uvec4 c1 = kd_leaf_tris[cell + 1u];
                    uvec4 c2 = kd_leaf_tris[cell + 2u];
                    uint prim = c0.w;
                    if (prim >= tri_count) { fault = true; break; }
                    vec3 v0 = uintBitsToFloat(c0.xyz), v1 = uintBitsToFloat(c1.xyz), v2 = uintBitsToFloat(c2.xyz);
                    float t;
                    vec2 uv;
                    if (kd_intersect_cull(o, pre, v0, v1, v2, tmin, closest, cull_back, t, uv)) {
                        closest = t;
                        prim_hit = prim;
                        t_hit = t;
                        uv_hit = uv;
                        if (any_hit) { done = true; break; }
                    }
                }
            }
            if (fault) {
                prim_hit = KD_FAULT;
                done = true;
            }
            if (!done) {
                // pop the next node whose interval can still hold a closer hit
                done = true;
                while (sp > 0) {
                    --sp;
                    if (stack_t0[sp] <= closest) {
                        uint px = stack_node[sp];
                        if (px >= node_count) { prim_hit = KD_FAULT; break; }
                        nd = kd_fetch(view, px);
                        tn = stack_t0[sp]; tf = stack_t1[sp];
                        done = false;
                        break;
                    }
                }
            }
            if (done) {
                busy = false;
                float t = t_hit;
#ifdef KD_REFINE_T
                // (kd_trace_view returns an any-hit ray's first hit, and a fault, unrefined)
                if (prim_hit < KD_SKIPPED && !any_hit) t = kd_refine_t(view, o, d, prim_hit, t);
#endif
                hits[i] = prim_hit < KD_SKIPPED ? Hit(t, prim_hit, uv_hit.x, uv_hit.y) : Hit(t, prim_hit, 0.0, 0.0);
            }
        }
    }
}
