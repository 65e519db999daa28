#version 460
// scan2_p3.comp: instantiation of scan.glsl (scan_refs, pass 3).
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#define SCAN_PASS 3
#include "scan.glsl"
