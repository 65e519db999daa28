// produce_treelet.glsl: the treelet pass's scan input, per pair: a top pair's cluster size in
// pairs (build_treelet.glsl), 0 for every other pair. Included after scan.glsl by
// scan2_p1_treelet (n_source 4: the pairs the init pass counted).
#include "build_treelet.glsl"
void produce_init() {
    treelet_levels();
}
uvec4 produce(uint p) {
    if (!treelet_top(p)) return uvec4(0u);
    uint pairs[7], upper, child_slot[6];
    return uvec4(treelet_cluster(p, pairs, upper, child_slot), 0u, 0u, 0u);
}
