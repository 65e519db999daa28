//! Embedding: the example program (its own Vulkan setup, `record_build` in its own command buffer,
//! traversal from its own shader) against `kdtree-vk render`; 100 animated frames rebuilt without
//! reallocating, with the validation layer on and sampled frames checked against the brute force.
mod common;
use common::*;
use kdtree_vk::animate::Animator;
use kdtree_vk::kdtree::check::check;
use kdtree_vk::kdtree::KdTree;
use kdtree_vk::render::{self, reference, GpuScene};
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::vk::{Context, DeviceSelect};
use kdtree_vk::Gpu;
use std::path::PathBuf;
use std::process::Command;

fn read_hits(p: &std::path::Path) -> Vec<(f32, u32)> {
    std::fs::read(p)
        .unwrap()
        .chunks_exact(8)
        .map(|c| (f32::from_le_bytes(c[..4].try_into().unwrap()), u32::from_le_bytes(c[4..].try_into().unwrap())))
        .collect()
}

/// The example program's path (cargo builds the examples into target/<profile>/examples).
fn example_exe() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let ex = exe
        .parent()
        .and_then(|d| d.parent())
        .map(|d| d.join("examples/embed"))
        .unwrap_or_else(|| PathBuf::from("embed"));
    assert!(ex.exists(), "{} is missing: cargo test --release builds the examples", ex.display());
    ex
}

#[test]
fn example_embed_of_instances_matches_the_f64_brute_force() {
    if gpu().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("kdtree-embed-inst-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (w, h) = (96u32, 72u32);
    let o = Command::new(example_exe())
        .args([
            "--instances",
            "300",
            dir.join("e.png").to_str().unwrap(),
            &w.to_string(),
            &h.to_string(),
            dir.join("e.bin").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let raw = std::fs::read(dir.join("e.bin")).unwrap();
    let word = |k: usize| u32::from_le_bytes(raw[4 * k..4 * k + 4].try_into().unwrap());
    let hits: Vec<kdtree_vk::gpu_types::InstanceHit> = (0..(w * h) as usize)
        .map(|i| kdtree_vk::gpu_types::InstanceHit {
            t: f32::from_bits(word(3 * i)),
            prim: word(3 * i + 1),
            instance: word(3 * i + 2),
            ..Default::default()
        })
        .collect();
    // the same scene and camera, the rays row-major as the example's shader makes them
    let sc = kdtree_vk::scene::instanced::scatter(300, 6);
    let cam = kdtree_vk::scene::Camera::frame(&sc.bounds(), 45.0, w as f32 / h as f32);
    let (tiled, pix) = kdtree_vk::render::camera_rays(&cam, w, h);
    let mut rays = tiled.clone();
    for (r, &p) in tiled.iter().zip(&pix) {
        rays[p as usize] = *r;
    }
    let truth = kdtree_vk::render::reference::closest_hits_instanced(&sc, &rays, 0, u32::MAX);
    let v = kdtree_vk::render::instanced::compare_instanced(&hits, &truth, false);
    assert_eq!(v.report.mismatches, 0, "{:?}", v.report.examples);
    assert!(v.report.hits > (w * h / 10) as u64, "only {} hits", v.report.hits);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn example_embed_matches_render() {
    if gpu().is_none() {
        return;
    }
    let ex = example_exe();
    let dir = std::env::temp_dir().join(format!("kdtree-embed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = scenes_dir().join("teapot.obj.gz");
    let o = Command::new(&ex)
        .args([
            scene.to_str().unwrap(),
            dir.join("e.png").to_str().unwrap(),
            "160",
            "120",
            dir.join("e.bin").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(env!("CARGO_BIN_EXE_kdtree-vk"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--out",
            dir.join("r.png").to_str().unwrap(),
            "--width",
            "160",
            "--height",
            "120",
            "--hits-out",
            dir.join("r.bin").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (e, r) = (read_hits(&dir.join("e.bin")), read_hits(&dir.join("r.bin")));
    assert_eq!(e.len(), 160 * 120);
    assert_eq!(e.len(), r.len());
    let hits = r.iter().filter(|h| h.1 < 0xFFFF_FFFD).count();
    assert!(hits > 2000, "{hits}");
    for (i, (a, b)) in e.iter().zip(&r).enumerate() {
        let both = a.1 < 0xFFFF_FFFD && b.1 < 0xFFFF_FFFD;
        let neither = a.1 >= 0xFFFF_FFFD && b.1 >= 0xFFFF_FFFD;
        assert!(neither || (both && (a.0 - b.0).abs() <= 1e-4 * b.0), "pixel {i}: example {a:?} vs render {b:?}");
    }
    // the pictures are real images of the scene
    let img = image::open(dir.join("e.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (160, 120));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Animation frame `i`'s tree (64x48 camera rays from `cam`) checked and traced against the f64
/// brute force on its moved mesh, which it returns.
fn check_frame(g: &Gpu, anim: &Animator, rest: &Mesh, cam: &Camera, i: u32) -> Mesh {
    let m = anim.moved_mesh(g, rest).unwrap();
    let tree = anim.tree(g).unwrap();
    check(&tree, &m).unwrap_or_else(|e| panic!("frame {i}: {e}"));
    let s = GpuScene::upload(&g.ctx, &m, &tree).unwrap();
    let (rays, _) = render::camera_rays(cam, 64, 48);
    let (hits, _) = render::trace_rays(&g.ctx, &g.kernels, s.refs(), &rays, false).unwrap();
    let rep = render::compare(&hits, &reference::closest_hits(&m, &rays, 64));
    assert!(rep.hits > 300, "frame {i}: {} hits", rep.hits);
    assert_eq!(rep.mismatches, 0, "frame {i}: {:?}", rep.examples);
    m
}

#[test]
fn hundred_animated_frames_rebuild_in_place() {
    if gpu().is_none() {
        return;
    }
    // a context of its own with the validation layer on, so it is checked whatever the environment
    let ctx = match Context::with_validation(DeviceSelect::Auto, true) {
        Ok(c) => c,
        Err(e) if std::env::var("KDTREE_REQUIRE_GPU").as_deref() != Ok("1") => return eprintln!("skipping: {e}"),
        Err(e) => panic!("{e}"),
    };
    let g = Gpu { kernels: kdtree_vk::kernels::Kernels::new(&ctx).unwrap(), ctx };
    let rest = scene("suzanne.obj.gz");
    let cam = Camera::frame(&rest.bounds(), 60.0, 4.0 / 3.0);
    let mut anim = Animator::new(&g, &rest, 64, 48).unwrap();
    // frame 0 may grow the buffers once; after that nothing is reallocated
    anim.frame(&g, 0, &cam, false).unwrap();
    let bytes = anim.gpu_bytes();
    for i in 1..100 {
        // the checked frames' builds record 3 levels: they pause and continue (its tree has more)
        if i % 33 == 0 {
            anim.shorten_levels(3);
        }
        let (t, _) = anim.frame(&g, i, &cam, false).unwrap();
        assert!(t.build_ms > 0.0 && t.trace_ms > 0.0);
        assert_eq!(t.continued, i % 33 == 0, "frame {i}");
        assert_eq!(anim.gpu_bytes(), bytes, "frame {i} reallocated");
        if i % 33 == 0 {
            let m = check_frame(&g, &anim, &rest, &cam, i);
            // it really moved
            assert_ne!(m.positions, rest.positions, "frame {i} did not deform");
        }
    }
    let msgs = g.ctx.take_validation_messages();
    assert!(msgs.is_empty(), "{msgs:#?}");
}

#[cfg(feature = "test-hooks")]
#[test]
fn animated_frames_with_bounded_direct_levels_redo_a_frame_that_outgrows_them() {
    // the levels dispatched directly with bounds fitted to the last frame's tree (as `bounds`
    // does on a GPU): a deforming suzanne's frames fit in them; a frame whose bounds are cut to
    // one node a level outgrows them, is redone without (`FrameTimes::redone`) and traces like
    // the brute force; nothing is reallocated
    let Some(g) = gpu() else { return };
    use kdtree_vk::kernels::build::expert::{Plan, Tuning};
    let t = Tuning { direct_levels_max: kdtree_vk::gpu_types::BUILD_DIRECT_LEVELS_MAX, ..Tuning::for_device(&g.ctx) };
    let plan = Plan::new(&Default::default(), &Tuning { direct_bounds: true, ..t }, &[]);
    let rest = scene("suzanne.obj.gz");
    let cam = Camera::frame(&rest.bounds(), 60.0, 4.0 / 3.0);
    let mut anim = Animator::with_plan(&g, &rest, 64, 48, &plan).unwrap();
    anim.frame(&g, 0, &cam, false).unwrap();
    let bytes = anim.gpu_bytes();
    for i in 1..24 {
        let cut = i % 8 == 0;
        if cut {
            anim.set_bounds(Some(kdtree_vk::kernels::build::LevelBounds {
                refs: 2048,
                nodes: 1,
                groups: 16,
                mids: 16,
            }));
        }
        let (t, _) = anim.frame(&g, i, &cam, false).unwrap();
        assert_eq!(t.redone, cut, "frame {i}");
        assert_eq!(anim.gpu_bytes(), bytes, "frame {i} reallocated");
        if cut {
            check_frame(&g, &anim, &rest, &cam, i);
        }
    }
}

#[test]
fn shipped_glsl_is_exposed() {
    assert!(kdtree_vk::embed::KDTREE_TRACE_GLSL.contains("uint kd_trace("));
    assert!(kdtree_vk::embed::KDTREE_INSTANCES_GLSL.contains("uint kd_trace_instances("));
    assert!(kdtree_vk::embed::COMMON_GLSL.contains("struct KdNode"));
    let _ = scene::default_scene::camera();
}

#[test]
fn memory_requirements_list_what_create_outputs_allocates() {
    let Some(g) = gpu() else { return };
    let b = kdtree_vk::embed::KdBuilder::new(&g.ctx).unwrap();
    let p = Default::default();
    let req = b.memory_requirements(5000, 3000, &p);
    let out = b.create_outputs(5000, 3000, &p).unwrap();
    assert_eq!(req.total_bytes, req.buffers.iter().map(|x| x.1).sum::<u64>());
    // every device buffer of the outputs, plus the host-visible status copy listed last
    let (name, status) = *req.buffers.last().unwrap();
    assert_eq!(name, "kd build status");
    assert_eq!(req.total_bytes - status, out.bytes());
}

#[test]
fn from_raw_names_every_requirement_the_engines_device_misses() {
    if gpu().is_none() {
        return;
    }
    use ash::vk;
    // an engine's device created without what the crate needs: no push descriptors
    let entry = unsafe { ash::Entry::load() }.unwrap();
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_2);
    let instance =
        unsafe { entry.create_instance(&vk::InstanceCreateInfo::default().application_info(&app), None) }.unwrap();
    let physical = unsafe { instance.enumerate_physical_devices() }.unwrap()[0];
    assert!(unsafe { kdtree_vk::vk::unmet_requirements(&instance, physical) }.is_empty(), "the test device is usable");
    let req = kdtree_vk::vk::requirements();
    let qf = unsafe { instance.get_physical_device_queue_family_properties(physical) }
        .iter()
        .position(|q| q.queue_flags.contains(req.queue_flags))
        .unwrap() as u32;
    let prio = [1.0f32];
    let qci = [vk::DeviceQueueCreateInfo::default().queue_family_index(qf).queue_priorities(&prio)];
    let device =
        unsafe { instance.create_device(physical, &vk::DeviceCreateInfo::default().queue_create_infos(&qci), None) }
            .unwrap();
    let raw = kdtree_vk::vk::RawDevice {
        entry: entry.clone(),
        instance: instance.clone(),
        device: device.clone(),
        physical,
        queue_family: qf,
        queue: None,
        queue_lock: None,
        allocator: None,
        enabled_extensions: &[],
        enabled_features: vk::PhysicalDeviceFeatures::default(),
    };
    // SAFETY: the handles are this test's, alive until the end of it
    let e =
        unsafe { Context::from_raw(raw) }.err().expect("a device without the requirements must be refused").to_string();
    assert!(e.contains("VK_KHR_push_descriptor was not enabled"), "{e}");
    // the extensions the requirements name for this device include the required ones
    let exts = unsafe { req.extensions_for(&instance, physical) };
    assert!(exts.contains(&ash::khr::push_descriptor::NAME));
    unsafe {
        device.destroy_device(None);
        instance.destroy_instance(None);
    }
}

/// The tree in `out` after the build `st` tells of.
fn read_outputs(ctx: &Context, out: &kdtree_vk::embed::BuildOutputs, st: &kdtree_vk::embed::BuildStatus) -> KdTree {
    let (tree, refs) = (out.tree(), out.leaf_refs());
    kdtree_vk::kernels::build::read_tree_buffers(ctx, tree, refs, st.nodes, st.leaf_refs, st.valid_triangles).unwrap()
}

/// `m` built by `b` into `out` (`record_build` in a submission of its own): its status, and its
/// tree where no flag says it is incomplete.
fn embed_build(
    ctx: &Context,
    b: &kdtree_vk::embed::KdBuilder,
    m: &Mesh,
    out: &mut kdtree_vk::embed::BuildOutputs,
) -> (kdtree_vk::embed::BuildStatus, KdTree) {
    use kdtree_vk::embed::{BuildInputs, IndexInput, VertexInput};
    let verts = kdtree_vk::vk::Buffer::from_slice(ctx, "verts", m.flat_positions()).unwrap();
    let idx = kdtree_vk::vk::Buffer::from_slice(ctx, "indices", m.flat_indices()).unwrap();
    let inputs = BuildInputs {
        vertices: VertexInput { buffer: verts.raw(), offset: 0, stride: 12, count: m.positions.len() as u32 },
        indices: Some(IndexInput { buffer: idx.raw(), offset: 0 }),
        triangles: m.triangle_count() as u32,
    };
    // SAFETY: this submission's command buffer on the builder's device; the buffers live until
    // the submission is waited for
    ctx.submit("embed build", |cmd| unsafe { b.record_build(cmd.raw(), &inputs, out) }).unwrap();
    let st = out.status(ctx).unwrap();
    // (a flagged build's tree is incomplete: not read)
    let tree = if st.levels_short || st.overflow || st.bounds_short {
        Default::default()
    } else {
        read_outputs(ctx, out, &st)
    };
    (st, tree)
}

#[test]
fn fitted_levels_rebuild_the_same_tree_or_say_they_fall_short() {
    // BuildOutputs::fit_levels: later builds record the levels and bin passes the last tree used
    // (+ LEVEL_MARGIN); the same geometry gives the same tree; a deeper scene on outputs fitted to
    // a shallow one is flagged (`levels_short`); continued, and after `all_levels`, it gives its
    // full tree. With the levels dispatched from the arguments each level's end writes (lavapipe's
    // row) and directly (the H100's), without bounds on the direct dispatches (their own test's).
    // (This pause is at the last recorded level, so no level runs after it: a pause with levels
    // recorded after it, a bin pass short, is tests/gpu_build's rebuild test)
    let Some(g) = gpu() else { return };
    use kdtree_vk::embed::KdBuilder;
    use kdtree_vk::gpu_types::BUILD_DIRECT_LEVELS_MAX;
    use kdtree_vk::kernels::build::expert::{Plan, Tuning};
    let ctx = &g.ctx;
    let b = KdBuilder::new(ctx).unwrap();
    for direct in [false, true] {
        let direct_levels_max = if direct { BUILD_DIRECT_LEVELS_MAX } else { 0 };
        let t = Tuning { direct_levels_max, direct_bounds: false, ..Tuning::for_device(ctx) };
        fitted_levels_continue(ctx, &b, &Plan::new(&Default::default(), &t, &[]), direct);
    }
}

/// The fitted-levels test on outputs with `plan` (`direct`: its levels dispatched directly).
fn fitted_levels_continue(
    ctx: &Context,
    b: &kdtree_vk::embed::KdBuilder,
    plan: &kdtree_vk::kernels::build::expert::Plan,
    direct: bool,
) {
    use kdtree_vk::embed::{BuildOutputs, BuildStatus};
    let (small, big) = (scene("CornellBox-Original.obj.gz"), scene("teapot.obj.gz"));
    let (nt, nv) = (big.triangle_count() as u32, big.positions.len() as u32);
    let mut out = b.create_outputs_planned(nt, nv, plan).unwrap();
    let read = |out: &BuildOutputs, st: &BuildStatus| read_outputs(ctx, out, st);
    let build = |m: &Mesh, out: &mut BuildOutputs| embed_build(ctx, b, m, out);
    let full = out.recorded_levels();
    let (st, want) = build(&big, &mut out);
    assert!(!st.overflow && !st.levels_short);
    out.fit_levels(ctx).unwrap();
    assert!(out.recorded_levels() <= full);
    let (st, got) = build(&big, &mut out);
    assert!(!st.overflow && !st.levels_short, "{st:?}");
    assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "the fitted rebuild's tree differs");
    // fitted to the Cornell box (12 levels, no large node), then the teapot (25, large nodes to level 3)
    build(&small, &mut out);
    out.fit_levels(ctx).unwrap();
    assert!(out.recorded_levels() < 20, "{} levels after the Cornell box", out.recorded_levels());
    let (st, _) = build(&big, &mut out);
    assert!(st.levels_short && !st.overflow && !st.bounds_short, "direct {direct}: {st:?}");
    // the paused build continued (KdBuilder::record_continuation): the rest of its levels, as many
    // continuations as it takes, then the full build's tree
    let mut continuations = 0;
    let st = loop {
        // SAFETY: this submission's command buffer on the builder's device; the paused build's
        // submission was waited for, and `out` is used by no other
        ctx.submit("embed continuation", |cmd| unsafe { b.record_continuation(cmd.raw(), &mut out) }).unwrap();
        continuations += 1;
        let st = out.status(ctx).unwrap();
        if !st.levels_short || continuations > 8 {
            break st;
        }
    };
    assert!(!st.overflow && !st.levels_short, "direct {direct}: {st:?} after {continuations} continuations");
    let t = out.times(ctx).unwrap();
    assert!(t.total_ms > 0.0 && t.continue_ms == t.total_ms, "{t:?}");
    let got = read(&out, &st);
    assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "direct {direct}: the continued tree differs");
    // a finished build does not continue
    // SAFETY: as above
    let again = ctx.submit("embed continuation", |cmd| unsafe { b.record_continuation(cmd.raw(), &mut out) });
    assert!(again.is_err(), "a finished build continued");
    out.all_levels();
    assert_eq!(out.recorded_levels(), full);
    let (st, got) = build(&big, &mut out);
    assert!(!st.overflow && !st.levels_short, "{st:?}");
    assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "the full rebuild's tree differs");
}

#[test]
fn fitted_bounds_rebuild_the_same_tree_or_say_they_fall_short() {
    // with the levels dispatched directly (as on the H100), BuildOutputs::fit_levels also bounds
    // their dispatches by the last tree's widest level (`Capacities::bounds`): the same geometry
    // gives the same tree; a wider scene on outputs fitted to a narrow one is flagged
    // (`bounds_short`, and nothing else), and after `all_levels` it gives its own tree
    let Some(g) = gpu() else { return };
    use kdtree_vk::embed::{BuildOutputs, KdBuilder};
    use kdtree_vk::kernels::build::expert::{Plan, Tuning};
    let ctx = &g.ctx;
    let b = KdBuilder::new(ctx).unwrap();
    let t = Tuning { direct_levels_max: kdtree_vk::gpu_types::BUILD_DIRECT_LEVELS_MAX, ..Tuning::for_device(ctx) };
    let plan = Plan::new(&Default::default(), &Tuning { direct_bounds: true, ..t }, &[]);
    let (narrow, wide) = (scene("suzanne.obj.gz"), scene("teapot.obj.gz"));
    let (nt, nv) = (wide.triangle_count() as u32, wide.positions.len() as u32);
    let mut out = b.create_outputs_planned(nt, nv, &plan).unwrap();
    let build = |m: &Mesh, out: &mut BuildOutputs| embed_build(ctx, &b, m, out);
    let (st, want) = build(&wide, &mut out);
    assert!(!st.overflow && !st.levels_short && !st.bounds_short, "{st:?}");
    out.fit_levels(ctx).unwrap();
    let (st, got) = build(&wide, &mut out);
    assert!(!st.overflow && !st.levels_short && !st.bounds_short, "{st:?}");
    assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "the bounded rebuild's tree differs");
    // fitted to suzanne (968 triangles, levels of at most ~1,100 references), then the teapot
    // (6,320 triangles): its first level is already wider than the bounds
    let (st, _) = build(&narrow, &mut out);
    assert!(!st.overflow && !st.bounds_short, "{st:?}");
    out.fit_levels(ctx).unwrap();
    let (st, _) = build(&wide, &mut out);
    assert!(st.bounds_short && !st.overflow && !st.levels_short, "{st:?}");
    out.all_levels();
    let (st, got) = build(&wide, &mut out);
    assert!(!st.overflow && !st.levels_short && !st.bounds_short, "{st:?}");
    assert_eq!((&got.nodes, &got.refs), (&want.nodes, &want.refs), "the tree after all_levels differs");
}
