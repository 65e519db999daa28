//! GPU tests (lavapipe in CI): the shared-struct layouts, the ray cast against the f64 brute force on
//! every CI-sized scene, sentinel-checked outputs, rendering, and the validation layer.
mod common;
use common::*;
use kdtree_vk::gpu_types::*;
use kdtree_vk::render::{self, GpuScene};
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::vk::{Buffer, BufferUsage, Context, DeviceSelect};
use kdtree_vk::{BuilderKind, Gpu};

#[test]
fn layout_probe() {
    let Some(g) = gpu() else { return };
    let ctx = &g.ctx;
    let size = std::mem::size_of::<LayoutProbe>() as u64;
    let out = Buffer::new(ctx, "probe", size, BufferUsage::Storage).unwrap();
    ctx.submit("layout probe", |cmd| {
        ctx.cmd_fill(cmd, &out, render::SENTINEL);
        ctx.transfer_to_compute(cmd);
        g.kernels.layout_probe.bind(cmd, &[&out], &());
        g.kernels.layout_probe.dispatch_1d(cmd, 1);
        ctx.compute_to_transfer(cmd);
        Ok(())
    })
    .unwrap();
    let p: LayoutProbe = ctx.read::<LayoutProbe>(&out, 1).unwrap()[0];
    let want = LayoutProbe {
        node: KdNode { a: 1, b: 2 },
        pad_node: [3, 4],
        header: KdHeader {
            bmin: [5., 6., 7., 8.],
            bmax: [9., 10., 11., 12.],
            node_count: 13,
            ref_count: 14,
            tri_count: 15,
            max_depth: 16,
        },
        ray: GpuRay { org_tmin: [17., 18., 19., 20.], dir_tmax: [21., 22., 23., 24.] },
        hit: GpuHit { t: 25., prim: 26, u: 27., v: 28. },
        trace: TracePush {
            eye: [29., 30., 31., 32.],
            lower_left: [33., 34., 35., 36.],
            du: [37., 38., 39., 40.],
            dv: [41., 42., 43., 44.],
            width: 45,
            height: 46,
            ray_count: 47,
            mode: 48,
            flags: 49,
            mask: 50,
            pad: [51, 52],
        },
        shade: ShadePush {
            light: [53., 54., 55., 56.],
            eye: [57., 58., 59., 60.],
            ray_count: 61,
            width: 62,
            height: 63,
            flags: 64,
            seed: 1001,
            pad: [1002, 1003, 1004],
        },
        bnode: BuildNode {
            bmin: [65., 66., 67., 68.],
            bmax: [69., 70., 71., 72.],
            first_ref: 73,
            ref_count: 74,
            global_index: 75,
            depth: 76,
            bad_refines: 77,
            bin_slot: 78,
            axis: 79,
            split: 80.0,
        },
        bpush: BuildPush {
            tri_count: 85,
            max_depth: 86,
            n_source: 87,
            max_groups_x: 88,
            cap_refs: 89,
            cap_level_nodes: 90,
            cap_nodes: 91,
            cap_leaf_refs: 92,
            cap_large: 93,
            max_leaf_refs: 94,
            cost_traversal: 95.0,
            cost_intersect: 96.0,
            empty_bonus: 97.0,
            flags: 98,
            vertex_count: 99,
            tiny_refs: 100,
            cap_subtrees: 101,
            mid_refs: 102,
            bin_levels: 103,
            levels_end: 104,
            bin_inline_max: 105,
            dir_refs: 1005,
            dir_nodes: 1006,
            dir_lists: 1007,
        },
        bstate: {
            let words: Vec<u32> = (105..).take(std::mem::size_of::<BuildState>() / 4).collect();
            bytemuck::pod_read_unaligned(bytemuck::cast_slice(&words))
        },
        ..bytemuck::Zeroable::zeroed()
    };
    // the two-level scene's structs: every word numbered on, as a float where the field is one
    // ('f') and as a uint elsewhere ('u')
    let kinds = [
        "ffffffffuuuuuuuu",                     // KdMeshInfo
        "ffffffffffffuuuu",                     // KdInstance
        "ffffffffffffffffffffffffffffffffuuuu", // KdInstanceGpu
        "ffffffffuuuuuuuuuuuu",                 // TlasHeader
        "ffffffffffffffff",                     // TlasNode
        "fuffuuuu",                             // InstanceHit
        "uuuuuuuu",                             // TlasPush
    ]
    .concat();
    let first = 105 + (std::mem::size_of::<BuildState>() / 4) as u32;
    let tail: Vec<u32> =
        kinds.chars().zip(first..).map(|(c, n)| if c == 'f' { (n as f32).to_bits() } else { n }).collect();
    let head = std::mem::offset_of!(LayoutProbe, mesh);
    assert_eq!(
        head + tail.len() * 4,
        std::mem::size_of::<LayoutProbe>(),
        "the probe's tail has a field unaccounted for"
    );
    let mut want = want;
    bytemuck::bytes_of_mut(&mut want)[head..].copy_from_slice(bytemuck::cast_slice(&tail));
    assert_eq!(p, want);
    // the indirect-dispatch offsets name the words the GLSL struct puts there
    let words: &[u32] = bytemuck::cast_slice(std::slice::from_ref(&p.bstate));
    for off in [BuildState::DISP_SPLIT_MID, BuildState::DISP_SUBTREE, BuildState::DISP_SUBTREE_SCAN] {
        assert_eq!(words[off as usize / 4], 105 + off as u32 / 4);
    }
}

fn verify_scene(g: &Gpu, mesh: &Mesh, cam: &Camera, w: u32, h: u32) {
    let built = g.build(mesh, BuilderKind::Cpu).unwrap();
    let rep = g.verify(mesh, &built, cam, w, h).unwrap();
    assert_eq!(rep.rays, (w * h) as u64);
    assert!(
        rep.hits > rep.rays / 10,
        "{}: only {} of {} rays hit: camera misses the scene",
        mesh.name,
        rep.hits,
        rep.rays
    );
    assert_eq!(rep.mismatches, 0, "{}: {:?}", mesh.name, rep.examples);
    assert!(rep.max_rel_t_error <= render::REL_T_TOLERANCE);
}

#[test]
fn gpu_trace_matches_brute_force_on_shared_scenes() {
    let Some(g) = gpu() else { return };
    for name in [
        "CornellBox-Original.obj.gz",
        "CornellBox-Sphere.obj.gz",
        "suzanne.obj.gz",
        "teapot.obj.gz",
        "stanford-bunny.obj.gz",
        "sponza_dabrovic.obj.gz",
    ] {
        let m = scene(name);
        let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
        verify_scene(&g, &m, &cam, 256, 256);
    }
}

#[test]
fn gpu_trace_matches_brute_force_inside_sponza() {
    // a view from inside the atrium, where the flat axis-aligned floors and walls are
    let Some(g) = gpu() else { return };
    let m = scene("sponza_dabrovic.obj.gz");
    let cam = Camera {
        eye: glam::Vec3::new(-10.0, 2.0, 0.5),
        target: glam::Vec3::new(8.0, 4.0, -0.5),
        up: glam::Vec3::Y,
        fov_deg: 70.0,
    };
    verify_scene(&g, &m, &cam, 256, 256);
}

#[test]
fn gpu_trace_matches_brute_force_on_default_scene() {
    let Some(g) = gpu() else { return };
    let m = scene::default_scene::mesh();
    verify_scene(&g, &m, &scene::default_scene::camera(), 320, 240);
}

#[test]
fn render_writes_every_pixel_and_sees_the_scene() {
    let Some(g) = gpu() else { return };
    let m = scene::default_scene::mesh();
    let built = g.build(&m, BuilderKind::Cpu).unwrap();
    let img = g.render(&m, &built, &scene::default_scene::camera(), 160, 120).unwrap();
    assert_eq!(img.rgba.len(), 160 * 120 * 4);
    // every pixel is opaque (the sentinel's alpha is 0xDE) and the room fills the view
    assert!(img.rgba.chunks(4).all(|p| p[3] == 255));
    assert!(img.primary_hits > 160 * 120 * 6 / 10, "{}", img.primary_hits);
    assert!(img.shadow_rays > 0 && img.shadow_rays <= img.primary_hits);
    // the GPU-side counts agree with the hit buffer itself
    assert_eq!(img.hits.len(), 160 * 120);
    assert_eq!(img.primary_hits, img.hits.iter().filter(|h| h.prim < KD_SKIPPED).count() as u64);
    // shading varies: not a flat image
    let distinct: std::collections::HashSet<_> = img.rgba.chunks(4).map(|p| (p[0], p[1], p[2])).collect();
    assert!(distinct.len() > 100, "{}", distinct.len());
}

/// The rendered image (primary rays, shadow rays, shading) against the one rendered from the f64
/// brute force: pixels may differ only where f32 and f64 disagree about a shadow or a silhouette.
#[test]
fn rendered_image_matches_brute_force_image() {
    let Some(g) = gpu() else { return };
    for (m, cam) in [(scene::default_scene::mesh(), scene::default_scene::camera()), {
        let m = scene("teapot.obj.gz");
        let c = Camera::frame(&m.bounds(), 45.0, 96.0 / 72.0);
        (m, c)
    }] {
        let built = g.build(&m, BuilderKind::Gpu).unwrap();
        let (w, h) = (96, 72);
        let img = g.render(&m, &built, &cam, w, h).unwrap();
        let want = render::reference::reference_image(&m, &cam, render::default_light(&m), w, h);
        let differ =
            img.rgba.chunks(4).zip(want.chunks(4)).filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > 2)).count();
        let rmse = render::reference::image_rmse(&img.rgba, &want);
        eprintln!("{}: {differ} of {} pixels differ by more than 2/255, RMSE {rmse:.5}", m.name, w * h);
        assert!(differ * 100 <= (w * h) as usize, "{}: {differ} pixels differ", m.name);
        assert!(rmse < 0.02, "{}: RMSE {rmse}", m.name);
    }
}

#[test]
fn bad_rays_and_cameras_are_rejected() {
    let Some(g) = gpu() else { return };
    let m = scene("suzanne.obj.gz");
    let built = g.build(&m, BuilderKind::Cpu).unwrap();
    let s = GpuScene::upload(&g.ctx, &m, built.tree().unwrap()).unwrap();
    let bad = [GpuRay { org_tmin: [f32::NAN, 0., 0., 0.], dir_tmax: [0., 0., 1., 1e30] }];
    let e = render::trace_rays(&g.ctx, &g.kernels, s.refs(), &bad, false).unwrap_err().to_string();
    assert!(e.contains("ray 0 has a NaN or infinite component"), "{e}");
    let bad = [GpuRay { org_tmin: [0., 0., 0., 0.], dir_tmax: [0., 0., 0., 1e30] }];
    let e = render::trace_rays(&g.ctx, &g.kernels, s.refs(), &bad, false).unwrap_err().to_string();
    assert!(e.contains("zero direction"), "{e}");
    let cam = Camera { eye: glam::Vec3::ONE, target: glam::Vec3::ONE, up: glam::Vec3::Y, fov_deg: 45.0 };
    let e = g.render(&m, &built, &cam, 8, 8).err().unwrap().to_string();
    assert!(e.contains("eye and target are the same point"), "{e}");
    let cam = Camera { eye: glam::Vec3::ZERO, target: glam::Vec3::ONE, up: glam::Vec3::ZERO, fov_deg: 45.0 };
    let e = g.render(&m, &built, &cam, 8, 8).err().unwrap().to_string();
    assert!(e.contains("up vector is zero"), "{e}");
}

#[test]
fn corrupt_tree_faults_instead_of_hanging() {
    let Some(g) = gpu() else { return };
    let m = scene("suzanne.obj.gz");
    let mut t = g.build(&m, BuilderKind::Cpu).unwrap().into_tree().unwrap();
    // make node 0 point at itself: an endless loop without the step bound
    let n = t.nodes[0];
    t.nodes[1] = KdNode::interior(n.axis(), n.split(), 0);
    t.nodes[2] = KdNode::interior(n.axis(), n.split(), 0);
    let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
    let e = g.render(&m, &t, &cam, 32, 32).err().expect("a corrupt tree must be reported").to_string();
    assert!(e.contains("traversal fault"), "{e}");
}

#[test]
fn validation_layer_is_silent() {
    if gpu().is_none() {
        return;
    }
    let ctx = match Context::with_validation(DeviceSelect::Auto, true) {
        Ok(c) => c,
        Err(e) if std::env::var("KDTREE_REQUIRE_GPU").as_deref() != Ok("1") => {
            eprintln!("skipping: {e}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    assert!(ctx.validation_enabled());
    let k = kdtree_vk::kernels::Kernels::new(&ctx).unwrap();
    let g = Gpu { ctx, kernels: k };
    let m = scene("teapot.obj.gz");
    let built = g.build(&m, BuilderKind::Cpu).unwrap();
    let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
    g.render(&m, &built, &cam, 64, 64).unwrap();
    g.verify(&m, &built, &cam, 32, 32).unwrap();
    let msgs = g.ctx.take_validation_messages();
    assert!(msgs.is_empty(), "{msgs:#?}");
    // a silent layer must not pass: plant a known fault and expect it to be reported
    #[cfg(not(feature = "test-hooks"))]
    panic!("planting a validation fault needs --features test-hooks (the README's test command)");
    #[cfg(feature = "test-hooks")]
    {
        let scratch = Buffer::new(&g.ctx, "scratch", 64, BufferUsage::Storage).unwrap();
        let e = g
            .ctx
            .submit("validation fault", |cmd| {
                g.ctx.plant_validation_fault(cmd, &scratch);
                Ok(())
            })
            .expect_err("the validation layer did not report a planted fault");
        assert!(e.to_string().contains("validation layer reported"), "{e}");
    }
}

#[test]
fn a_gpu_build_renders_only_with_its_own_mesh() {
    // a GPU build keeps its tree and mesh on the GPU; given another mesh, render and verify refuse
    let Some(g) = gpu() else { return };
    let m = scene("suzanne.obj.gz");
    let other = scene("teapot.obj.gz");
    let built = g.build(&m, BuilderKind::Gpu).unwrap();
    assert!(built.on_gpu().is_some());
    let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
    let e = g.render(&other, &built, &cam, 16, 16).err().expect("another mesh must be refused").to_string();
    assert!(e.contains("another mesh"), "{e}");
    assert!(g.verify(&other, &built, &cam, 16, 16).is_err());
    // its own mesh renders from the GPU tree, the same image as from the host copy
    let a = g.render(&m, &built, &cam, 32, 32).unwrap();
    let b = g.render(&m, built.tree().unwrap(), &cam, 32, 32).unwrap();
    assert_eq!(a.rgba, b.rgba);
}

#[test]
fn gpu_traversal_equals_its_cpu_twin_bit_for_bit() {
    // the shear quotients (kd_div_rn) and the float-float hit distance (kd_refine_t) are computed
    // from + - * and integers alone, so the GPU's closest hits equal the twin's bits: camera rays,
    // and rays leaving the surface from just above each hit (shadow-ray origins, where the
    // refinement matters)
    let Some(g) = gpu() else { return };
    use kdtree_vk::kdtree::traverse::{trace, TraceResult};
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(18);
    for name in ["CornellBox-Original.obj.gz", "suzanne.obj.gz", "teapot.obj.gz"] {
        let m = scene(name);
        let built = g.build(&m, BuilderKind::Cpu).unwrap();
        let tree = built.tree().unwrap();
        let s = GpuScene::upload(&g.ctx, &m, tree).unwrap();
        let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
        let (mut rays, _) = render::camera_rays(&cam, 96, 96);
        let (first, _) = render::trace_rays(&g.ctx, &g.kernels, s.refs(), &rays, false).unwrap();
        for (r, h) in rays.clone().iter().zip(&first) {
            if h.prim < KD_SKIPPED {
                let o = glam::Vec3::from_slice(&r.org_tmin[..3]) + glam::Vec3::from_slice(&r.dir_tmax[..3]) * h.t;
                let d = glam::Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                rays.push(GpuRay { org_tmin: [o.x, o.y, o.z, 1e-4], dir_tmax: [d.x, d.y, d.z, 1e30] });
            }
        }
        let (hits, _) = render::trace_rays(&g.ctx, &g.kernels, s.refs(), &rays, false).unwrap();
        let mut differ = Vec::new();
        for (i, (r, h)) in rays.iter().zip(&hits).enumerate() {
            let o = glam::Vec3::from_slice(&r.org_tmin[..3]);
            let d = glam::Vec3::from_slice(&r.dir_tmax[..3]);
            let same = match trace(tree, &m, o, d, r.org_tmin[3], r.dir_tmax[3], false) {
                TraceResult::Hit { prim, t } => h.prim == prim && h.t.to_bits() == t.to_bits(),
                TraceResult::Miss => h.prim == kdtree_vk::gpu_types::KD_MISS,
                TraceResult::Fault => false,
            };
            if !same {
                differ.push(i);
            }
        }
        let n_hits = hits.iter().filter(|h| h.prim < KD_SKIPPED).count();
        assert!(n_hits > rays.len() / 8, "{name}: {n_hits} hits of {}", rays.len());
        assert!(
            differ.is_empty(),
            "{name}: {} of {} rays differ, first {:?}",
            differ.len(),
            rays.len(),
            &differ[..differ.len().min(8)]
        );
    }
}

#[test]
fn the_bench_workload_gives_every_tree_the_same_rays_and_each_kind_matches_the_brute_force() {
    use kdtree_vk::bench::workload::{RayKind, Workload};
    use kdtree_vk::kernels::trace::TraceVariant;
    let Some(g) = gpu() else { return };
    let m = scene("teapot.obj.gz");
    let (w, h) = (160, 120);
    let cam = Camera::frame(&m.bounds(), 45.0, w as f32 / h as f32);
    let cpu_tree = kdtree_vk::kdtree::cpu::build(&m, &Default::default());
    let cpu = GpuScene::upload(&g.ctx, &m, &cpu_tree).unwrap();
    let gpu_tree = g.build(&m, BuilderKind::Gpu).unwrap().into_tree().unwrap();
    let gs = GpuScene::upload(&g.ctx, &m, &gpu_tree).unwrap();
    let a = Workload::new(&g, &m, cpu.refs(), &cam, w, h, 40).unwrap();
    let b = Workload::new(&g, &m, gs.refs(), &cam, w, h, 40).unwrap();
    // the same rays from either tree wherever the primary hits agree (ties at shared edges may pick
    // either triangle), and they agree almost everywhere
    let same: Vec<bool> = a.primary_hits.iter().zip(&b.primary_hits).map(|(x, y)| x == y).collect();
    assert!(same.iter().filter(|&&s| s).count() * 100 >= same.len() * 99);
    for k in RayKind::ALL {
        let (ra, rb) = (a.read_rays(&g, k).unwrap(), b.read_rays(&g, k).unwrap());
        for (i, s) in same.iter().enumerate() {
            if *s {
                assert_eq!(bytemuck::bytes_of(&ra[i]), bytemuck::bytes_of(&rb[i]), "{k:?} ray {i}");
            }
        }
        // both trees, every kind: no mismatch on the sample (whole tiles: 25 of 64 rays)
        for (s, nodes) in [(cpu.refs(), cpu_tree.nodes.len()), (gs.refs(), gpu_tree.nodes.len())] {
            // (without the leaf boxes an upload makes where the device ships them, the H100's row:
            // the plain kernels first, the boxes below)
            let s = kdtree_vk::kernels::trace::SceneRefs { boxes: None, ..s };
            // (the `trace=wide` ablation's records: wide_nodes fills its buffer with the sentinel,
            // then writes all 32 bytes of every node; a record it missed would read as a faulting
            // leaf)
            let wb = kdtree_vk::kernels::trace::wide_nodes(&g.ctx, &g.kernels, s.tree, nodes as u32).unwrap();
            let ws = kdtree_vk::kernels::trace::SceneRefs { wide: Some(&wb), ..s };
            let (_, hits) = a.trace(&g, s, k, TraceVariant::Shipped, false, true).unwrap();
            let rep = a.check(k, &hits);
            assert_eq!(rep.rays, 25 * 64);
            assert_eq!(rep.mismatches, 0, "{k:?}: {:?}", rep.examples);
            assert!(rep.hits > 0, "{k:?}: a sample that hits nothing checks little");
            // the f64-free kernel: what ships here, unless the device ships the f64 one
            let (_, ff) = a.trace(&g, s, k, TraceVariant::FloatFloat, false, true).unwrap();
            let bits = |h: &[GpuHit]| bytemuck::cast_slice::<_, u32>(h).to_vec();
            if !g.ctx.f64_trace() {
                assert_eq!(bits(&ff), bits(&hits), "{k:?}: the f64-free kernel is not the shipped one");
            }
            assert_eq!(a.check(k, &ff).mismatches, 0, "{k:?} FloatFloat");
            // the f64 kernel (what ships on an H100 or H200), where the device was made with
            // shaderFloat64 (.ci/run: a pass of this test with KDTREE_F64=1, which lavapipe takes)
            if std::env::var("KDTREE_F64").is_ok_and(|v| v == "1") && g.ctx.is_cpu() {
                assert!(g.ctx.float64_enabled(), "KDTREE_F64=1 did not enable lavapipe's shaderFloat64");
            }
            if g.ctx.float64_enabled() {
                let (_, dh) = a.trace(&g, s, k, TraceVariant::F64, false, true).unwrap();
                assert_eq!(a.check(k, &dh).mismatches, 0, "{k:?} F64");
                // with the next triangle loaded ahead: the same tests, so the same hits
                let (_, dp) = a.trace(&g, s, k, TraceVariant::F64Prefetch, false, true).unwrap();
                assert_eq!(bits(&dp), bits(&dh), "{k:?} F64Prefetch");
                // with the children's records from the registers: the same nodes, the same hits
                let (_, dw) = a.trace(&g, ws, k, TraceVariant::F64Wide, false, true).unwrap();
                assert_eq!(bits(&dw), bits(&dh), "{k:?} F64Wide");
                assert!(std::env::var("KDTREE_NO_F64").is_err());
            }
            // through refs -> indices -> vertices: the very same hits as over the leaf triangles,
            // with the if-if loop, with the pop that loads nothing, at 128 and 256 threads a
            // workgroup and with a leaf's next triangle loaded ahead (the same nodes in the same
            // order, the same arithmetic)
            for v in [
                TraceVariant::Refs,
                TraceVariant::IfIf,
                TraceVariant::Stacked,
                TraceVariant::Wg128,
                TraceVariant::Wg256,
                TraceVariant::Prefetch,
            ] {
                let (_, rh) = a.trace(&g, s, k, v, false, true).unwrap();
                assert_eq!(bits(&rh), bits(&ff), "{k:?} {v:?}");
            }
            // and with each node's record beside its children's
            let (_, wh) = a.trace(&g, ws, k, TraceVariant::Wide, false, true).unwrap();
            assert_eq!(bits(&wh), bits(&ff), "{k:?} Wide");
            assert!(a.trace(&g, s, k, TraceVariant::Wide, false, true).is_err(), "Wide without its records");
            // the benchmark's ablations trace the same rays (the hardware division may move a hit
            // along an edge, never by the tolerance: none here on lavapipe, whose division is exact)
            for v in [TraceVariant::NoRefine, TraceVariant::HwDiv] {
                let (_, vh) = a.trace(&g, s, k, v, false, true).unwrap();
                assert_eq!(a.check(k, &vh).mismatches, 0, "{k:?} {v:?}");
            }
            // the counting kernel (f64-free): its hits, and counts that add up
            let p = a.profile(&g, s, k, TraceVariant::Shipped).unwrap();
            let counted = a.read_hits(&g).unwrap();
            assert_eq!(bits(&counted), bits(&ff));
            // a record loaded for each node visited: the root, a move down, a pop
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.max(1.0);
            assert!(close(p.loads, p.steps + p.leaves), "{k:?} {p:?}");
            // the wide counting kernel: the same hits and nodes, fewer records loaded (each load
            // brings a node and its two children, so at least a third of the nodes' count)
            let pw = a.profile(&g, ws, k, TraceVariant::Wide).unwrap();
            assert_eq!(bits(&a.read_hits(&g).unwrap()), bits(&ff), "{k:?} wide count");
            assert_eq!(
                (pw.steps, pw.leaves, pw.tests, pw.deepest_stack),
                (p.steps, p.leaves, p.tests, p.deepest_stack)
            );
            assert!(pw.loads < p.loads && 3.0 * pw.loads >= p.steps + p.leaves, "{k:?} {pw:?} {p:?}");
            assert!(pw.longest_loads <= p.longest_loads, "{k:?} {pw:?} {p:?}");
            // with each leaf's box of its triangles (`trace=boxes`): the brute force's hits, fewer
            // tests (a leaf whose box the ray misses in its cell skips them), the same leaves
            // reached within a few (a closest hit found in its own cell instead of an earlier one
            // may let a ray go on a little further)
            let bb = kdtree_vk::kernels::trace::leaf_boxes(&g.ctx, &g.kernels, s, nodes as u32).unwrap();
            let bs = kdtree_vk::kernels::trace::SceneRefs { boxes: Some(&bb), ..s };
            let (_, bh) = a.trace(&g, bs, k, TraceVariant::Boxes, false, true).unwrap();
            assert_eq!(a.check(k, &bh).mismatches, 0, "{k:?} Boxes");
            // what ships over a tree with leaf boxes (`Tuning::leaf_boxes`) tests them: the same
            // hits as the Boxes variant where that is the shipped arithmetic
            let (_, sh) = a.trace(&g, bs, k, TraceVariant::Shipped, false, true).unwrap();
            assert_eq!(a.check(k, &sh).mismatches, 0, "{k:?} shipped over leaf boxes");
            if !g.ctx.f64_trace() {
                assert_eq!(bits(&sh), bits(&bh), "{k:?} shipped over leaf boxes");
            }
            if g.ctx.float64_enabled() {
                let (_, dbh) = a.trace(&g, bs, k, TraceVariant::F64Boxes, false, true).unwrap();
                assert_eq!(a.check(k, &dbh).mismatches, 0, "{k:?} F64Boxes");
            }
            assert!(a.trace(&g, s, k, TraceVariant::Boxes, false, true).is_err(), "Boxes without its boxes");
            let pb = a.profile(&g, bs, k, TraceVariant::Boxes).unwrap();
            assert_eq!(a.check(k, &a.read_hits(&g).unwrap()).mismatches, 0, "{k:?} boxes count");
            assert!(pb.tests < p.tests && (pb.leaves - p.leaves).abs() <= 0.05 * p.leaves, "{k:?} {pb:?} {p:?}");
            // without the leaf triangles that cannot touch their cells (`trace=culled`, copies of
            // the tree and its leaf triangles): the brute force's hits, fewer tests, no more leaves
            let (ct, clt) =
                kdtree_vk::kernels::trace::culled_leaves(&g.ctx, &g.kernels, s, nodes as u32).unwrap().unwrap();
            let cs = kdtree_vk::kernels::trace::SceneRefs { tree: &ct, leaf_tris: Some(&clt), ..s };
            let (_, ch) = a.trace(&g, cs, k, TraceVariant::Culled, false, true).unwrap();
            assert_eq!(a.check(k, &ch).mismatches, 0, "{k:?} Culled");
            let pc = a.profile(&g, cs, k, TraceVariant::Culled).unwrap();
            assert!(pc.tests < p.tests && pc.leaves <= p.leaves * 1.05, "{k:?} {pc:?} {p:?}");
            // (a ray reaches each leaf it visits from an interior step, or the root is the leaf)
            assert!(p.steps > 1.0 && p.leaves > 0.0 && p.leaves <= p.steps + 1.0 && p.tests > 0.0, "{k:?} {p:?}");
            assert!(p.deepest_stack >= 1 && p.deepest_stack <= KD_STACK_SIZE, "{p:?}");
            // the longest ray does at least the mean ray's work; warps issue at least the rays' work
            assert!(p.longest as f64 >= p.steps + p.tests && p.lane_use > 0.0 && p.lane_use <= 1.0, "{p:?}");
        }
    }
    // diffuse rays: from just off the hit triangle, cosine-distributed about its normal on the eye's
    // side: E[cos] = 2/3, E[cos^2] = 1/2 (over 1500 rays: standard errors under 0.007)
    let rays = a.read_rays(&g, RayKind::Diffuse).unwrap();
    let (mut c1, mut c2, mut n) = (0.0f64, 0.0f64, 0usize);
    for (r, hit) in rays.iter().zip(&a.primary_hits) {
        if hit.prim >= KD_SKIPPED {
            assert!(r.dir_tmax[3] < r.org_tmin[3], "a missed pixel gets an inactive ray");
            continue;
        }
        let v = m.tri_f64(hit.prim as usize);
        let mut nrm = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
        let o = glam::DVec3::new(r.org_tmin[0] as f64, r.org_tmin[1] as f64, r.org_tmin[2] as f64);
        if nrm.dot(o - cam.eye.as_dvec3()) > 0.0 {
            nrm = -nrm;
        }
        let d = glam::DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64);
        assert!((d.length() - 1.0).abs() < 1e-5);
        let c = d.dot(nrm);
        assert!(c > 0.0, "a diffuse ray into the surface: {r:?}");
        // the origin: on the surface side of the plane, within a hair of it
        let off = (o - v[0]).dot(nrm);
        assert!(off >= 0.0 && off < 1e-3 * m.bounds().extent().length() as f64, "offset {off}");
        c1 += c;
        c2 += c * c;
        n += 1;
    }
    assert!(n > 1500, "{n} diffuse rays");
    let (m1, m2) = (c1 / n as f64, c2 / n as f64);
    assert!((m1 - 2.0 / 3.0).abs() < 0.02 && (m2 - 0.5).abs() < 0.02, "E[cos] {m1}, E[cos^2] {m2}");
    // shadow rays end just short of the light
    let light = render::default_light(&m);
    for r in a.read_rays(&g, RayKind::Shadow).unwrap().iter().filter(|r| r.dir_tmax[3] >= r.org_tmin[3]) {
        let o = glam::Vec3::from_slice(&r.org_tmin[..3]);
        let end = o + glam::Vec3::from_slice(&r.dir_tmax[..3]) * (r.dir_tmax[3] / 0.9999);
        assert!((end - light).length() < 1e-3 * (light - o).length(), "{r:?}");
    }
}

#[test]
fn gpu_builds_write_the_leaf_triangles_the_host_tree_gives() {
    let Some(g) = gpu() else { return };
    for name in ["sponza_dabrovic.obj.gz", "stanford-bunny.obj.gz", "CornellBox-Original.obj.gz"] {
        let m = scene(name);
        let built = g.build(&m, BuilderKind::Gpu).unwrap();
        let gt = built.on_gpu().unwrap();
        let want = built.tree().unwrap().leaf_triangles(&m).unwrap();
        let lt = gt.leaf_tris.as_ref().expect("leaf triangles within the storage-buffer range");
        let got: Vec<[u32; 4]> = g.ctx.read(lt, want.len()).unwrap();
        assert_eq!(got.len(), 3 * gt.ref_count as usize);
        assert!(got == want, "{name}: the leaf triangles differ from the host tree's");
        assert!(gt.times.phases.leaf_tris_ms > 0.0);
    }
}

#[test]
fn the_bench_prewarm_allocates_in_pieces_the_device_allows() {
    // `KDTREE_PREWARM_MB` (bench::prewarm): more than two maxStorageBufferRange of memory (128 MiB
    // on lavapipe), allocated, written and freed in pieces within it
    let Some(g) = gpu() else { return };
    let mib = (g.ctx.max_storage_buffer_range() >> 20) * 2 + 1;
    kdtree_vk::bench::prewarm(&g.ctx, mib).unwrap();
}

#[test]
fn the_clock_probe_runs_its_whole_chain_and_reports_ratios_to_its_fastest() {
    // bench's clock warm-up and probe (bench::clock): every thread's value is the chain's end as the
    // CPU computes it (so the work is done, not folded away), and the probe's ratio is finite, at
    // least 1 (it is over the fastest dispatch seen, itself included)
    let Some(g) = gpu() else { return };
    let ctx = &g.ctx;
    let mut c = kdtree_vk::bench::clock::Clock::new(ctx, 4).unwrap();
    c.warm(ctx).unwrap();
    let r = c.probe(ctx).unwrap();
    assert!(r.is_finite() && r >= 1.0, "ratio {r}");
    let got = c.outputs(ctx).unwrap();
    assert_eq!(got.len(), 4 * 256);
    let n = c.iterations();
    assert!(n >= 16, "{n} iterations");
    for (i, &v) in got.iter().enumerate() {
        let (mut x, mut y) = ((i & 1023) as f32 * 1e-3, 1.0f32);
        for _ in 0..n {
            x = x * (1.0 - 1.0 / 1024.0) + y;
            y = y * 0.5 + 0.375;
        }
        let want = x + y;
        assert!((v - want).abs() <= 1e-3 * want.abs(), "thread {i}: {v} where the chain of {n} ends at {want}");
    }
}
