// exact_probe.glsl (tests only, feature test-hooks): `kd_div_rn` of kdtree_trace.glsl on pairs of
// f32 bit patterns, so a test can compare it bit for bit with IEEE division on the CPU.
#include "kdtree_trace.glsl"
layout(local_size_x = 64) in;
// bindings 0..3 are the include's tree buffers (unused here)
layout(std430, binding = 4) readonly buffer ProbeIn { uint probe_in[]; };
layout(std430, binding = 5) writeonly buffer ProbeOut { uint probe_out[]; };
layout(push_constant) uniform ProbePush { uint count; } pp;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pp.count) return;
    float x = uintBitsToFloat(probe_in[2u * i]), y = uintBitsToFloat(probe_in[2u * i + 1u]);
    probe_out[i] = floatBitsToUint(kd_div_rn(x, y));
}
