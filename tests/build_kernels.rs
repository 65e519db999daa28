//! Each GPU builder pass against its CPU twin, on random inputs, including sizes that are not
//! multiples of the workgroup size and sizes above one dispatch's group limit.
mod common;

#[cfg(not(feature = "test-hooks"))]
#[test]
fn needs_the_test_hooks_feature() {
    panic!("the single-pass tests need the test hooks: run with --features test-hooks (the README's test command)");
}

#[cfg(feature = "test-hooks")]
mod with_hooks {
    use super::common::*;
    use kdtree_vk::kernels::build::passes;
    use kdtree_vk::scene::Mesh;
    use rand::{Rng, SeedableRng};

    #[test]
    fn prep_matches_cpu() {
        let Some(g) = gpu() else { return };
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        for n in [1usize, 255, 257, 300, 511, 600, 1000, 5000] {
            let m = shapes::random_soup(&mut rng, n);
            let (bounds, valid, rmin, rmax, ov) = passes::prep(&g.ctx, g.kernels.build(), &m).unwrap();
            assert_eq!(ov, 0);
            let unwritten: Vec<usize> = (0..n).filter(|&i| bounds[i][0][0].to_bits() == 0xDEADBEEF).collect();
            assert!(
                unwritten.is_empty(),
                "n={n}: {} unwritten, first {:?}",
                unwritten.len(),
                &unwritten[..unwritten.len().min(20)]
            );
            let mut root = kdtree_vk::scene::Aabb::EMPTY;
            for i in 0..n {
                let b = m.tri_bounds(i);
                assert_eq!(&bounds[i][0][..3], &b.min.to_array()[..], "tri {i}");
                assert_eq!(&bounds[i][1][..3], &b.max.to_array()[..], "tri {i}");
                let deg = m.is_degenerate(i);
                assert_eq!(valid[i], (!deg) as u32, "tri {i} degenerate {deg}");
                if !deg {
                    root = root.union(&b);
                }
            }
            assert_eq!(rmin, root.min.to_array());
            assert_eq!(rmax, root.max.to_array());
        }
    }

    #[test]
    fn prep_zero_area_rule_is_exact_over_the_whole_f32_range() {
        // the GPU's f32 filter and integer sums against triangles collinear or not by construction
        let Some(g) = gpu() else { return };
        let mut rng = rand::rngs::StdRng::seed_from_u64(16);
        let (m, truth) = shapes::collinearity_cases(&mut rng, 20_000);
        let (_, valid, _, _, ov) = passes::prep(&g.ctx, g.kernels.build(), &m).unwrap();
        assert_eq!(ov, 0);
        let wrong: Vec<usize> = (0..truth.len()).filter(|&i| (valid[i] == 0) != truth[i]).collect();
        assert!(wrong.is_empty(), "{} wrong, first {:?}", wrong.len(), &wrong[..wrong.len().min(10)]);
        assert!(valid.iter().all(|&v| v <= 1));
    }

    #[test]
    fn shear_division_is_correctly_rounded() {
        // kd_div_rn against IEEE division on the CPU, bit for bit: random bit patterns over every
        // exponent (denormals included), results that overflow, underflow to denormals or round to
        // zero, ties, and the shear's own 1 / d
        let Some(g) = gpu() else { return };
        let mut rng = rand::rngs::StdRng::seed_from_u64(18);
        let finite = |rng: &mut rand::rngs::StdRng| loop {
            let x = f32::from_bits(rng.gen());
            if x.is_finite() {
                return x;
            }
        };
        let mut pairs: Vec<(f32, f32)> = Vec::new();
        for _ in 0..100_000 {
            let (x, y) = (finite(&mut rng), finite(&mut rng));
            if y != 0.0 {
                pairs.push((x, y));
            }
        }
        for _ in 0..50_000 {
            // quotients of ordinary size, as ray directions give
            let (x, y) = (rng.gen_range(-1.0..1.0f32), rng.gen_range(-1.0..1.0f32));
            if y != 0.0 {
                pairs.push((x, y));
                pairs.push((1.0, y));
            }
        }
        let tiny = f32::from_bits(1);
        pairs.extend([
            (0.0, 3.0),
            (-0.0, 3.0),
            (f32::MAX, 0.5),
            (f32::MIN_POSITIVE, 2.0),
            (f32::MIN_POSITIVE, 3.0),
            (tiny, 2.0),
            (tiny * 3.0, 2.0),
            (tiny, 1.5),
            (1.0, f32::MAX),
            (1.0, 3.0),
            (-1.0, 3.0),
            (tiny, tiny),
            (f32::MAX, tiny),
        ]);
        // as shipped, and with the fast path's estimate skewed (its corrections exercised)
        for skew in [false, true] {
            let got = passes::div_rn(&g.ctx, &pairs, skew).unwrap();
            let bad: Vec<String> = pairs
                .iter()
                .zip(&got)
                .filter(|((x, y), &q)| q != (x / y).to_bits())
                .take(10)
                .map(|((x, y), &q)| format!("{x:e} / {y:e}: GPU {:e} ({q:#x}), IEEE {:e}", f32::from_bits(q), x / y))
                .collect();
            assert!(bad.is_empty(), "skew {skew}: {bad:#?}");
        }
    }

    /// `got` (n + 1 values, the last the total) against the exclusive prefix sums of `data`.
    fn check_exclusive_scan<const W: usize>(what: &str, data: &[[u32; W]], got: &[[u32; W]]) {
        assert_eq!(got.len(), data.len() + 1, "{what}: the scan and its total");
        let mut acc = [0u32; W];
        for (i, g) in got.iter().enumerate() {
            assert_eq!(*g, acc, "{what} n={} i={i}", data.len());
            if let Some(d) = data.get(i) {
                acc.iter_mut().zip(d).for_each(|(a, x)| *a += x);
            }
        }
    }

    #[test]
    fn scans_match_cpu() {
        // the 3-pass scans and the fused 2-pass ones (pass 2 in pass 1's last workgroup) at any
        // size (300,001 elements: 293 blocks, two chunks of block sums for pass 2's loop); the
        // SCAN_SHORT ones up to BUILD_SCAN_SHORT_MAX, its edges among the sizes (255 and 256
        // blocks, a partial last block)
        use kdtree_vk::gpu_types::BUILD_SCAN_SHORT_MAX as SHORT;
        let Some(g) = gpu() else { return };
        let k = g.kernels.build();
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let sizes = [1usize, 7, 1023, 1024, 1025, 70_000, 255 * 1024, SHORT as usize - 1, SHORT as usize, 300_001];
        for n in sizes {
            let short = n <= SHORT as usize;
            let data: Vec<[u32; 2]> = (0..n).map(|_| [rng.gen_range(0..3), rng.gen_range(0..100)]).collect();
            check_exclusive_scan("scan2", &data, &passes::scan2(&g.ctx, k, &data).unwrap());
            check_exclusive_scan("scan2_fused", &data, &passes::scan2_fused(&g.ctx, k, &data).unwrap());
            if short {
                check_exclusive_scan("scan2_short", &data, &passes::scan2_short(&g.ctx, k, &data).unwrap());
            }
            let data: Vec<[u32; 4]> =
                (0..n).map(|_| [rng.gen_range(0..3), rng.gen_range(0..100), 1, rng.gen_range(0..5)]).collect();
            check_exclusive_scan("scan4", &data, &passes::scan4(&g.ctx, k, &data).unwrap());
            check_exclusive_scan("scan4_fused", &data, &passes::scan4_fused(&g.ctx, k, &data).unwrap());
            if short {
                check_exclusive_scan("scan4_short", &data, &passes::scan4_short(&g.ctx, k, &data).unwrap());
            }
        }
    }

    use kdtree_vk::gpu_types::{
        BuildNode, KdNode, BUILD_BIN_INLINE, BUILD_BIN_INLINE_MAX, BUILD_BIN_STRIDE, BUILD_NONE, BUILD_SMALL,
        BUILD_TINY_MAX,
    };
    use kdtree_vk::kernels::build_twin as twin;
    use kdtree_vk::scene::Aabb;

    /// A level of `cells^3` nodes over a random mesh (plus empty and one-ref nodes), refs grouped by node.
    fn make_level(rng: &mut impl Rng, mesh: &Mesh, cells: usize) -> (Vec<BuildNode>, Vec<(u32, u32)>) {
        let bounds = twin::tri_bounds(mesh);
        let mut root = Aabb::EMPTY;
        for b in &bounds {
            root = root.union(b);
        }
        let ext = root.extent() / cells as f32;
        let mut nodes = Vec::new();
        let mut refs = Vec::new();
        let mut slot = 0;
        for i in 0..cells * cells * cells {
            let c = glam::Vec3::new((i % cells) as f32, ((i / cells) % cells) as f32, (i / cells / cells) as f32);
            let lo = root.min + ext * c;
            let hi = lo + ext;
            let cell = Aabb { min: lo, max: hi };
            let first = refs.len() as u32;
            // some nodes get one ref, some a few (the one-thread split path: up to BUILD_TINY_MAX, and
            // just above it), the rest all that touch the cell
            let limit = match rng.gen_range(0..6) {
                0 => 1,
                1 => rng.gen_range(2..=BUILD_TINY_MAX + 8),
                2 => rng.gen_range(BUILD_TINY_MAX + 9..=BUILD_SMALL),
                _ => u32::MAX,
            };
            for (t, b) in bounds.iter().enumerate() {
                if b.min.cmple(cell.max).all() && b.max.cmpge(cell.min).all() && !mesh.is_degenerate(t) {
                    if refs.len() as u32 - first >= limit {
                        break;
                    }
                    refs.push((t as u32, nodes.len() as u32));
                }
            }
            let count = refs.len() as u32 - first;
            let large = count > BUILD_SMALL;
            nodes.push(BuildNode {
                bmin: lo.extend(0.0).into(),
                bmax: hi.extend(0.0).into(),
                first_ref: first,
                ref_count: count,
                global_index: i as u32,
                depth: rng.gen_range(0..6),
                bad_refines: rng.gen_range(0..3),
                bin_slot: if large { slot } else { BUILD_NONE },
                axis: 3,
                ..Default::default()
            });
            if large {
                slot += 1;
            }
        }
        (nodes, refs)
    }

    fn check_level(
        g: &kdtree_vk::Gpu,
        mesh: &Mesh,
        nodes: &[BuildNode],
        refs: &[(u32, u32)],
        max_groups_x: Option<u32>,
        tiny_refs: u32,
    ) {
        check_level_with(g, mesh, nodes, refs, max_groups_x, tiny_refs, false)
    }

    /// One level against the twins, with both of the group and mid kernels' sweeps (sorted and
    /// bucketed)
    fn check_level_with(
        g: &kdtree_vk::Gpu,
        mesh: &Mesh,
        nodes: &[BuildNode],
        refs: &[(u32, u32)],
        max_groups_x: Option<u32>,
        tiny_refs: u32,
        lookback: bool,
    ) {
        for bucket in [false, true] {
            check_level_sweep(g, &level_input(mesh, nodes, refs, (max_groups_x, tiny_refs, lookback, bucket)))
        }
        // the large nodes of up to BUILD_BIN_INLINE_MAX references binned by their split workgroups
        // instead (`Tuning::bin_inline_max`): no slot, nothing for the bin pass, the same bins
        let inline = |nd: &BuildNode| nd.bin_slot != BUILD_NONE && nd.ref_count <= BUILD_BIN_INLINE_MAX;
        if nodes.iter().any(inline) {
            let nodes: Vec<BuildNode> = nodes
                .iter()
                .map(|nd| if inline(nd) { BuildNode { bin_slot: BUILD_BIN_INLINE, ..*nd } } else { *nd })
                .collect();
            check_level_sweep(g, &level_input(mesh, &nodes, refs, (max_groups_x, tiny_refs, lookback, true)))
        }
    }

    /// The level of `nodes` over `refs` the checks run (room for 5 more nodes, depth cap 4), with
    /// `opts` (max_groups_x, tiny_refs, lookback, bucket)
    fn level_input<'a>(
        mesh: &'a Mesh,
        nodes: &'a [BuildNode],
        refs: &'a [(u32, u32)],
        opts: (Option<u32>, u32, bool, bool),
    ) -> passes::LevelInput<'a> {
        let (max_groups_x, tiny_refs, lookback, bucket) = opts;
        passes::LevelInput {
            mesh,
            nodes,
            refs,
            total_nodes: nodes.len() as u32 + 5,
            max_depth: 4,
            max_groups_x,
            tiny_refs,
            lookback,
            bucket,
        }
    }

    /// One level of `input` (one of the two sweeps) against the twins
    fn check_level_sweep(g: &kdtree_vk::Gpu, input: &passes::LevelInput) {
        let (mesh, nodes, refs, lookback, total_nodes) =
            (input.mesh, input.nodes, input.refs, input.lookback, input.total_nodes);
        let bounds = twin::tri_bounds(mesh);
        let out = input.run(&g.ctx, g.kernels.build()).unwrap();
        // the two scans, given the GPU's decisions: exclusive prefix sums, the total last
        let mut want_refs = vec![[0u32; 2]];
        let mut want_nodes = vec![[0u32; 4]];
        for (nd, gd) in nodes.iter().zip(&out.decided) {
            for r in &refs[nd.first_ref as usize..(nd.first_ref + nd.ref_count) as usize] {
                let f = if gd.axis == 3 {
                    [0, 0]
                } else {
                    let (l, r) = kdtree_vk::kdtree::cpu::classify(&bounds[r.0 as usize], gd.axis as usize, gd.split);
                    [l as u32, r as u32]
                };
                let last = *want_refs.last().unwrap();
                want_refs.push([last[0] + f[0], last[1] + f[1]]);
            }
            // (child nodes, leaf references, 0, subtree roots: where the children's references start
            // is the reference scan's, produce_counts.glsl)
            let add = if gd.axis == 3 { [0, nd.ref_count, 0, 0] } else { [2, 0, 0, 0] };
            let last = *want_nodes.last().unwrap();
            want_nodes.push(std::array::from_fn(|k| last[k] + add[k]));
        }
        if let Some(i) = (0..want_refs.len()).find(|&i| out.ref_scan[i] != want_refs[i]) {
            panic!(
                "reference scan (lookback {lookback}) at {i} of {}: {:?}, want {:?} (overflow flags {})",
                refs.len(),
                out.ref_scan[i],
                want_refs[i],
                out.state.unwrap().overflow
            );
        }
        assert_eq!(out.node_scan, want_nodes, "node scan (lookback {lookback})");
        let mut next_expect: Vec<(u32, u32)> = Vec::new();
        let mut leaf_expect: Vec<u32> = Vec::new();
        let mut child = 0u32;
        let mut large_seen = 0;
        for (j, nd) in nodes.iter().enumerate() {
            let tris: Vec<u32> =
                refs[nd.first_ref as usize..(nd.first_ref + nd.ref_count) as usize].iter().map(|r| r.0).collect();
            // bins
            let bins = if nd.bin_slot == BUILD_BIN_INLINE {
                // (no slot: the split kernel's own bins, which its decision below checks)
                large_seen += 1;
                Some(twin::bins(nd, &tris, &bounds))
            } else if nd.bin_slot != BUILD_NONE {
                large_seen += 1;
                let s = nd.bin_slot as usize * BUILD_BIN_STRIDE as usize;
                let got = &out.bins[s..s + BUILD_BIN_STRIDE as usize];
                assert_eq!(got, &twin::bins(nd, &tris, &bounds)[..], "bins of node {j}");
                Some(got.to_vec())
            } else {
                None
            };
            // split choice given the same bins
            let d = twin::decide(nd, &tris, &bounds, bins.as_deref(), 4);
            let gd = &out.decided[j];
            if gd.axis != d.axis || (d.axis != 3 && gd.split != d.split) {
                // a near-tie decided differently by rounding: the GPU's pick must cost the same
                let c = twin::candidates(nd, &tris, &bounds, bins.as_deref());
                let gc = c.iter().find(|c| c.1 as u32 == gd.axis && c.2 == gd.split).map(|c| c.3);
                let ok = gc.is_some_and(|gc| (gc - d.cost).abs() <= 1e-5 * d.cost);
                assert!(
                    ok,
                    "node {j}: GPU chose axis {} at {} (cost {gc:?}), twin axis {} at {} (cost {})",
                    gd.axis, gd.split, d.axis, d.split, d.cost
                );
            } else {
                assert_eq!(gd.bad_refines, d.bad_refines, "node {j}");
            }
            // classification
            let (axis, split) = (gd.axis, gd.split);
            let mut left = Vec::new();
            let mut right = Vec::new();
            for (k, &t) in tris.iter().enumerate() {
                let want = if axis == 3 {
                    [0, 0]
                } else {
                    let (l, r) = kdtree_vk::kdtree::cpu::classify(&bounds[t as usize], axis as usize, split);
                    [l as u32, r as u32]
                };
                assert_eq!(out.flags[nd.first_ref as usize + k], want, "flags of ref {k} of node {j}");
                if want[0] == 1 {
                    left.push(t)
                }
                if want[1] == 1 {
                    right.push(t)
                }
            }
            // emission and scatter
            let tn = out.tree_nodes[nd.global_index as usize];
            if axis == 3 {
                assert_eq!(tn, KdNode::leaf(leaf_expect.len() as u32, nd.ref_count), "leaf node {j}");
                leaf_expect.extend(&tris);
            } else {
                assert_eq!(tn, KdNode::interior(axis as usize, split, total_nodes + child), "interior node {j}");
                for (side, list) in [(0u32, &left), (1, &right)] {
                    let c = &out.next_level[(child + side) as usize];
                    assert_eq!(
                        (c.first_ref, c.ref_count, c.global_index, c.depth),
                        (next_expect.len() as u32, list.len() as u32, total_nodes + child + side, nd.depth + 1)
                    );
                    let (mut lo, mut hi) = (nd.bmin, nd.bmax);
                    if side == 0 {
                        hi[axis as usize] = split
                    } else {
                        lo[axis as usize] = split
                    }
                    assert_eq!((c.bmin, c.bmax), (lo, hi), "child cell of node {j}");
                    next_expect.extend(list.iter().map(|&t| (t, child + side)));
                }
                child += 2;
            }
        }
        assert!(large_seen > 0, "the level has no large node");
        assert_eq!(out.next_refs, next_expect, "next level references");
        assert_eq!(out.leaf_refs, leaf_expect, "leaf references");
        let st = out.state.unwrap();
        assert_eq!(st.overflow, 0);
        assert_eq!(st.level_nodes, child);
    }

    fn one_node_per_triangle_and_a_binned_one(g: &kdtree_vk::Gpu, rng: &mut rand::rngs::StdRng, tris: usize) {
        let m = shapes::random_soup(rng, tris);
        let bounds = twin::tri_bounds(&m);
        let nodes: Vec<BuildNode> = bounds
            .iter()
            .enumerate()
            .map(|(t, b)| BuildNode {
                bmin: b.min.extend(0.0).into(),
                bmax: b.max.extend(0.0).into(),
                first_ref: t as u32,
                ref_count: 1,
                global_index: t as u32,
                bin_slot: BUILD_NONE,
                axis: 3,
                ..Default::default()
            })
            .collect();
        let mut nodes = nodes;
        let mut refs: Vec<(u32, u32)> = (0..m.triangle_count() as u32).map(|t| (t, t)).collect();
        // and one large (binned) node over the first 1500 triangles
        let big = nodes.len() as u32;
        let mut cell = Aabb::EMPTY;
        for (t, b) in bounds.iter().enumerate().take(1500) {
            cell = cell.union(b);
            refs.push((t as u32, big));
        }
        nodes.push(BuildNode {
            bmin: cell.min.extend(0.0).into(),
            bmax: cell.max.extend(0.0).into(),
            first_ref: big,
            ref_count: 1500,
            global_index: big,
            bin_slot: 0,
            axis: 3,
            ..Default::default()
        });
        assert!(tris < 257 * 1024 || nodes.len() > 257 * 1024, "{} nodes", nodes.len());
        check_level_with(g, &m, &nodes, &refs, None, BUILD_TINY_MAX, true);
    }

    #[test]
    fn one_level_matches_cpu_twins() {
        let Some(g) = gpu() else { return };
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for (tris, cells, maxx) in [(12_000usize, 2usize, None), (40_000, 3, None), (10_000, 2, Some(7u32))] {
            let m = shapes::random_soup(&mut rng, tris);
            let (nodes, refs) = make_level(&mut rng, &m, cells);
            // small nodes through the one-thread path, then all through the workgroup kernel
            check_level(&g, &m, &nodes, &refs, maxx, BUILD_TINY_MAX);
            check_level(&g, &m, &nodes, &refs, maxx, 0);
            // the node scan by look-back, and with it the reference scan in one pass
            // (`Tuning::one_pass_refs`): the same next level
            check_level_with(&g, &m, &nodes, &refs, maxx, BUILD_TINY_MAX, true);
        }
        // a level of more than 256 tiles of nodes (one step of the look-back walk reads 256): a node
        // per triangle, its cell the triangle's bounds; and one of 3,620 + 1,500 = 5 x 1024
        // references, whose last (split) node ends at a whole number of the reference scan's blocks
        // (`Tuning::one_pass_refs`, on with the look-back: that prefix is the next block's offset)
        for tris in [270_000, 3_620] {
            one_node_per_triangle_and_a_binned_one(&g, &mut rng, tris);
        }
        // flat triangles exactly on bin planes and cell bounds: integer grid triangles in a [0,32]^3 cell;
        // 2000 of them make a binned node, 600 an exactly swept one (many flat refs at equal positions)
        for count in [2000u32, 600] {
            let mut m = Mesh { name: "grid".into(), ..Default::default() };
            for i in 0..count {
                let (x, y, z) = ((i % 31 + 1) as f32, (i / 31 % 31) as f32, (i % 7) as f32);
                let b = m.positions.len() as u32;
                m.positions.extend([[x, y, z], [x, y + 1.0, z], [x, y, z + 1.0]]);
                m.indices.push([b, b + 1, b + 2]);
            }
            let mut nodes;
            let mut refs;
            // the level check wants a large node: force the whole-cell node for the binned case
            loop {
                (nodes, refs) = make_level(&mut rng, &m, 1);
                if nodes[0].ref_count == count {
                    break;
                }
            }
            if count <= BUILD_SMALL {
                check_level_small(&g, &m, &nodes, &refs);
            } else {
                check_level(&g, &m, &nodes, &refs, None, BUILD_TINY_MAX);
            }
        }
    }

    #[test]
    fn flat_references_count_on_both_sides() {
        // triangles flat in x at x = 1 and x = 3 only: the candidates on x are those two planes, where
        // the flat references count on both sides (an exact sweep that forgot them would see an empty
        // side there and take it as an empty-space cut)
        let Some(g) = gpu() else { return };
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        for n in [12u32, 20, 200, 900] {
            let mut m = Mesh { name: "flat".into(), ..Default::default() };
            for i in 0..n {
                let x = if i % 3 == 0 { 1.0 } else { 3.0 };
                let (y, z) = (rng.gen_range(0.0..7.0f32), rng.gen_range(0.0..7.0f32));
                let b = m.positions.len() as u32;
                m.positions.extend([[x, y, z], [x, y + 1.0, z], [x, y, z + 1.0]]);
                m.indices.push([b, b + 1, b + 2]);
            }
            let node = BuildNode {
                bmin: [0.0, 0.0, 0.0, 0.0],
                bmax: [4.0, 8.0, 8.0, 0.0],
                ref_count: n,
                bin_slot: BUILD_NONE,
                axis: 3,
                ..Default::default()
            };
            let refs: Vec<(u32, u32)> = (0..n).map(|t| (t, 0)).collect();
            check_level_small(&g, &m, &[node], &refs);
        }
    }

    /// Split decisions of a level without large nodes against the twin.
    fn check_level_small(g: &kdtree_vk::Gpu, mesh: &Mesh, nodes: &[BuildNode], refs: &[(u32, u32)]) {
        let bounds = twin::tri_bounds(mesh);
        // (both of the group and mid kernels' sweeps: sorted and bucketed)
        for bucket in [false, true] {
            let input = level_input(mesh, nodes, refs, (None, BUILD_TINY_MAX, false, bucket));
            let out = input.run(&g.ctx, g.kernels.build()).unwrap();
            for (j, nd) in nodes.iter().enumerate() {
                let tris: Vec<u32> =
                    refs[nd.first_ref as usize..(nd.first_ref + nd.ref_count) as usize].iter().map(|r| r.0).collect();
                let d = twin::decide(nd, &tris, &bounds, None, 4);
                assert_eq!(
                    (out.decided[j].axis, out.decided[j].split),
                    (d.axis, d.split),
                    "node {j} ({} refs)",
                    nd.ref_count
                );
            }
        }
    }

    #[test]
    fn split_beyond_one_dispatch_group_limit() {
        // more nodes than maxComputeWorkGroupCount.x (65535 on lavapipe): one workgroup per node
        let Some(g) = gpu() else { return };
        let n_nodes = g.ctx.max_workgroup_count_x() as usize + 1000;
        if n_nodes > 200_000 {
            eprintln!("skipping: group limit {} too large to exceed cheaply", n_nodes - 1000);
            return;
        }
        let mut m = Mesh { name: "pairs".into(), ..Default::default() };
        let mut nodes = Vec::new();
        let mut refs = Vec::new();
        for i in 0..n_nodes {
            let x = i as f32 * 4.0;
            let b = m.positions.len() as u32;
            m.positions.extend([
                [x, 0.0, 0.0],
                [x + 1.0, 0.0, 0.0],
                [x, 1.0, 0.0],
                [x + 2.0, 0.0, 1.0],
                [x + 3.0, 0.0, 1.0],
                [x + 2.0, 1.0, 1.0],
            ]);
            m.indices.push([b, b + 1, b + 2]);
            m.indices.push([b + 3, b + 4, b + 5]);
            nodes.push(BuildNode {
                bmin: [x, 0.0, 0.0, 0.0],
                bmax: [x + 3.0, 1.0, 1.0, 0.0],
                first_ref: 2 * i as u32,
                ref_count: 2,
                global_index: i as u32,
                bin_slot: BUILD_NONE,
                axis: 3,
                ..Default::default()
            });
            refs.push((2 * i as u32, i as u32));
            refs.push((2 * i as u32 + 1, i as u32));
        }
        // one large node so the check sees binning too
        // tiny_refs 0: every node takes the one-workgroup-per-node kernel, whose grid is 2-D here
        let input = passes::LevelInput {
            mesh: &m,
            nodes: &nodes,
            refs: &refs,
            total_nodes: n_nodes as u32,
            max_depth: 4,
            max_groups_x: None,
            tiny_refs: 0,
            lookback: false,
            bucket: false,
        };
        let out = input.run(&g.ctx, g.kernels.build()).unwrap();
        let bounds = twin::tri_bounds(&m);
        for (j, nd) in nodes.iter().enumerate() {
            let d = twin::decide(nd, &[2 * j as u32, 2 * j as u32 + 1], &bounds, None, 4);
            assert_eq!((out.decided[j].axis, out.decided[j].split), (d.axis, d.split), "node {j}");
            assert_ne!(d.axis, 3, "node {j} should split");
        }
        assert_eq!(out.state.unwrap().level_nodes, 2 * n_nodes as u32);
    }
}
