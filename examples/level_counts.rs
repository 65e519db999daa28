//! level_counts: how many levels the GPU builder's level loop would run if every node of at most N
//! references went to a per-workgroup stage instead (the subtree pass takes N = 64 today), from
//! the CPU reference's tree (the same decisions as the GPU builder's: its twin): a node's
//! references are the distinct triangles of the leaves below it (the builders send every
//! reference to at least one child). For issue 19's question of how large a node that stage
//! should take; BENCHMARKS.md (twenty-second session) has the figures.
//!
//! `cargo run --release --example level_counts -- SCENE.obj.gz ...`
use kdtree_vk::kdtree::KdNode;
/// Post-order: (depth, distinct triangles | 1 << 40 for an interior node) of every node below `i`.
fn walk(
    n: &[KdNode],
    refs: &[u32],
    i: usize,
    depth: u32,
    out: &mut Vec<(u32, usize)>,
) -> std::collections::BTreeSet<u32> {
    let nd = n[i];
    if nd.b & 3 == 3 {
        let (f, c) = (nd.a as usize, (nd.b >> 2) as usize);
        let s: std::collections::BTreeSet<u32> = refs[f..f + c].iter().copied().collect();
        out.push((depth, s.len()));
        return s;
    }
    let below = (nd.b >> 2) as usize;
    let mut a = walk(n, refs, below, depth + 1, out);
    let b = walk(n, refs, below + 1, depth + 1, out);
    a.extend(b);
    out.push((depth, a.len() | (1 << 40)));
    a
}
fn main() {
    for p in std::env::args().skip(1) {
        let m = kdtree_vk::scene::load(std::path::Path::new(&p)).unwrap();
        let t = kdtree_vk::kdtree::cpu::build(&m, &Default::default());
        let mut out = Vec::new();
        walk(&t.nodes, &t.refs, 0, 0, &mut out);
        let mut line =
            format!("{:24} tris {:7} depth {:2}", p.rsplit('/').next().unwrap(), m.triangle_count(), t.max_depth);
        for n in [64usize, 128, 256, 512, 1024, 2048, 4096] {
            // interior nodes with more than n references: the level loop splits them
            let lv = out
                .iter()
                .filter(|&&(_, c)| c >> 40 == 1 && (c & ((1 << 40) - 1)) > n)
                .map(|&(d, _)| d + 1)
                .max()
                .unwrap_or(0);
            let cnt = out.iter().filter(|&&(_, c)| c >> 40 == 1 && (c & ((1 << 40) - 1)) > n).count();
            line += &format!(" | {n}: {lv} lv {cnt} nd");
        }
        println!("{line}");
    }
}
