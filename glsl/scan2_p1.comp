#version 460
// scan2_p1.comp: instantiation of scan.glsl (scan_refs, pass 1).
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#define SCAN_PASS 1
#include "scan.glsl"
