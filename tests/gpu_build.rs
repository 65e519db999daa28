//! The GPU builder end to end: its trees pass the checker, cast rays that agree with the f64 brute
//! force, are deterministic, and are within 10% of the CPU reference builder's SAH cost.
mod common;
use common::*;
use kdtree_vk::kdtree::{
    check::{check, refs_tile},
    sah,
};
use kdtree_vk::kernels::build::expert::{Plan, SubtreePass, Tuning};
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::{BuildParams, BuilderKind};
use rand::SeedableRng;

/// The default parameters with the tuning row `ctx`'s device gets (lavapipe's on lavapipe: the
/// H100's workgroup sizes make these builds 2-3x slower there), edited. The H100 row's choices are
/// built where a test names them: the workgroup-size test at 512 and 128, the one-pass reference
/// scan in its own test and through addresses.
fn plan(ctx: &kdtree_vk::vk::Context, edit: impl FnOnce(&mut Tuning)) -> Plan {
    let mut t = Tuning::for_device(ctx);
    edit(&mut t);
    Plan::new(&Default::default(), &t, &[])
}

/// Leaves of one reference (pbrt's, the presets' before they made nodes of up to 8 leaves): the
/// teapot's tree then has ~50k nodes and levels of ~1000, what the overflow, stall and
/// range tests need to reach every capacity, a waiting look-back tile and a tree over 128 KiB.
fn leaves_of_one() -> BuildParams {
    BuildParams { max_leaf_refs: 1, ..Default::default() }
}

/// `plan` with leaves of one reference.
fn plan_leaves_of_one(ctx: &kdtree_vk::vk::Context, edit: impl FnOnce(&mut Tuning)) -> Plan {
    let mut t = Tuning::for_device(ctx);
    edit(&mut t);
    Plan::new(&leaves_of_one(), &t, &[])
}

#[cfg(not(feature = "test-hooks"))]
#[test]
fn needs_the_test_hooks_feature() {
    panic!("the fallback tests need the test-only shader variants: run with --features test-hooks (the README's)");
}

const CI_SCENES: &[&str] = &[
    "CornellBox-Original.obj.gz",
    "CornellBox-Sphere.obj.gz",
    "suzanne.obj.gz",
    "teapot.obj.gz",
    "stanford-bunny.obj.gz",
    "sponza_dabrovic.obj.gz",
];

fn meshes() -> Vec<Mesh> {
    let mut v: Vec<Mesh> = CI_SCENES.iter().map(|s| scene(s)).collect();
    v.push(scene::default_scene::mesh());
    v
}

#[test]
fn gpu_trees_pass_checker_and_match_cpu_sah() {
    let Some(g) = gpu() else { return };
    let mut rows = Vec::new();
    for m in meshes() {
        let gb = g.build(&m, BuilderKind::Gpu).unwrap();
        let r = check(gb.tree().unwrap(), &m).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        assert_eq!(r.leaves_checked, gb.tree().unwrap().stats().leaves);
        let cb = g.build(&m, BuilderKind::Cpu).unwrap();
        let (sg, sc) = (
            sah::tree_cost(gb.tree().unwrap(), &Default::default()),
            sah::tree_cost(cb.tree().unwrap(), &Default::default()),
        );
        rows.push(format!("{}: gpu {sg:.2} cpu {sc:.2} ratio {:.4}", m.name, sg / sc));
        assert!(sg <= sc * 1.10, "{}: GPU SAH {sg} is more than 10% above the CPU's {sc}", m.name);
        let info = gb.gpu.unwrap();
        assert!(info.phases.total_ms > 0.0 && info.peak_bytes > 0 && info.levels >= 1);
        // one level only where the root is the one subtree root (a scene of at most
        // BUILD_SUBTREE_MAX triangles: the subtree pass builds the rest)
        let one_subtree = info.level_stats[0][6] == 1;
        assert!(info.levels > 1 || one_subtree, "{}: {} level(s), {:?}", m.name, info.levels, info.level_stats);
        // an overflow re-runs the whole build: the first capacities must hold the shared scenes
        assert_eq!(info.retries, 0, "{}: the default capacities overflowed: every build runs twice", m.name);
    }
    eprintln!("{}", rows.join("\n"));
}

#[test]
fn gpu_trees_trace_like_brute_force() {
    let Some(g) = gpu() else { return };
    for m in meshes() {
        let gb = g.build(&m, BuilderKind::Gpu).unwrap();
        let cam = if m.name.contains("default") {
            scene::default_scene::camera()
        } else {
            Camera::frame(&m.bounds(), 45.0, 1.0)
        };
        let rep = g.verify(&m, &gb, &cam, 256, 256).unwrap();
        assert!(rep.hits > 5000, "{}: {} hits", m.name, rep.hits);
        assert_eq!(rep.mismatches, 0, "{}: {:?}", m.name, rep.examples);
    }
}

#[test]
fn two_gpu_builds_are_identical() {
    let Some(g) = gpu() else { return };
    for name in ["teapot.obj.gz", "sponza_dabrovic.obj.gz"] {
        let m = scene(name);
        // with the subtree pass too: its placement comes from a scan, not from atomics (and with
        // its big roots, on the teapot: the counting kernel is slow on a CPU driver)
        let mut configs = vec![(SubtreePass::Never, false), (SubtreePass::Always, false)];
        if name.starts_with("teapot") {
            configs.push((SubtreePass::Always, true));
        }
        for (subtrees, subtree_big) in configs {
            let p = plan(&g.ctx, |t| (t.subtrees, t.subtree_big) = (subtrees, subtree_big));
            let a = kdtree_vk::kernels::build::build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap().0;
            let b = kdtree_vk::kernels::build::build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap().0;
            assert_eq!(a.nodes, b.nodes, "{name} ({subtrees:?}, big {subtree_big}): nodes differ");
            assert_eq!(a.refs, b.refs, "{name} ({subtrees:?}, big {subtree_big}): leaf reference order differs");
            assert_eq!(a.bounds, b.bounds);
        }
    }
}

#[test]
fn degenerate_triangles_are_dropped_and_never_hit() {
    let Some(g) = gpu() else { return };
    let mut m = scene("teapot.obj.gz");
    let n0 = m.triangle_count() as u32;
    // zero-area triangles: a repeated vertex, and three collinear points across the teapot
    let b = m.positions.len() as u32;
    m.positions.extend([[-4.0, 1.5, 0.0], [0.0, 1.5, 0.0], [4.0, 1.5, 0.0]]);
    m.indices.push([0, 0, 1]);
    m.indices.push([b, b + 1, b + 2]);
    let t = g.build(&m, BuilderKind::Gpu).unwrap().into_tree().unwrap();
    check(&t, &m).unwrap();
    assert!(t.refs.iter().all(|&r| r < n0), "a degenerate triangle is in a leaf");
    let rep = g.verify(&m, &t, &Camera::frame(&m.bounds(), 45.0, 1.0), 128, 128).unwrap();
    assert_eq!(rep.mismatches, 0);
}

#[test]
fn the_fused_preparation_builds_the_tree_the_prep_passes_build() {
    // Tuning::prep_scan: the preparation fused into the valid triangles' scan (prefixes within
    // blocks of 1024, the block sums scanned by its last workgroup) against build_prep and the
    // scan's passes: the same valid triangles in the same order, so the same tree node for node,
    // with degenerate triangles spread over several blocks (dropped) and at a block's end
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut rng = rand::rngs::StdRng::seed_from_u64(36);
    for mut m in [scene("teapot.obj.gz"), shapes::random_soup(&mut rng, 3071)] {
        let b = m.positions.len() as u32;
        m.positions.extend([[-4.0, 1.5, 0.0], [0.0, 1.5, 0.0], [4.0, 1.5, 0.0]]);
        for k in 0..5 {
            m.indices.insert(k * 700, [0, 0, 1]);
        }
        m.indices.push([b, b + 1, b + 2]);
        let valid = (0..m.triangle_count()).filter(|&i| !m.is_degenerate(i)).count() as u32;
        assert!(valid + 6 <= m.triangle_count() as u32, "{}: the degenerate triangles", m.name);
        let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.prep_scan = false)).unwrap();
        let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.prep_scan = true)).unwrap();
        assert_eq!(winfo.valid_tris, valid, "{}: the prep passes' valid triangles", m.name);
        assert_eq!(info.valid_tris, winfo.valid_tris, "{}: the fused preparation's valid triangles", m.name);
        assert!(got.nodes == want.nodes && got.refs == want.refs, "{}: the tree differs", m.name);
        assert_eq!(got.bounds, want.bounds, "{}: the root cell differs", m.name);
    }
}

/// The tree as a depth-first list: interior nodes as (axis, split bits), leaves as their references
/// in order; two trees that differ only in how their nodes are numbered give the same list.
fn canonical(t: &kdtree_vk::kdtree::KdTree) -> Vec<(u32, u32, Vec<u32>)> {
    let mut out = Vec::new();
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        let n = t.nodes[i];
        if n.is_leaf() {
            let f = n.first_ref() as usize;
            out.push((3, n.ref_count(), t.refs[f..f + n.ref_count() as usize].to_vec()));
        } else {
            out.push((n.axis() as u32, n.split().to_bits(), Vec::new()));
            let c = n.below_child() as usize;
            stack.push(c + 1);
            stack.push(c);
        }
    }
    out
}

#[test]
fn subtree_pass_builds_the_tree_the_levels_build() {
    // the subtree pass (nodes of <= 64 refs finished by one workgroup each) must make every
    // decision the level-by-level kernels make: the same tree up to node numbering, in both of
    // its orders (a level at a time, the shipped one; a node at a time, `st-deep` and the
    // fallback of a subtree whose frontier outgrows the workgroup's), and with roots of up to
    // 256 references (`big-subtree`: build_subtree_big.glsl, which counts its candidates instead)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut meshes = meshes();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    meshes.extend([shapes::random_soup(&mut rng, 3000), shapes::voxel_terrain(12), shapes::staircase(40)]);
    let mut subtree_nodes = 0;
    // whether `big-subtree` left some scene fewer levels (its roots reached the GPU)
    let mut fewer_levels = false;
    // whether the deep order (and the fallback) numbered some scene's nodes otherwise than the
    // wide order: the flags reached the GPU
    let (mut deep_differs, mut narrow_differs) = (false, !cfg!(feature = "test-hooks"));
    #[cfg(feature = "test-hooks")]
    let (mut kept_all, mut kept_half) = (0, 0);
    for m in meshes {
        let off = plan(&g.ctx, |t| t.subtrees = SubtreePass::Never);
        let on = plan(&g.ctx, |t| t.subtrees = SubtreePass::Always);
        let (a, ga) = build_mesh(&g.ctx, g.kernels.build(), &m, &on).unwrap();
        let (b, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &off).unwrap();
        #[allow(unused_mut)]
        let mut others = vec![
            ("st-deep", plan(&g.ctx, |t| (t.subtrees, t.subtree_wide) = (SubtreePass::Always, false))),
            ("big-subtree", plan(&g.ctx, |t| (t.subtrees, t.subtree_big) = (SubtreePass::Always, true))),
        ];
        // every other subtree falls back to the deep order after its frontier passes 2 nodes, and
        // is built again in the write pass (not kept)
        #[cfg(feature = "test-hooks")]
        others.push(("narrow", {
            let mut p = on;
            (p.test.subtree_narrow, p.test.subtree_rebuild) = (true, true);
            p
        }));
        // the big roots' subtrees built again in the write pass for every other root (scenes of at
        // most 10k triangles: the counting kernel is slow on a CPU driver)
        #[cfg(feature = "test-hooks")]
        if m.triangle_count() <= 10_000 {
            others.push(("big-subtree rebuilt", {
                let mut p = plan(&g.ctx, |t| (t.subtrees, t.subtree_big) = (SubtreePass::Always, true));
                p.test.subtree_rebuild = true;
                p
            }));
        }
        for (what, p) in others {
            let (d, gd) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
            // (`check` includes refs_tile: no reference of a split subtree root left in the tree)
            check(&d, &m).unwrap_or_else(|e| panic!("{} {what}: {e}", m.name));
            assert_eq!(canonical(&d), canonical(&b), "{} {what}: not the levels' tree", m.name);
            let differs = d.nodes != a.nodes;
            if what == "st-deep" {
                deep_differs |= differs;
            } else if what == "narrow" {
                narrow_differs |= differs;
            } else {
                let used = |t: &kdtree_vk::kernels::build::GpuTree| t.level_stats.iter().filter(|l| l[0] > 0).count();
                fewer_levels |= used(&gd) < used(&ga);
            }
        }
        let roots: u32 = ga.level_stats.iter().map(|l| l[6]).sum();
        assert!(roots > 0 || m.triangle_count() < 3, "{}: no subtree roots", m.name);
        // the counting pass's shared arrays hold every subtree of these scenes, so the write pass
        // builds none again (it dispatches no workgroups): the shipped sizes' purpose
        assert_eq!(ga.subtree_rebuilds, 0, "{}: {} of {roots} subtrees built again", m.name, ga.subtree_rebuilds);
        // with every other subtree built again instead of copied (the fallback for one that does
        // not fit the scratch): the same tree, node for node
        #[cfg(feature = "test-hooks")]
        {
            let mut rebuild = on;
            rebuild.test.subtree_rebuild = true;
            let (r, gr) = build_mesh(&g.ctx, g.kernels.build(), &m, &rebuild).unwrap();
            assert_eq!(r.nodes, a.nodes, "{}: with rebuilds: nodes differ", m.name);
            assert_eq!(r.refs, a.refs, "{}: with rebuilds: leaf references differ", m.name);
            refs_tile(&r).unwrap_or_else(|e| panic!("{} with rebuilds: {e}", m.name));
            assert!(gr.subtree_scratch_nodes <= ga.subtree_scratch_nodes, "{}", m.name);
            // (every odd root: the write pass ran for them)
            assert!(gr.subtree_rebuilds >= roots / 2, "{}: {} built again of {roots}", m.name, gr.subtree_rebuilds);
            (kept_all, kept_half) = (kept_all + ga.subtree_scratch_nodes, kept_half + gr.subtree_scratch_nodes);
        }
        // the write pass copied what the counting pass built: scratch nodes were taken where a
        // subtree has any
        let added = ga.node_count - ga.level_stats.iter().map(|l| l[0]).sum::<u32>();
        assert!(
            added == 0 || ga.subtree_scratch_nodes > 0,
            "{}: the subtree pass added {added} nodes, kept none",
            m.name
        );
        subtree_nodes += added;
        check(&a, &m).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        // (without the subtree pass too: the levels' leaves alone; `check` has done `a`'s)
        refs_tile(&b).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        let (ca, cb) = (canonical(&a), canonical(&b));
        assert_eq!(ca.len(), cb.len(), "{}: {} nodes with the subtree pass, {} without", m.name, ca.len(), cb.len());
        if let Some(i) = (0..ca.len()).find(|&i| ca[i] != cb[i]) {
            panic!("{}: depth-first node {i} differs: {:?} vs {:?}", m.name, ca[i], cb[i]);
        }
        assert_eq!(a.stats().max_depth, b.stats().max_depth, "{}", m.name);
    }
    assert!(subtree_nodes > 0, "no scene's subtree pass added a node");
    assert!(fewer_levels, "big-subtree left every scene as many levels");
    assert!(deep_differs && narrow_differs, "the deep order numbered every tree as the wide order");
    // the rebuild flag reached the GPU: fewer subtrees were kept, so the others were built again
    #[cfg(feature = "test-hooks")]
    assert!(kept_half < kept_all, "with every other subtree rebuilt, {kept_half} scratch nodes against {kept_all}");
}

#[test]
fn the_mid_kernels_range_does_not_change_the_tree() {
    // nodes of tiny+1..=mid_refs refs go to the 6 KiB mid kernel, larger ones to the 28 KiB one:
    // the same exact sweep, so every range must give the same tree, node for node
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    // (the small CI scenes: the kernels' ranges, not the scene size, are what is tested)
    let mut meshes: Vec<Mesh> =
        ["CornellBox-Sphere.obj.gz", "suzanne.obj.gz", "teapot.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    meshes.extend([scene::default_scene::mesh(), shapes::random_soup(&mut rng, 3000), shapes::voxel_terrain(12)]);
    for m in meshes {
        for subtrees in [false, true] {
            let subtree_pass = if subtrees { SubtreePass::Always } else { SubtreePass::Never };
            let base = plan(&g.ctx, |t| (t.subtrees, t.mid_refs) = (subtree_pass, 64));
            let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
            let want_mid: u32 = winfo.level_stats.iter().map(|l| l[5]).sum();
            let want_group: u32 = winfo.level_stats.iter().map(|l| l[4]).sum();
            for mid_refs in [0, 256] {
                let mut p = base;
                p.tuning.mid_refs = mid_refs;
                let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
                let mid: u32 = info.level_stats.iter().map(|l| l[5]).sum();
                let group: u32 = info.level_stats.iter().map(|l| l[4]).sum();
                if mid_refs == 0 {
                    assert_eq!(mid, 0, "{}: mid=0 put nodes on the mid list", m.name);
                } else if m.triangle_count() > 1000 {
                    assert!(
                        mid > 0,
                        "{}: mid=256 (subtrees {subtrees}) left the mid list empty ({group} group nodes)",
                        m.name
                    );
                    // the 65-256-ref nodes moved from the group kernel to the mid kernel
                    assert!(
                        mid > want_mid && group < want_group,
                        "{}: mid=256 (subtrees {subtrees}): mid {mid} group {group}, \
                         default mid {want_mid} group {want_group}",
                        m.name
                    );
                }
                assert_eq!(got.nodes, want.nodes, "{}: mid={mid_refs} subtrees {subtrees}: nodes differ", m.name);
                assert_eq!(
                    got.refs, want.refs,
                    "{}: mid={mid_refs} subtrees {subtrees}: leaf references differ",
                    m.name
                );
            }
        }
    }
}

#[test]
fn the_split_sweeps_sorted_in_registers_or_shared_memory_counted_or_bucketed_build_the_same_tree() {
    // build_split.glsl sorts the strides below the subgroup size in registers
    // (`Tuning::register_sort`, lavapipe's row); the `_shared` variants (the H100's row, and the
    // fallback where a workgroup is no whole number of subgroups) put every stride through shared
    // memory: a sort has one result, so the tree must be the same node for node, with the group
    // kernel (nodes of 257-1024 references, mid=256) and with the mid kernel taking 17-256
    // (mid=256) or only up to 64 (mid=64, the rest to the group kernel). The counting mid kernel
    // (`Tuning::mid_count`: no sort, each candidate counted over the node's references) and the
    // bucketed sweep (`Tuning::bucket_sweep`: a counting sort into bins, a candidate counted against
    // its own bin's keys, bins pruned by their bounds) must give the same counts, so the same tree
    // again.
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut meshes: Vec<Mesh> = ["suzanne.obj.gz", "teapot.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(21);
    meshes.push(shapes::random_soup(&mut rng, 3000));
    // flat triangles and shared coordinates: references lying in candidate planes
    meshes.push(shapes::voxel_terrain(14));
    for m in meshes {
        for mid_refs in [64, 256] {
            let base = plan(&g.ctx, |t| {
                (t.mid_refs, t.subtrees, t.register_sort, t.bucket_sweep) = (mid_refs, SubtreePass::Never, true, false)
            });
            let (want, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
            let (group, mid) = info.level_stats.iter().fold((0, 0), |(a, b), l| (a + l[4], b + l[5]));
            assert!(group > 0 && mid > 0, "{} mid={mid_refs}: {group} group and {mid} mid nodes", m.name);
            assert_eq!(info.split_kernels, ["build_split_b64", "build_split_mid"], "{}", m.name);
            let mut shared = base;
            shared.tuning.register_sort = false;
            let mut count = shared;
            count.tuning.mid_count = true;
            let mut bucket = base;
            bucket.tuning.bucket_sweep = true;
            for (p, kernels) in [
                (shared, ["build_split_b64_shared", "build_split_mid_shared"]),
                (count, ["build_split_b64_shared", "build_split_mid_count"]),
                (bucket, ["build_split_b64_bucket", "build_split_mid_bucket"]),
            ] {
                let (got, ginfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
                // the variants were the pipelines recorded
                assert_eq!(ginfo.split_kernels, kernels, "{}", m.name);
                fn first<T: PartialEq>(a: &[T], b: &[T]) -> Option<usize> {
                    (0..a.len().max(b.len())).find(|&i| a.get(i) != b.get(i))
                }
                let what = format!("{} mid={mid_refs} {}", m.name, kernels[1]);
                assert_eq!(first(&got.nodes, &want.nodes), None, "{what}: first node that differs");
                assert_eq!(first(&got.refs, &want.refs), None, "{what}: first leaf reference that differs");
            }
        }
    }
}

#[test]
fn the_split_kernels_workgroup_sizes_do_not_change_the_tree() {
    // Tuning::split_wg / mid_wg / subtree_wg / tiny_wg: the group, mid and tiny kernels' and the
    // subtree pass's threads share out the same sort (or masks, or sweep), candidates and
    // reduction (ties to the lowest candidate), so every workgroup size must give the same tree
    // node for node; mid=0
    // sends every node above the tiny ones to the group kernel, and the scenes of over 1024
    // triangles give it binned nodes too
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut meshes: Vec<Mesh> = ["suzanne.obj.gz", "teapot.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    meshes.extend([scene::default_scene::mesh(), shapes::random_soup(&mut rng, 3000), shapes::voxel_terrain(12)]);
    for m in meshes {
        for (mid_refs, subtrees) in [(0, false), (64, false), (256, true)] {
            let subtree_pass = if subtrees { SubtreePass::Always } else { SubtreePass::Never };
            let base = plan(&g.ctx, |t| {
                *t = Tuning {
                    mid_refs,
                    subtrees: subtree_pass,
                    split_wg: 128,
                    mid_wg: 64,
                    subtree_wg: 64,
                    subtree_wg_small: 0,
                    tiny_wg: 64,
                    ..*t
                }
            });
            let (want, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
            assert_eq!(info.workgroup_sizes, [128, 64, if subtrees { 64 } else { 0 }, 64], "{}", m.name);
            let group: u32 = info.level_stats.iter().map(|l| l[4]).sum();
            assert!(group > 0, "{}: no node reached the group kernel", m.name);
            for (split_wg, mid_wg, subtree_wg, tiny_wg) in [(256, 128, 128, 256), (512, 256, 256, 512)] {
                let mut p = base;
                (p.tuning.split_wg, p.tuning.mid_wg, p.tuning.subtree_wg, p.tuning.tiny_wg) =
                    (split_wg, mid_wg, subtree_wg, tiny_wg);
                let (got, ginfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
                let what = format!(
                    "{}: wg={split_wg} mwg={mid_wg} swg={subtree_wg} twg={tiny_wg} mid={mid_refs} subtrees {subtrees}",
                    m.name
                );
                // the sizes reached the pipelines (a device with fewer threads a workgroup falls back)
                if split_wg <= g.ctx.max_workgroup_invocations() {
                    assert_eq!(
                        ginfo.workgroup_sizes,
                        [split_wg, mid_wg, if subtrees { subtree_wg } else { 0 }, tiny_wg],
                        "{what}"
                    );
                }
                assert_eq!(got.nodes, want.nodes, "{what}: nodes differ");
                assert_eq!(got.refs, want.refs, "{what}: leaf references differ");
            }
        }
    }
    let bad_sizes = [
        (plan(&g.ctx, |t| t.split_wg = 100), "split_wg 100"),
        (plan(&g.ctx, |t| t.mid_wg = 32), "mid_wg 32"),
        (plan(&g.ctx, |t| t.tiny_wg = 128), "tiny_wg 128"),
        (plan(&g.ctx, |t| (t.subtrees, t.subtree_wg) = (SubtreePass::Always, 16)), "subtree_wg 16"),
        // (the small scenes' size, which the default scene takes where the row has one, and a bad
        // one where the scene takes the other)
        (plan(&g.ctx, |t| (t.subtrees, t.subtree_wg_small) = (SubtreePass::Always, 32)), "subtree_wg_small 32"),
        (plan(&g.ctx, |t| (t.subtree_wg, t.subtree_wg_small) = (16, 128)), "subtree_wg 16"),
    ];
    for (bad, what) in bad_sizes {
        let err = build_mesh(&g.ctx, g.kernels.build(), &scene::default_scene::mesh(), &bad)
            .err()
            .expect("an unsupported workgroup size must be refused");
        assert!(err.to_string().contains(what), "{err}");
    }
}

#[test]
fn the_lookback_scan_builds_the_tree_the_three_pass_scans_build() {
    // Tuning::lookback_nodes: a level's node scan in one pass; the same sums, so the same tree node
    // for node (scenes with up to ~90 tiles of 1024 nodes a level)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut meshes: Vec<Mesh> = ["teapot.obj.gz", "stanford-bunny.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    meshes.extend([scene::default_scene::mesh(), shapes::random_soup(&mut rng, 8000)]);
    for m in meshes {
        for subtrees in [SubtreePass::Never, SubtreePass::Always] {
            let base = plan(&g.ctx, |t| (t.subtrees, t.lookback_nodes) = (subtrees, false));
            let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
            // the knob reached the GPU: one tile per 1024 nodes a level, none without it
            assert_eq!(winfo.lookback_tiles, 0, "{}: the 3-pass build took look-back tickets", m.name);
            let mut lb = base;
            lb.tuning.lookback_nodes = true;
            let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &lb).unwrap();
            let what = format!("{}: {subtrees:?}, node scan by look-back", m.name);
            // a stalled scan re-runs without the look-back (one more retry than capacities need)
            assert_eq!(info.retries, winfo.retries, "{what}: the look-back build re-ran");
            let tiles: u32 = info.level_stats.iter().map(|l| l[0].div_ceil(1024)).sum();
            assert_eq!(info.lookback_tiles, tiles, "{what}: look-back tiles");
            assert_eq!(got.nodes, want.nodes, "{what}: nodes differ");
            assert_eq!(got.refs, want.refs, "{what}: leaf references differ");
        }
    }
}

#[test]
fn the_one_pass_reference_scan_builds_the_tree_the_two_pass_scan_builds() {
    // Tuning::one_pass_refs: the level's reference scan as prefixes within blocks (readers add
    // their block's offset) instead of a pass 3; the same sums, so the same tree node for node
    // (levels of one to ~100 blocks of 1024 references)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut meshes: Vec<Mesh> = ["teapot.obj.gz", "stanford-bunny.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(14);
    meshes.extend([scene::default_scene::mesh(), shapes::random_soup(&mut rng, 8000)]);
    for m in meshes {
        for subtrees in [SubtreePass::Never, SubtreePass::Always] {
            let (want, _) = build_mesh(
                &g.ctx,
                g.kernels.build(),
                &m,
                &plan(&g.ctx, |t| (t.subtrees, t.one_pass_refs) = (subtrees, false)),
            )
            .unwrap();
            let one = plan(&g.ctx, |t| (t.subtrees, t.one_pass_refs) = (subtrees, true));
            let (got, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &one).unwrap();
            let what = format!("{}: {subtrees:?}, the reference scan in one pass", m.name);
            assert_eq!(got.nodes, want.nodes, "{what}: nodes differ");
            assert_eq!(got.refs, want.refs, "{what}: leaf references differ");
        }
    }
}

#[test]
fn large_nodes_binned_by_their_split_workgroups_build_the_tree_the_bin_pass_builds() {
    // Tuning::bin_inline_max: large nodes of up to N references (and at most a third of the
    // scene's triangles) counted into their bins by their own split workgroup instead of the bin
    // pass: the same counts, so the same tree node for node, first builds and rebuilds, with
    // fewer bin passes (the root and the top levels' largest nodes keep theirs)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::{build_mesh, build_mesh_with_capacities};
    let mut meshes: Vec<Mesh> = ["teapot.obj.gz", "stanford-bunny.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(15);
    meshes.extend([scene::default_scene::mesh(), shapes::random_soup(&mut rng, 8000)]);
    for m in meshes {
        let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.bin_inline_max = 0)).unwrap();
        for max in [2048, 8192] {
            let inline = plan(&g.ctx, |t| t.bin_inline_max = max);
            let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &inline).unwrap();
            let what = format!("{}: large nodes of up to {max} references binned inline", m.name);
            assert_eq!(got.nodes, want.nodes, "{what}: nodes differ");
            assert_eq!(got.refs, want.refs, "{what}: leaf references differ");
            // (level_stats' fourth column: the nodes with bin slots, those the bin pass bins)
            let slotted = |s: &[[u32; 7]]| s.iter().map(|l| l[3]).sum::<u32>();
            assert!(slotted(&winfo.level_stats) > 0, "{what}: no large node without the knob");
            assert!(slotted(&info.level_stats) < slotted(&winfo.level_stats), "{what}: no node left the bin pass");
            // (its root, at least: more than a third of the scene's triangles)
            assert!(slotted(&info.level_stats) > 0, "{what}: no node left for the bin pass");
            assert_eq!(info.level_stats[0][3], 1, "{what}: the root binned inline");
            // a rebuild fitted to the tree records bin passes only to the last level with slots:
            // the same tree, without a re-run or a continuation
            let cap = info.capacities;
            assert!(cap.bin_levels < winfo.capacities.bin_levels, "{what}: {cap:?}");
            let (again, ainfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &inline, cap).unwrap();
            assert!(again.nodes == want.nodes && again.refs == want.refs, "{what}: the rebuild's tree differs");
            assert_eq!((ainfo.retries, ainfo.continuations), (0, 0), "{what}: the rebuild re-ran or continued");
        }
    }
}

#[test]
fn directly_dispatched_levels_build_the_tree_the_indirect_levels_build() {
    // Tuning::direct_levels_max: the level passes dispatched with the workgroups the capacities
    // allow (each kernel finds its own count in the state and lets the rest go), so no level but
    // the last needs a compute -> indirect barrier: the same tree node for node, first builds,
    // rebuilds fitted to the tree, and builds that overflow and re-run larger
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::{build_mesh, build_mesh_with_capacities, Capacities, LevelBounds};
    let mut rng = rand::rngs::StdRng::seed_from_u64(33);
    let meshes = [scene("suzanne.obj.gz"), scene("teapot.obj.gz"), shapes::random_soup(&mut rng, 3000)];
    let indirect = plan(&g.ctx, |t| t.direct_levels_max = 0);
    use kdtree_vk::gpu_types::BUILD_DIRECT_LEVELS_MAX;
    let direct = plan(&g.ctx, |t| (t.direct_levels_max, t.direct_bounds) = (BUILD_DIRECT_LEVELS_MAX, true));
    for m in meshes {
        let what = format!("{}, levels dispatched directly", m.name);
        let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &indirect).unwrap();
        let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &direct).unwrap();
        assert!(winfo.level_stats.len() > 4, "{what}: too few levels to tell");
        assert!(got.nodes == want.nodes && got.refs == want.refs, "{what}: the tree differs");
        let (again, ainfo) =
            build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, info.capacities).unwrap();
        assert!(again.nodes == want.nodes && again.refs == want.refs, "{what}: the rebuild's tree differs");
        assert_eq!((ainfo.retries, ainfo.continuations), (0, 0), "{what}: the rebuild re-ran or continued");
        // (a sixteenth of the fitted references, nodes and subtree list, which hold 2-4 times
        // what the tree used: a few doublings)
        let c = info.capacities;
        let small = Capacities {
            refs: c.refs / 16,
            nodes: c.nodes / 16,
            leaf_refs: c.leaf_refs / 16,
            subtrees: c.subtrees / 16,
            ..c
        };
        let (over, oinfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, small).unwrap();
        assert!(oinfo.retries >= 1, "{what}: no re-run from capacities {small:?}");
        assert!(over.nodes == want.nodes && over.refs == want.refs, "{what}: the re-run's tree differs");
        // Capacities::bounds: dispatches for exactly the widest level's references, nodes, group
        // list (its large nodes too) and mid list build the tree without a re-run; one fewer of
        // any re-runs once (BUILD_OVF_BOUNDS, then the capacities' dispatches), to the same tree
        assert!(c.bounds.is_some(), "{what}: the rebuild's capacities have no bounds: {c:?}");
        // (the widest levels of the rebuild with these capacities: where its levels are ranked,
        // the early roots leave the first build's subtree roots out of them)
        let s = &ainfo.level_stats;
        let widest = |f: &dyn Fn(&[u32; 7]) -> u32| s.iter().map(f).max().unwrap();
        let exact = LevelBounds {
            refs: widest(&|l| l[1]),
            nodes: widest(&|l| l[0]),
            groups: widest(&|l| l[4] + l[3]),
            mids: widest(&|l| l[5]),
        };
        for short in [None, Some(0), Some(1), Some(2), Some(3)] {
            let mut bounds = exact;
            if let Some(i) = short {
                let b = &mut bounds;
                let n = [&mut b.refs, &mut b.nodes, &mut b.groups, &mut b.mids].into_iter().nth(i).unwrap();
                if *n == 0 {
                    continue;
                }
                *n -= 1;
            }
            let cap = Capacities { bounds: Some(bounds), ..c };
            let (b, binfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, cap).unwrap();
            let w = format!("{what}, bounds {bounds:?} (widest {exact:?})");
            assert_eq!(binfo.retries, u32::from(short.is_some()), "{w}: re-runs");
            assert!(b.nodes == want.nodes && b.refs == want.refs, "{w}: the tree differs");
        }
        // the treelet order after direct levels (its passes share the levels' argument slots but
        // stay indirect, with sizes of their own): the tree the indirect levels order
        let treelets = |d: u32| plan(&g.ctx, |t| (t.direct_levels_max, t.direct_bounds, t.treelets) = (d, true, true));
        let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &treelets(0)).unwrap();
        let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &treelets(BUILD_DIRECT_LEVELS_MAX)).unwrap();
        assert!(got.nodes == want.nodes && got.refs == want.refs, "{what}, treelets: the tree differs");
        let direct = treelets(BUILD_DIRECT_LEVELS_MAX);
        let (again, _) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, info.capacities).unwrap();
        assert!(again.nodes == want.nodes && again.refs == want.refs, "{what}, treelets: the rebuild's tree differs");
    }
}

#[test]
fn ranked_levels_build_the_tree_the_reference_scan_builds() {
    // Tuning::split_ranks: where no level can hold more than BUILD_RANKED_NODES_MAX nodes (the
    // level capacity, or the bounds of directly dispatched levels), the levels without a bin pass
    // run no classify pass: the split kernels rank each node's references and every emit/scatter
    // workgroup scans the level's nodes. The same tree node for node as the reference scan's:
    // rebuilds with the bounds fitted to the tree (and those bounds one node short: a re-run),
    // and indirect levels with a level capacity of that many nodes
    let Some(g) = gpu() else { return };
    use kdtree_vk::gpu_types::{BUILD_DIRECT_LEVELS_MAX, BUILD_RANKED_NODES_MAX};
    use kdtree_vk::kernels::build::{build_mesh, build_mesh_with_capacities, Capacities};
    let mut rng = rand::rngs::StdRng::seed_from_u64(34);
    let meshes = [
        scene("suzanne.obj.gz"),
        scene("teapot.obj.gz"),
        scene("CornellBox-Sphere.obj.gz"),
        shapes::random_soup(&mut rng, 3000),
    ];
    // ranked levels without the subtree pass (the only builds whose tiny kernel splits, and ranks)
    let mut tiny_ranked = 0;
    let tuned = |direct: u32, ranks: bool| {
        plan(&g.ctx, |t| (t.direct_levels_max, t.direct_bounds, t.split_ranks) = (direct, true, ranks))
    };
    for m in meshes {
        let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &tuned(0, false)).unwrap();
        let widest = winfo.level_stats.iter().map(|l| l[0]).max().unwrap();
        assert!(winfo.level_stats.len() > 4 && widest > 8, "{}: too few levels to tell", m.name);
        assert_eq!(winfo.ranked_levels, 0, "{}: ranked levels with the knob off", m.name);
        let same = |t: &kdtree_vk::kdtree::KdTree| t.nodes == want.nodes && t.refs == want.refs;
        // rebuilds with the direct levels' bounds
        let direct = tuned(BUILD_DIRECT_LEVELS_MAX, true);
        let (_, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &direct).unwrap();
        let c = info.capacities;
        let bounds = c.bounds.expect("a fitted rebuild has bounds");
        assert!(bounds.nodes <= BUILD_RANKED_NODES_MAX, "{}: bounds {bounds:?} too wide to rank", m.name);
        let (got, ginfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, c).unwrap();
        let what = format!("{}, ranked rebuild", m.name);
        assert!(ginfo.ranked_levels > 0, "{what}: no ranked level");
        assert_eq!(ginfo.retries, 0, "{what}: re-ran");
        assert!(same(&got), "{what}: the tree differs");
        // early roots (Tuning::early_roots): the last level of each of these trees holds subtree
        // roots alone, which the ranked level before it put on the subtree list: a level fewer.
        // Without them (`late-roots`) the levels the reference scan's tree has
        let levels = |i: &kdtree_vk::kernels::build::GpuTree| i.level_stats.len();
        assert_eq!(levels(&ginfo) + 1, levels(&winfo), "{what}: levels with early roots");
        let late = plan(&g.ctx, |t| {
            (t.direct_levels_max, t.direct_bounds, t.split_ranks, t.early_roots) =
                (BUILD_DIRECT_LEVELS_MAX, true, true, false)
        });
        let (got, linfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &late, c).unwrap();
        assert!(linfo.ranked_levels > 0 && linfo.retries == 0, "{what}, late roots: not ranked, or re-ran");
        assert_eq!(levels(&linfo), levels(&winfo), "{what}: levels with late roots");
        assert!(same(&got), "{what}, late roots: the tree differs");
        // ranked from the root on (as for a tree fitted to one without large nodes): the ranked
        // split kernels also rank the nodes the bin pass binned (the teapot's top levels)
        let from_root = Capacities { used: [c.used[0], 0], ..c };
        let (got, rinfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, from_root).unwrap();
        assert_eq!(rinfo.ranked_levels, c.levels, "{what}: not ranked from the root");
        assert_eq!(rinfo.retries, 0, "{what}, from the root: re-ran");
        assert!(same(&got), "{what}, from the root: the tree differs");
        // the bounds a node short of the widest level: one re-run (without bounds, not ranked).
        // (the ranked rebuild's widest: with early roots its levels hold no subtree root that a
        // ranked level's emit put on the subtree list)
        let ranked_widest = ginfo.level_stats.iter().map(|l| l[0]).max().unwrap();
        assert!(ranked_widest <= widest, "{what}: a ranked level wider than the reference scan's");
        let nodes = ranked_widest - 1;
        let short = Capacities { bounds: Some(kdtree_vk::kernels::build::LevelBounds { nodes, ..bounds }), ..c };
        let (got, sinfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &direct, short).unwrap();
        assert_eq!(sinfo.retries, 1, "{what}, bounds short: re-runs");
        assert!(same(&got), "{what}, bounds short: the tree differs");
        // indirect levels whose capacity is what a ranked level may hold
        let cap = Capacities { level_nodes: BUILD_RANKED_NODES_MAX, bounds: None, ..c };
        let (got, iinfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &tuned(0, true), cap).unwrap();
        let what = format!("{}, ranked indirect levels", m.name);
        assert!(
            iinfo.ranked_levels > 0 && iinfo.retries == 0,
            "{what}: {} ranked, {} re-runs",
            iinfo.ranked_levels,
            iinfo.retries
        );
        assert!(same(&got), "{what}: the tree differs");
        // without the subtree pass the tiny kernel splits nodes too (with it, every node it would
        // is a subtree root)
        let levels_only = |ranks: bool| {
            plan(&g.ctx, |t| (t.direct_levels_max, t.split_ranks, t.subtrees) = (0, ranks, SubtreePass::Never))
        };
        let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &levels_only(false)).unwrap();
        let (got, linfo) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &levels_only(true), cap).unwrap();
        let what = format!("{}, ranked indirect levels without the subtree pass", m.name);
        if linfo.retries == 0 {
            assert!(linfo.ranked_levels > 0, "{what}: no ranked level");
        }
        tiny_ranked += linfo.ranked_levels;
        assert!(got.nodes == want.nodes && got.refs == want.refs, "{what}: the tree differs");
    }
    // (a mesh whose levels outgrow the capacity re-runs unranked: at least one must not)
    assert!(tiny_ranked > 0, "no mesh ranked a level without the subtree pass: the tiny kernel's ranks untested");
}

#[cfg(feature = "test-hooks")]
#[test]
fn a_stalled_lookback_scan_reruns_with_the_three_pass_scans() {
    // as on a device where a workgroup never sees another's progress: every look-back wait gives
    // up; the build must flag it, re-run once without the look-back, and give the same tree
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    // about 1000 nodes a level at the widest, with leaves of one and no subtree pass: tiles wait
    let m = scene("teapot.obj.gz");
    let base = plan_leaves_of_one(&g.ctx, |t| (t.lookback_nodes, t.subtrees) = (false, SubtreePass::Never));
    let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
    let mut stall = plan_leaves_of_one(&g.ctx, |t| (t.lookback_nodes, t.subtrees) = (true, SubtreePass::Never));
    stall.test.scan_stall = true;
    let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &stall).unwrap();
    assert_eq!(info.retries, winfo.retries + 1, "the stalled build should re-run exactly once");
    assert_eq!(info.lookback_tiles, 0, "the re-run should use the 3-pass scans");
    assert_eq!(got.nodes, want.nodes, "nodes differ after the re-run");
    assert_eq!(got.refs, want.refs, "leaf references differ after the re-run");
}

#[test]
fn builds_that_overflow_rerun_larger_and_give_the_same_tree() {
    // capacities far too small for every buffer the GPU checks: the build must flag each overflow,
    // re-run larger, and end with the tree the default capacities give (with and without the
    // subtree pass, whose list and output have their own checks; with the leaf boxes the H100's
    // row writes and without, lavapipe's)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::{build_mesh, build_mesh_with_capacities, Capacities};
    let m = scene("teapot.obj.gz");
    for (subtrees, big, boxes) in [(false, false, true), (true, false, false), (true, true, true)] {
        let pass = if subtrees { SubtreePass::Always } else { SubtreePass::Never };
        let p = plan_leaves_of_one(&g.ctx, |t| (t.subtrees, t.subtree_big, t.leaf_boxes) = (pass, big, boxes));
        let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
        // (each a quarter to a half of what the tree needs, so the doublings fit the re-run budget)
        let small = Capacities {
            refs: 16384,
            level_nodes: 4096,
            nodes: 32768,
            leaf_refs: 16384,
            // (with roots of up to 256 references the teapot has fewer of them)
            subtrees: if big { 8 } else { 64 },
            levels: 64,
            bin_levels: 64,
            used: [0, 0],
            bounds: None,
        };
        let (got, info) = build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &p, small).unwrap();
        assert!(info.retries >= 3, "subtrees {subtrees}: only {} re-runs from capacities {small:?}", info.retries);
        // every capacity the GPU checks had to grow: the subtree list only with the pass, the level
        // nodes only without it (the pass keeps the teapot's levels within 4096 nodes)
        let c = info.capacities;
        assert!(c.refs > small.refs && c.nodes > small.nodes && c.leaf_refs > small.leaf_refs, "{c:?}");
        assert_eq!(c.subtrees > small.subtrees, subtrees, "{c:?}");
        assert_eq!(c.level_nodes > small.level_nodes, !subtrees, "{c:?}");
        assert_eq!(got.nodes, want.nodes, "subtrees {subtrees}: nodes differ after re-runs");
        assert_eq!(got.refs, want.refs, "subtrees {subtrees}: leaf references differ after re-runs");
        // what the caller waited for: the attempts that overflowed count in the build's GPU time
        let t = &info.times;
        let last: f64 = t.total_ms - t.rerun_ms;
        assert!(t.rerun_ms > 0.0 && last > 0.0, "subtrees {subtrees}: re-runs {} ms of {} ms", t.rerun_ms, t.total_ms);
        // the used part of the tree, which the trace binds, is what `bytes` counts: header, nodes,
        // leaf references, the leaf-ordered triangles and (where written) a box a node
        let size = |b: &Option<kdtree_vk::vk::Buffer>| b.as_ref().map_or(0, |b| b.size);
        let (leaf_tris, leaf_boxes) = (size(&info.leaf_tris), size(&info.leaf_boxes));
        let (nodes, refs) = (got.nodes.len() as u64, got.refs.len() as u64);
        assert_eq!(info.bytes(), 48 + 8 * nodes + 4 * refs + leaf_tris + leaf_boxes);
        assert_eq!((leaf_tris, leaf_boxes), (48 * refs, if boxes { 32 * nodes } else { 0 }), "boxes {boxes}");
        assert!(info.peak_bytes > info.bytes(), "{} of {}", info.bytes(), info.peak_bytes);
    }
}

#[cfg(feature = "test-hooks")]
#[test]
fn smaller_compute_limits_pick_kernels_that_fit_or_name_every_unmet_limit() {
    // a context that reports less shared memory and fewer threads a workgroup than lavapipe has
    // (test hook): at 32 KiB and 256 threads every kernel still fits (the 512-thread group split
    // falls back to 256) and the tree is the same; at 16 KiB and 128 the group split kernel's
    // 28 KiB cannot fit, and the build fails naming the limit, the device's value and the need
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    use kdtree_vk::kernels::Kernels;
    let p = plan(&g.ctx, |t| t.subtrees = SubtreePass::Always);
    let capped = g.ctx.with_compute_limits(32 * 1024, 256);
    let k = Kernels::new(&capped).unwrap();
    for m in [scene("teapot.obj.gz"), scene::default_scene::mesh()] {
        let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
        let (got, info) = build_mesh(&capped, k.build(), &m, &p).unwrap();
        assert!(info.workgroup_sizes.iter().all(|&w| w <= 256), "{}: {:?}", m.name, info.workgroup_sizes);
        assert_eq!(info.workgroup_sizes[0], 256, "{}: the group split kernel should fall back to 256", m.name);
        assert_eq!(got.nodes, want.nodes, "{}: nodes differ under the smaller limits", m.name);
        assert_eq!(got.refs, want.refs, "{}: leaf references differ under the smaller limits", m.name);
    }
    // at 16 KiB and 128 threads nothing of the group split fits, nor the 256-thread kernels: one
    // error names every unmet limit of every kernel, before any pipeline is made
    let tiny = g.ctx.with_compute_limits(16 * 1024, 128);
    let before = tiny.pipelines_made();
    let e = Kernels::new(&tiny).err().expect("28 KiB of shared memory cannot fit 16").to_string();
    assert_eq!(tiny.pipelines_made(), before, "a pipeline was made before the limits error");
    assert!(e.contains("device limits not met"), "{e}");
    for want in [
        "build_split_b64: ",
        "build_split_b16: ",
        "bytes of shared memory (maxComputeSharedMemorySize 16384)",
        "build_prep: 256 threads a workgroup (maxComputeWorkGroupInvocations / Size.x 128)",
        "scan4_p2: 256 threads",
    ] {
        assert!(e.contains(want), "missing {want:?} in {e}");
    }
    let e = kdtree_vk::embed::KdBuilder::new(&tiny).err().expect("the builder alone is checked too").to_string();
    assert!(e.contains("build_split_b128: ") && !e.contains("trace: "), "{e}");
    assert_eq!(tiny.pipelines_made(), before);
}

#[test]
fn a_scene_beyond_the_storage_buffer_range_builds_through_addresses() {
    // with maxStorageBufferRange capped at 128 KiB (the inputs still fit, most build arrays do
    // not), the build takes the `_bda` kernels and gives the same tree node for node: with the
    // subtree pass and without, with the node scan by look-back and in three passes, in the
    // treelet order, with the one-pass reference scan
    use kdtree_vk::kernels::build::build_mesh;
    let Some(g) = gpu() else { return };
    if !g.ctx.buffer_device_address() {
        assert!(!g.ctx.device_name().contains("llvmpipe"), "lavapipe has buffer device addresses");
        eprintln!("skipping: {} has no buffer device addresses", g.ctx.device_name());
        return;
    }
    let capped = g.ctx.with_storage_range_limit(128 * 1024);
    let plans = [
        plan(&g.ctx, |_| {}),
        plan(&g.ctx, |t| t.subtrees = SubtreePass::Always),
        plan(&g.ctx, |t| {
            t.subtrees = SubtreePass::Always;
            t.lookback_nodes = false
        }),
        // (the treelet pass's scratch through its address too)
        plan(&g.ctx, |t| (t.subtrees, t.treelets) = (SubtreePass::Always, true)),
        // (the H100 row's one-pass reference scan and shared-memory sort, whatever the device's row)
        plan(&g.ctx, |t| (t.subtrees, t.one_pass_refs, t.register_sort) = (SubtreePass::Always, true, false)),
        // (the big roots' kernels through their addresses)
        plan(&g.ctx, |t| (t.subtrees, t.subtree_big) = (SubtreePass::Always, true)),
    ];
    for m in [scene("teapot.obj.gz"), scene("CornellBox-Sphere.obj.gz")] {
        for p in &plans {
            let (want, winfo) = build_mesh(&g.ctx, g.kernels.build(), &m, p).unwrap();
            let (got, info) = build_mesh(&capped, g.kernels.build(), &m, p).unwrap();
            assert!(
                !winfo.addressed && info.addressed,
                "{}: addressed {} / {}",
                m.name,
                winfo.addressed,
                info.addressed
            );
            assert_eq!(got.nodes, want.nodes, "{}: nodes differ through addresses", m.name);
            assert_eq!(got.refs, want.refs, "{}: leaf references differ through addresses", m.name);
            check(&got, &m).unwrap();
        }
    }
    // the capped context refuses to trace what it cannot bind (the teapot's tree with leaves of
    // one: 390 KiB of nodes), with a clear error
    let m = scene("teapot.obj.gz");
    let small = kdtree_vk::Gpu { ctx: capped.clone(), kernels: kdtree_vk::kernels::Kernels::new(&capped).unwrap() };
    let built = small.build_with(&m, BuilderKind::Gpu, &leaves_of_one()).unwrap();
    let e = small.render(&m, &built, &Camera::frame(&m.bounds(), 45.0, 1.0), 64, 64).err().unwrap().to_string();
    assert!(e.contains("maxStorageBufferRange"), "{e}");
    println!("ROBUSTNESS | limits | build beyond maxStorageBufferRange (128 KiB) | 2 scenes x 4 plans | same trees");
}

#[test]
fn coarse_timestamps_time_the_same_build() {
    // Tuning::phase_timestamps off: only the build's start and end are written; the same tree, a
    // total and no phase times
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let m = scene("suzanne.obj.gz");
    let (want, winfo) =
        build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.phase_timestamps = true)).unwrap();
    let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.phase_timestamps = false)).unwrap();
    assert_eq!((got.nodes, got.refs), (want.nodes, want.refs), "coarse timestamps changed the tree");
    assert!(winfo.times.phases.split_ms > 0.0 && winfo.times.levels.len() > 1, "{:?}", winfo.times);
    assert!(info.times.total_ms > 0.0 && info.times.phases.split_ms == 0.0 && info.times.levels.is_empty());
    // Tuning::light_barriers: compute -> compute barriers within a level, the same tree (lavapipe
    // runs the passes in order either way: what it shows is that the passes and their order are
    // the same; the device runs are what test the barriers)
    for (subtrees, phases) in [(SubtreePass::Always, false), (SubtreePass::Never, true)] {
        let p =
            |light| plan(&g.ctx, |t| (t.subtrees, t.phase_timestamps, t.light_barriers) = (subtrees, phases, light));
        let (a, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &p(false)).unwrap();
        let (b, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &p(true)).unwrap();
        assert_eq!((b.nodes, b.refs), (a.nodes, a.refs), "light barriers changed the tree ({subtrees:?})");
    }
}

#[test]
fn rebuilds_record_only_the_levels_the_last_tree_used() {
    // Capacities::levels: a rebuild with the capacities a build returned records the levels its
    // tree used plus LEVEL_MARGIN, and gives the same tree without a re-run; with too few levels
    // (or bin passes) recorded the build pauses on the GPU before the first level it lacks, and a
    // second submission continues it from there with the depth cap: again the same tree, without
    // a re-run. With the levels dispatched from the arguments the level's end writes (lavapipe's
    // row) and directly (the H100's), whose levels after a pause run whatever the state holds
    let Some(g) = gpu() else { return };
    use kdtree_vk::gpu_types::BUILD_DIRECT_LEVELS_MAX;
    use kdtree_vk::kernels::build::{
        build_mesh, build_mesh_with_capacities, Capacities, CONTINUE_LEVELS, LEVEL_MARGIN,
    };
    for name in ["CornellBox-Original.obj.gz", "suzanne.obj.gz", "teapot.obj.gz"] {
        let m = scene(name);
        let modes = [SubtreePass::Never, SubtreePass::Always].map(|s| [(s, false), (s, true)]).concat();
        for (subtrees, direct) in modes {
            let what = format!("{name}, {subtrees:?}, direct {direct}");
            let direct_levels_max = if direct { BUILD_DIRECT_LEVELS_MAX } else { 0 };
            let plan = |ctx: &kdtree_vk::vk::Context, edit: &dyn Fn(&mut Tuning)| {
                plan(ctx, |t| {
                    t.direct_levels_max = direct_levels_max;
                    edit(t)
                })
            };
            // (the first build with every level to the depth cap, `first-all`: `full` is the cap + 1;
            // the shipped `first-guess` is checked against it below)
            let p = plan(&g.ctx, &|t| (t.subtrees, t.guess_first_levels) = (subtrees, false));
            let (want, first) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
            let full = first.times.recorded_levels;
            let used = first.level_stats.len() as u32;
            assert_eq!(first.capacities.levels, (used + LEVEL_MARGIN).min(full), "{what}");
            // and the bin pass only up to the last level with large nodes
            let binned = first.level_stats.iter().rposition(|l| l[3] > 0).map_or(0, |l| l as u32 + 1);
            assert_eq!(first.capacities.bin_levels, (binned + LEVEL_MARGIN).min(full), "{what}");
            let b = |cap| build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &p, cap).unwrap();
            let (got, again) = b(first.capacities);
            assert_eq!((again.retries, again.times.recorded_levels), (0, first.capacities.levels), "{what}");
            // a first build that records the levels its tree is expected to use (knob
            // `first-guess`, with the subtree pass; without it every level): the same tree, and a
            // continuation for every CONTINUE_LEVELS levels the tree uses beyond the guess (none
            // on these scenes)
            let pg = plan(&g.ctx, &|t| (t.subtrees, t.guess_first_levels) = (subtrees, true));
            let (got_g, first_g) = build_mesh(&g.ctx, g.kernels.build(), &m, &pg).unwrap();
            assert_eq!((&got_g.nodes, &got_g.refs), (&want.nodes, &want.refs), "{what}: first-guess's tree differs");
            let guess = Capacities::first_levels(m.triangle_count() as u32).min(full);
            let guessed = if subtrees == SubtreePass::Always { guess } else { full };
            let ran = (first_g.retries, first_g.times.recorded_levels, first_g.continuations);
            let continuations = used.saturating_sub(guessed).div_ceil(CONTINUE_LEVELS);
            assert_eq!(ran, (0, guessed, continuations), "{what}: first-guess");
            // with no margin (`Tuning::level_margin`, knob `margin=0`) exactly the levels used
            let p0 = plan(&g.ctx, &|t| (t.subtrees, t.level_margin) = (subtrees, 0));
            let (_, first0) = build_mesh(&g.ctx, g.kernels.build(), &m, &p0).unwrap();
            let (got0, again0) =
                build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &p0, first0.capacities).unwrap();
            let ran = (again0.retries, again0.continuations, again0.times.recorded_levels);
            assert_eq!(ran, (0, 0, used), "{what}: margin 0");
            assert_eq!((&got0.nodes, &got0.refs), (&want.nodes, &want.refs), "{what}: margin 0's tree differs");
            // with `settle` (Tuning::settle_margin) no margin once two trees in a row used the same
            // levels, and the margin back at the first change
            let ps = plan(&g.ctx, &|t| (t.subtrees, t.settle_margin) = (subtrees, true));
            let bs = |cap| build_mesh_with_capacities(&g.ctx, g.kernels.build(), &m, &ps, cap).unwrap();
            let (_, f1) = build_mesh(&g.ctx, g.kernels.build(), &m, &ps).unwrap();
            let fit = |c: Capacities| (c.levels, c.bin_levels);
            let margin = ((used + LEVEL_MARGIN).min(full), (binned + LEVEL_MARGIN).min(full));
            assert_eq!(fit(f1.capacities), margin, "{what}: settle, the first fit");
            // (a rebuild whose levels are ranked uses a level fewer than the first build: the
            // early roots, Tuning::early_roots; then the margin stays until the next rebuild)
            let (_, mut r1) = bs(f1.capacities);
            let used_r = r1.level_stats.len() as u32;
            assert!(used_r == used || (used_r + 1 == used && r1.ranked_levels > 0), "{what}: {used_r} levels");
            if used_r != used {
                assert_eq!(fit(r1.capacities), ((used_r + LEVEL_MARGIN).min(full), margin.1), "{what}: settle");
                r1 = bs(r1.capacities).1;
            }
            assert_eq!(fit(r1.capacities), (used_r, binned), "{what}: settle, the same levels again");
            let (got_s, r2) = bs(r1.capacities);
            let ran = (r2.retries, r2.continuations, r2.times.recorded_levels);
            assert_eq!(ran, (0, 0, used_r), "{what}: settled");
            assert_eq!((&got_s.nodes, &got_s.refs), (&want.nodes, &want.refs), "{what}: the settled tree differs");
            let (_, r3) = bs(Capacities { used: [used_r + 1, binned], ..r2.capacities });
            assert_eq!(fit(r3.capacities), ((used_r + LEVEL_MARGIN).min(full), margin.1), "{what}: settle, a change");
            let ran = (first.continuations, again.continuations);
            assert_eq!(ran, (0, 0), "{what}: a build with the levels it needs continued");
            assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "{what}: the rebuild's tree differs");
            if subtrees == SubtreePass::Always && name.starts_with("Cornell") {
                // the subtree pass takes the 34-triangle root: one level of the depth cap's 15
                assert!(used == 1 && full > used + LEVEL_MARGIN, "{what}: {used} of {full} levels used");
            }
            // a large node past the bin passes recorded: paused before its level, continued with
            // every bin pass
            if binned > 1 {
                let (got, short) = b(Capacities { bin_levels: 1, ..first.capacities });
                let ran = (short.retries, short.continuations);
                assert_eq!(ran, (0, 1), "{what}: a large node on level 1 without its bin pass");
                assert!(short.times.continue_ms > 0.0, "{what}: {:?}", short.times);
                assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "{what}: the continued tree differs");
            }
            // every number of levels short of the tree's: paused there, the rest continued
            for levels in [1, used / 2, used - 1].into_iter().filter(|&l| l >= 1) {
                let (got, short) = b(Capacities { levels, ..first.capacities });
                // (one level is enough where the subtree pass takes the root; the levels of the
                // rebuild's tree: a level fewer where its levels are ranked, the early roots)
                let used_again = again.level_stats.len() as u32;
                let continuations = used_again.saturating_sub(levels).div_ceil(CONTINUE_LEVELS);
                let ran = (short.retries, short.continuations, short.times.recorded_levels);
                assert_eq!(ran, (0, continuations, levels), "{what}: {levels} of {used} levels recorded");
                assert_eq!(short.depth, again.depth, "{what}: {levels} levels recorded");
                let what = format!("{what}, {levels} levels recorded");
                assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "{what}: the continued tree differs");
            }
        }
    }
}

#[test]
fn the_two_pass_scans_build_the_tree_the_three_pass_scans_build() {
    // Tuning::two_pass_scans: the triangles', each level's references', the subtree roots' and,
    // without look-back, each level's nodes' scans without a pass 2 of their own - SCAN_SHORT
    // where the capacity is at most BUILD_SCAN_SHORT_MAX, else pass 1's last workgroup scanning
    // the block sums; the same sums, so the same tree node for node. Three meshes of short scans,
    // one whose references' capacity is beyond them (the fused pass 1)
    let Some(g) = gpu() else { return };
    use kdtree_vk::gpu_types::BUILD_SCAN_SHORT_MAX as SHORT;
    use kdtree_vk::kernels::build::{build_mesh, Capacities};
    let mut rng = rand::rngs::StdRng::seed_from_u64(29);
    let meshes = [
        (scene("teapot.obj.gz"), false),
        (shapes::random_soup(&mut rng, 3000), false),
        (scene("CornellBox-Sphere.obj.gz"), false),
        // (69k triangles: a capacity beyond SHORT; a 40k random soup of large, overlapping
        // triangles took 2 minutes a build on lavapipe)
        (scene("stanford-bunny.obj.gz"), true),
    ];
    for (m, long) in meshes {
        let n = m.triangle_count() as u32;
        for (subtrees, lookback) in [(SubtreePass::Never, true), (SubtreePass::Always, false)] {
            let base = plan(&g.ctx, |t| (t.subtrees, t.lookback_nodes, t.two_pass_scans) = (subtrees, lookback, false));
            let mut short = base;
            short.tuning.two_pass_scans = true;
            let cap = Capacities::for_build(n, &short);
            assert_eq!(cap.refs > SHORT, long, "{}: {cap:?}", m.name);
            let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &base).unwrap();
            let (got, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &short).unwrap();
            let what = format!("{}: {subtrees:?}, look-back {lookback}", m.name);
            assert_eq!(got.nodes, want.nodes, "{what}: nodes differ");
            assert_eq!(got.refs, want.refs, "{what}: leaf references differ");
        }
    }
}

#[test]
fn the_treelet_order_is_the_levels_tree_renumbered_as_its_cpu_twin_does() {
    // Tuning::treelets: after the levels (and the subtree pass), the levels' nodes in treelet
    // order. Node for node what the CPU twin makes of the levels' order, the same tree up to
    // numbering (the checker, the depth-first list, the leaf references), and it moved nodes
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    use kdtree_vk::kernels::build_twin::treelet_order;
    let mut meshes: Vec<Mesh> =
        ["CornellBox-Sphere.obj.gz", "suzanne.obj.gz", "teapot.obj.gz"].iter().map(|s| scene(s)).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    meshes.extend([shapes::random_soup(&mut rng, 3000), shapes::voxel_terrain(12)]);
    for m in &meshes {
        for subtrees in [SubtreePass::Never, SubtreePass::Always] {
            let (a, info) = build_mesh(
                &g.ctx,
                g.kernels.build(),
                m,
                &plan(&g.ctx, |t| (t.subtrees, t.treelets) = (subtrees, false)),
            )
            .unwrap();
            let (b, _) = build_mesh(
                &g.ctx,
                g.kernels.build(),
                m,
                &plan(&g.ctx, |t| (t.subtrees, t.treelets) = (subtrees, true)),
            )
            .unwrap();
            let counts: Vec<u32> = info.level_stats.iter().map(|l| l[0]).collect();
            let level_nodes = counts.iter().sum::<u32>() as usize;
            let want = treelet_order(&a.nodes, &counts, level_nodes).unwrap();
            let what = format!("{} ({subtrees:?}, {level_nodes} level nodes)", m.name);
            if let Some(i) = (0..want.len()).find(|&i| want[i] != b.nodes[i]) {
                panic!("{what}: node {i} is {:?}, the twin's {:?}", b.nodes[i], want[i]);
            }
            assert_eq!(b.nodes.len(), a.nodes.len(), "{what}");
            assert_eq!(b.refs, a.refs, "{what}: leaf references differ");
            check(&b, m).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(canonical(&b), canonical(&a), "{what}: not the levels' tree");
            // (past three levels a cluster's last pair has children of the next band, and the
            // levels' order places none of them where the treelet order does)
            let moved = (0..a.nodes.len()).filter(|&i| a.nodes[i] != b.nodes[i]).count();
            assert!(counts.len() <= 4 || moved > 0, "{what}: the treelet order moved no node");
        }
    }
}

#[test]
fn a_scene_of_one_big_subtree_builds_the_levels_tree_at_every_workgroup_size() {
    // scenes of 65 to 256 triangles: the root itself is a big subtree root (build_subtree_big.glsl
    // builds the whole tree), leaves of one to eight, every subtree workgroup size
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for (tris, leaf) in [(200usize, 1u32), (250, 2), (120, 8), (90, 1), (256, 1), (240, 3)] {
        let m = shapes::random_soup(&mut rng, tris);
        let bp = BuildParams { max_leaf_refs: leaf, ..Default::default() };
        let levels = Plan::new(&bp, &Tuning { subtrees: SubtreePass::Never, ..Tuning::for_device(&g.ctx) }, &[]);
        let (want, _) = build_mesh(&g.ctx, g.kernels.build(), &m, &levels).unwrap();
        for wg in [64, 128, 256] {
            let t = Tuning {
                subtrees: SubtreePass::Always,
                subtree_big: true,
                subtree_wg: wg,
                subtree_wg_small: 0,
                ..Tuning::for_device(&g.ctx)
            };
            let p = Plan::new(&bp, &t, &[]);
            let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &p)
                .unwrap_or_else(|e| panic!("{tris} triangles, leaves of {leaf}, {wg} threads: {e}"));
            check(&got, &m).unwrap();
            assert_eq!(info.level_stats.len(), 1, "{tris} triangles: the root is the only level's node");
            assert_eq!(info.retries, 0, "{tris} triangles, leaves of {leaf}, {wg} threads: cut short");
            assert_eq!(canonical(&got), canonical(&want), "{tris} triangles, leaves of {leaf}, {wg} threads");
        }
        // a subtree cut short (lavapipe's loop limit; here the test flag, which every subtree
        // kernel obeys): the build re-runs without the big kernel, then without the subtree pass,
        // and ends with the levels' own tree
        #[cfg(feature = "test-hooks")]
        for subtree_big in [true, false] {
            let t = Tuning { subtrees: SubtreePass::Always, subtree_big, ..Tuning::for_device(&g.ctx) };
            let mut p = Plan::new(&bp, &t, &[]);
            p.test.subtree_cut = true;
            let (got, info) = build_mesh(&g.ctx, g.kernels.build(), &m, &p).unwrap();
            let want_retries = if subtree_big { 2 } else { 1 };
            assert_eq!(info.retries, want_retries, "{tris} triangles, big {subtree_big}: re-runs after the cut");
            assert!(info.level_stats.len() > 1, "{tris}: {} levels", info.level_stats.len());
            assert_eq!(
                got.nodes, want.nodes,
                "{tris} triangles, big {subtree_big}: not the levels' tree after the cut"
            );
            assert_eq!(got.refs, want.refs, "{tris} triangles, big {subtree_big}: leaf references after the cut");
        }
    }
}

#[test]
fn leaf_boxes_hold_the_bounds_of_each_leafs_triangles() {
    // `Tuning::leaf_boxes` (off on lavapipe, on in the GPU row): beside the leaf triangles, 32
    // bytes a node, each leaf's (min, 0), (max, 0) over its triangles' vertices, an empty leaf's
    // (f32::MAX, -f32::MAX), an interior node's zeros: against the host tree read back, node for
    // node (values: which of a 0 and a -0 the GPU's min keeps is its own); the same tree as
    // without them
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::build_mesh;
    for m in [scene("teapot.obj.gz"), scene("CornellBox-Sphere.obj.gz"), scene("suzanne.obj.gz")] {
        let (want, plain) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.leaf_boxes = false)).unwrap();
        assert!(plain.leaf_boxes.is_none(), "{}: boxes without the knob", m.name);
        let (tree, gt) = build_mesh(&g.ctx, g.kernels.build(), &m, &plan(&g.ctx, |t| t.leaf_boxes = true)).unwrap();
        assert!(tree.nodes == want.nodes && tree.refs == want.refs, "{}: the tree differs", m.name);
        let bb = gt.leaf_boxes.as_ref().expect("leaf boxes within the storage-buffer range");
        assert_eq!(bb.size, 32 * tree.nodes.len() as u64);
        assert_eq!(gt.bytes(), plain.bytes() + bb.size);
        let got: Vec<[f32; 8]> = g.ctx.read(bb, tree.nodes.len()).unwrap();
        let (mut leaves, mut empty) = (0, 0);
        for (i, (n, b)) in tree.nodes.iter().zip(&got).enumerate() {
            let want = if !n.is_leaf() {
                [0.0; 8]
            } else if n.ref_count() == 0 {
                empty += 1;
                let x = f32::MAX;
                [x, x, x, 0.0, -x, -x, -x, 0.0]
            } else {
                leaves += 1;
                let (f, c) = (n.first_ref() as usize, n.ref_count() as usize);
                let (mut lo, mut hi) = (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(-f32::MAX));
                for &t in &tree.refs[f..f + c] {
                    let tb = m.tri_bounds(t as usize);
                    (lo, hi) = (lo.min(tb.min), hi.max(tb.max));
                }
                [lo.x, lo.y, lo.z, 0.0, hi.x, hi.y, hi.z, 0.0]
            };
            assert!(b.iter().zip(&want).all(|(x, y)| x == y), "{} node {i}: {b:?} != {want:?}", m.name);
        }
        assert!(leaves > 10 && empty > 0, "{}: {leaves} leaves, {empty} empty", m.name);
        // and what an uploaded tree gets on a device whose row has them (render::GpuScene::upload)
        let host = tree.leaf_boxes(&m).unwrap();
        assert_eq!(host.len(), 2 * got.len());
        assert!(got.iter().flatten().zip(host.iter().flatten()).all(|(x, y)| x == y), "{}: KdTree::leaf_boxes", m.name);
    }
}
