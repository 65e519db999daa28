#version 460
// deform.comp: the animated scene's motion - each vertex of the rest pose is twisted about the
// vertical axis through the mesh's centre, by an angle that grows with height and swings with time.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Rest { float rest[]; };
layout(std430, binding = 1) writeonly buffer Moved { float moved[]; };
layout(push_constant) uniform Push {
    float angle;      // twist at the top, radians
    float center_x;
    float center_z;
    float y_min;
    float y_extent;
    uint vertex_count;
    uint pad0;
    uint pad1;
} pc;

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= pc.vertex_count) return;
    vec3 p = vec3(rest[3u * i], rest[3u * i + 1u], rest[3u * i + 2u]);
    float h = pc.y_extent > 0.0 ? (p.y - pc.y_min) / pc.y_extent : 0.0;
    float a = pc.angle * h;
    float c = cos(a), s = sin(a);
    vec2 q = vec2(p.x - pc.center_x, p.z - pc.center_z);
    moved[3u * i] = pc.center_x + c * q.x - s * q.y;
    moved[3u * i + 1u] = p.y;
    moved[3u * i + 2u] = pc.center_z + s * q.x + c * q.y;
}
