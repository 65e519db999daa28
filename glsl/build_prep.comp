#version 460
// build_prep.comp: per triangle - bounds, the zero-area test (the vertices exactly collinear, the
// same rule as Mesh::is_degenerate: exact_collinear.glsl), index and finiteness checks, a valid flag
// for compaction, and the root cell as a reduction over valid triangles (shared-memory atomics, then
// one global atomic each): prep_triangle, build_prep.glsl. (With `Tuning::prep_scan` the valid
// triangles' scan computes it instead: produce_prep.glsl.)
layout(local_size_x = 256) in;
#include "build_common.glsl"
#include "build_prep.glsl"

void main() {
    prep_init();
    uint i = thread_id();
    if (i < pc.tri_count) scan_refs[i] = uvec2(prep_triangle(i) ? 1u : 0u, 0u);
    barrier();
    prep_finish();
}
