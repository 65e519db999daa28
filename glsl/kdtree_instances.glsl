// kdtree_instances.glsl: two-level traversal, for the built-in ray cast (trace_instances.comp) and
// for an engine's own shaders. A top-level BVH over instances (built every frame by tlas.glsl) leads
// to each instance's mesh tree (kdtree_trace.glsl's `kd_trace_view`), traced with the ray moved into
// the instance's object space.
//
// Bindings, after kdtree_trace.glsl's (which must be included first, with KD_LEAF_TRIS: a mesh set
// always has its leaf triangles):
//   KD_INST_BINDING + 0: meshes    { KdMeshInfo meshes[]; }
//   KD_INST_BINDING + 1: top level { TlasHeader header; TlasNode nodes[]; }
//   KD_INST_BINDING + 2: instances { KdInstanceGpu instances[]; }  (prepared by the top-level build)
//
// Robustness:
// * the ray is moved into object space once per instance, and every triangle of the instance is tested
//   against that one ray: the watertight test's guarantee (no ray through a shared edge slips between
//   its two triangles) holds within an instance whatever the transform. Across instances it cannot:
//   two instances' copies of a shared edge are different rays' edges after rounding;
// * t is the same parameter in both spaces (the transform is affine), so one `closest` bounds the
//   search across instances;
// * instance bounds are rounded outward when built and the box tests carry the tree's slack, so
//   rounding can only add work, never lose a hit; an empty box (bmin > bmax) is never entered.
#ifndef KD_INSTANCES_GLSL
#define KD_INSTANCES_GLSL
#ifndef KD_TRACE_GLSL
#error "include kdtree_trace.glsl (with KD_LEAF_TRIS) before kdtree_instances.glsl"
#endif
#ifndef KD_LEAF_TRIS
#error "kdtree_instances.glsl needs KD_LEAF_TRIS (a mesh set's leaf triangles)"
#endif
#ifndef KD_INST_BINDING
#define KD_INST_BINDING (KD_BINDING + 7)
#endif

layout(std430, set = KD_SET, binding = KD_INST_BINDING + 0) readonly buffer KdMeshBuf { KdMeshInfo kd_meshes[]; };
layout(std430, set = KD_SET, binding = KD_INST_BINDING + 1) readonly buffer KdTlasBuf {
    TlasHeader kd_tlas;
    TlasNode kd_tlas_nodes[];
};
layout(std430, set = KD_SET, binding = KD_INST_BINDING + 2) readonly buffer KdInstBuf { KdInstanceGpu kd_instances[]; };

KdView kd_mesh_view(uint mesh) {
    KdMeshInfo m = kd_meshes[mesh];
    return KdView(m.bmin.xyz, m.node_base, m.bmax.xyz, m.node_count, m.ref_base, m.ref_count, m.tri_base,
                  m.tri_count, m.vert_base);
}

// The instance's triangle `prim` (its mesh's own id) in world space, f32 (for shading).
void kd_instance_triangle(uint instance, uint prim, out vec3 a, out vec3 b, out vec3 c) {
    KdInstanceGpu ins = kd_instances[instance];
    kd_triangle_in(kd_mesh_view(ins.mesh), prim, a, b, c);
    mat3x4 m = mat3x4(ins.o2w0, ins.o2w1, ins.o2w2);   // rows as columns: p * m = M (p, 1)
    a = vec4(a, 1.0) * m;
    b = vec4(b, 1.0) * m;
    c = vec4(c, 1.0) * m;
}

// The triangle's index in the mesh set (colours and other per-triangle data of the set).
uint kd_instance_tri_index(uint instance, uint prim) {
    return kd_meshes[kd_instances[instance].mesh].tri_base + prim;
}

// Entry distance of the ray into the box within [t0, t1], or false; an empty box is never entered.
bool kd_box_enter(vec3 bmin, vec3 bmax, vec3 o, vec3 d, vec3 inv_d, float t0, float t1, out float t_enter) {
    t_enter = t0;
    if (!(bmin.x <= bmax.x && bmin.y <= bmax.y && bmin.z <= bmax.z)) return false;
    // (components by kd_pick: the loop's index is a run-time one unless the compiler unrolls it)
    for (uint k = 0u; k < 3u; ++k) {
        float dk = KD_PICK(d, k), ok = KD_PICK(o, k), lo = KD_PICK(bmin, k), hi = KD_PICK(bmax, k);
        if (dk == 0.0) {
            if (ok < lo || ok > hi) return false;
        } else {
            float ta = ((dk > 0.0 ? lo : hi) - ok) * KD_PICK(inv_d, k);
            float tb = ((dk > 0.0 ? hi : lo) - ok) * KD_PICK(inv_d, k);
            t0 = max(t0, ta - abs(ta) * KD_T_SLACK);
            t1 = min(t1, tb + abs(tb) * KD_T_SLACK);
        }
    }
    t_enter = t0;
    return t0 <= t1;
}

#ifdef KD_REFINE_T
// The closest hit's distance against the world ray: the object-space ray was rounded when moved
// (an absolute error of about eps * |o| in t, large against a short hit), so the triangle is moved
// to world space instead, in float-float through the instance's own object-to-world rows (exact as
// given, as the f64 reference takes them), and t refined there (kd_refine_t_ff).
float kd_refine_instance_t(vec3 o, vec3 d, KdInstanceGpu ins, uint prim, float t) {
    vec3 v[3];
    kd_triangle_in(kd_mesh_view(ins.mesh), prim, v[0], v[1], v[2]);
    vec4 rows[3] = vec4[3](ins.o2w0, ins.o2w1, ins.o2w2);
    vec2 w[3][3];
    for (uint q = 0u; q < 3u; ++q) {
        for (uint k = 0u; k < 3u; ++k) {
            vec2 acc = vec2(rows[k].w, 0.0);
            for (uint j = 0u; j < 3u; ++j) acc = kd_ff_add(acc, kd_ff_two_prod(rows[k][j], v[q][j]));
            w[q][k] = acc;
        }
    }
    return kd_refine_t_ff(o, d, w[0], w[1], w[2], t);
}
#endif

// Closest (or, with TRACE_FLAG_ANY_HIT, any) hit of the world-space ray (o, d) in (tmin, tmax) over
// the instances whose mask shares a bit with `mask`; TRACE_FLAG_CULL_BACK skips back faces (in object
// space, as the mesh is wound). Returns the mesh's primitive id with `instance`, KD_MISS or KD_FAULT.
uint kd_trace_instances(vec3 o, vec3 d, float tmin, float tmax, uint flags, uint mask, out uint instance,
                        out float t_hit, out vec2 uv_hit) {
    instance = KD_MISS;
    t_hit = -1.0;
    uv_hit = vec2(0.0);
    uint n = kd_tlas.instance_count;
    uint mesh_count = kd_tlas.mesh_count;
    vec3 inv_d = vec3(d.x != 0.0 ? 1.0 / d.x : 0.0, d.y != 0.0 ? 1.0 / d.y : 0.0, d.z != 0.0 ? 1.0 / d.z : 0.0);
    if (n == 0u) return KD_MISS;
    uint stack_ref[KD_STACK_SIZE];
    float stack_t[KD_STACK_SIZE];
    int sp = 0;
    uint cur = kd_tlas.root;
    float closest = tmax;
    uint prim_hit = KD_MISS;
    for (uint step = 0u; step < KD_MAX_STEPS; ++step) {
        if ((cur & TLAS_LEAF) != 0u) {
            uint ii = cur & ~TLAS_LEAF;
            if (ii >= n) return KD_FAULT;
            KdInstanceGpu ins = kd_instances[ii];
            if (ins.valid != 0u && (ins.mask & mask) != 0u) {
                if (ins.mesh >= mesh_count) return KD_FAULT;
                vec3 oo = vec3(dot(ins.w2o0.xyz, o) + ins.w2o0.w, dot(ins.w2o1.xyz, o) + ins.w2o1.w,
                               dot(ins.w2o2.xyz, o) + ins.w2o2.w);
                vec3 dd = vec3(dot(ins.w2o0.xyz, d), dot(ins.w2o1.xyz, d), dot(ins.w2o2.xyz, d));
                float t;
                vec2 uv;
                uint p = kd_trace_view(kd_mesh_view(ins.mesh), oo, dd, tmin, closest, flags, t, uv);
                if (p == KD_FAULT) return KD_FAULT;
                if (p != KD_MISS) {
                    closest = t;
                    prim_hit = p;
                    instance = ii;
                    t_hit = t;
                    uv_hit = uv;
                    if ((flags & TRACE_FLAG_ANY_HIT) != 0u) return p;
                }
            }
        } else {
            if (n < 2u || cur >= n - 1u) return KD_FAULT;
            TlasNode nd = kd_tlas_nodes[cur];
            float tl, tr;
            bool hl = kd_box_enter(nd.lmin.xyz, nd.lmax.xyz, o, d, inv_d, tmin, closest, tl);
            bool hr = kd_box_enter(nd.rmin.xyz, nd.rmax.xyz, o, d, inv_d, tmin, closest, tr);
            uint lc = floatBitsToUint(nd.lmin.w), rc = floatBitsToUint(nd.rmin.w);
            if (hl && hr) {
                if (sp >= KD_STACK_SIZE) return KD_FAULT;
                // the nearer child first, the other for later with its entry distance
                bool left_first = tl <= tr;
                stack_ref[sp] = left_first ? rc : lc;
                stack_t[sp] = left_first ? tr : tl;
                ++sp;
                cur = left_first ? lc : rc;
                continue;
            } else if (hl) {
                cur = lc;
                continue;
            } else if (hr) {
                cur = rc;
                continue;
            }
        }
        // the next pushed subtree whose entry can still hold a closer hit
        bool found = false;
        while (sp > 0) {
            --sp;
            if (stack_t[sp] <= closest) {
                cur = stack_ref[sp];
                found = true;
                break;
            }
        }
        if (!found) {
#ifdef KD_REFINE_T
            if (prim_hit != KD_MISS) t_hit = kd_refine_instance_t(o, d, kd_instances[instance], prim_hit, t_hit);
#endif
            return prim_hit;
        }
    }
    return KD_FAULT;
}

#endif
