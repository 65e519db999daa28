#version 460
// clock_probe.comp: a fixed chain of dependent arithmetic a thread and nothing else (no loads; one
// store, so the chain is live), for the benchmark's clock warm-up and probe (src/bench/clock.rs):
// its GPU time scales with the inverse of the SM clock alone.
layout(local_size_x = 256) in;
layout(std430, binding = 0) writeonly buffer Out { float v[]; };
layout(push_constant) uniform Push { uint iterations; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    float x = float(i & 1023u) * 1e-3, y = 1.0;
    for (uint k = 0u; k < pc.iterations; ++k) {
        // (a contraction: x stays bounded, y cycles through [0.25, 1])
        x = x * 0.9990234375 + y;  // 1 - 1/1024
        y = y * 0.5 + 0.375;
    }
    v[i] = x + y;
}
