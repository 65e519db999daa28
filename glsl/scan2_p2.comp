#version 460
// scan2_p2.comp: instantiation of scan.glsl (scan_refs, pass 2).
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#define SCAN_PASS 2
#include "scan.glsl"
