//! Two-level scenes: the GPU's top level and traversal against the f64 brute force over every
//! instance (closest hit, any hit, back-face culling, masks), the top level's structure for counts
//! around the sort's block sizes, bad instances, and the watertight guarantee through transforms.
mod common;
use common::*;
use glam::{Affine3A, Quat, Vec3};
use kdtree_vk::gpu_types::*;
use kdtree_vk::render::instanced::{compare_instanced, GpuInstancedScene};
use kdtree_vk::render::reference::{closest_hits_instanced, intersect_f64_facing};
use kdtree_vk::scene::instanced::{scatter, shapes};
use kdtree_vk::scene::{Camera, Instance, InstancedScene, Mesh};
use kdtree_vk::{BuilderKind, Gpu};
use rand::{Rng, SeedableRng};

fn camera_rays(scene: &InstancedScene, w: u32, h: u32) -> Vec<GpuRay> {
    let b = scene.bounds();
    let cam = Camera::frame(&b, 50.0, w as f32 / h as f32);
    kdtree_vk::render::camera_rays(&cam, w, h).0
}

/// Rays from random points inside the scene's bounds in random directions, some with a finite tmax.
fn random_rays(scene: &InstancedScene, n: usize, seed: u64) -> Vec<GpuRay> {
    let b = scene.bounds();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let o = b.min + (b.max - b.min) * Vec3::new(rng.gen(), rng.gen(), rng.gen());
            let d = Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
                .normalize_or(Vec3::X);
            let tmax = if i % 3 == 0 { rng.gen_range(0.5..6.0) } else { f32::MAX };
            GpuRay { org_tmin: o.extend(0.0).into(), dir_tmax: d.extend(tmax).into() }
        })
        .collect()
}

fn check(g: &Gpu, s: &GpuInstancedScene, scene: &InstancedScene, rays: &[GpuRay], flags: u32, mask: u32) -> u64 {
    let (hits, _) = s.trace(g, rays, flags, mask).unwrap();
    let truth = closest_hits_instanced(scene, rays, flags, mask);
    let v = compare_instanced(&hits, &truth, flags & TRACE_FLAG_ANY_HIT != 0);
    assert_eq!(v.report.mismatches, 0, "{} flags {flags} mask {mask:x}: {:?}", scene.name, v.report.examples);
    v.report.hits
}

#[test]
fn facing_rule_is_counter_clockwise_seen_from_the_origin() {
    let v = [glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y]; // normal +z
    let o = glam::DVec3::new(0.2, 0.2, 1.0);
    let down = intersect_f64_facing(o, -glam::DVec3::Z, &v, 0.0, 10.0).unwrap();
    assert!(down.1, "seen from +z the triangle is counter-clockwise: a front face");
    let up = intersect_f64_facing(-o, glam::DVec3::Z, &v, 0.0, 10.0);
    assert!(up.is_none(), "the ray from -z at (-0.2, -0.2) misses");
    let up = intersect_f64_facing(glam::DVec3::new(0.2, 0.2, -1.0), glam::DVec3::Z, &v, 0.0, 10.0).unwrap();
    assert!(!up.1, "seen from -z: a back face");
}

#[test]
fn a_thousand_instances_of_ten_meshes_match_the_f64_brute_force() {
    let Some(g) = gpu() else { return };
    let scene = scatter(1000, 10);
    scene.validate().unwrap();
    let s = GpuInstancedScene::new(&g, &scene, BuilderKind::Gpu).unwrap();
    let cam = camera_rays(&scene, 96, 96);
    let hits = check(&g, &s, &scene, &cam, 0, u32::MAX);
    assert!(hits > cam.len() as u64 / 5, "only {hits} of {} camera rays hit", cam.len());
    let rnd = random_rays(&scene, 3000, 1);
    let hits = check(&g, &s, &scene, &rnd, 0, u32::MAX);
    assert!(hits > 300, "only {hits} random rays hit");
    check(&g, &s, &scene, &rnd, TRACE_FLAG_ANY_HIT, u32::MAX);
    // back faces culled: rays from inside a closed mesh see nothing of it
    let culled = check(&g, &s, &scene, &rnd, TRACE_FLAG_CULL_BACK, u32::MAX);
    assert!(culled < hits, "culling back faces removed no hit ({culled} of {hits})");
}

#[test]
fn masks_hide_instances_and_agree_with_the_reference() {
    let Some(g) = gpu() else { return };
    let mut scene = scatter(200, 4);
    for (i, inst) in scene.instances.iter_mut().enumerate() {
        inst.mask = if i % 2 == 0 { 1 } else { 2 };
    }
    let s = GpuInstancedScene::new(&g, &scene, BuilderKind::Cpu).unwrap();
    let rays = camera_rays(&scene, 64, 64);
    let all = check(&g, &s, &scene, &rays, 0, u32::MAX);
    let even = check(&g, &s, &scene, &rays, 0, 1);
    let odd = check(&g, &s, &scene, &rays, 0, 2);
    assert_eq!(check(&g, &s, &scene, &rays, 0, 4), 0, "no instance has mask bit 2");
    assert!(even < all && odd < all && even > 0 && odd > 0, "all {all}, even {even}, odd {odd}");
    let (hits, _) = s.trace(&g, &rays, 0, 1).unwrap();
    assert!(hits.iter().filter(|h| h.prim < KD_SKIPPED).all(|h| h.instance % 2 == 0), "a mask-2 instance was hit");
}

#[test]
fn the_top_level_holds_every_instance_once_for_counts_around_the_sort_blocks() {
    let Some(g) = gpu() else { return };
    for n in [1usize, 2, 3, 7, 511, 512, 513, 1024, 1500, 4100] {
        let scene = scatter(n, 3);
        let s = GpuInstancedScene::new(&g, &scene, BuilderKind::Cpu).unwrap();
        let (h, nodes, prep) = s.top.read(&g.ctx).unwrap();
        assert_eq!((h.instance_count, h.bad_instances), (n as u32, 0));
        // walk from the root: each instance reached once, each child's box within its parent's,
        // and an instance's box within the box its parent keeps for it
        let mut seen = vec![0u32; n];
        let mut stack = vec![(h.root, [f32::NEG_INFINITY; 4], [f32::INFINITY; 4])];
        let inside = |amin: [f32; 4], amax: [f32; 4], bmin: [f32; 4], bmax: [f32; 4]| {
            (0..3).all(|k| amin[k] >= bmin[k] && amax[k] <= bmax[k])
        };
        while let Some((r, bmin, bmax)) = stack.pop() {
            if r & TLAS_LEAF != 0 {
                let i = (r & !TLAS_LEAF) as usize;
                seen[i] += 1;
                assert!(inside(prep[i].bmin, prep[i].bmax, bmin, bmax), "n {n}: instance {i} outside its box");
                continue;
            }
            let nd = nodes[r as usize];
            for (cmin, cmax) in [(nd.lmin, nd.lmax), (nd.rmin, nd.rmax)] {
                assert!(inside(cmin, cmax, bmin, bmax), "n {n}: node {r}'s child outside it");
                stack.push((cmin[3].to_bits(), cmin, cmax));
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "n {n}: instances reached {:?} times", &seen[..seen.len().min(20)]);
        if n <= 1024 {
            check(&g, &s, &scene, &camera_rays(&scene, 32, 32), 0, u32::MAX);
        }
    }
}

#[test]
fn bad_instances_are_errors_on_the_host_and_never_hit_on_the_gpu() {
    let Some(g) = gpu() else { return };
    let mut scene = scatter(20, 2);
    let good = scene.clone();
    scene.instances[3].transform.translation.x = f32::NAN;
    assert!(scene.validate().unwrap_err().to_string().contains("instance 3 has a non-finite transform"));
    scene.instances[3] = good.instances[3];
    scene.instances[5].transform.matrix3 = glam::Mat3A::ZERO;
    assert!(scene.validate().unwrap_err().to_string().contains("instance 5 has a singular transform"));
    scene.instances[5] = good.instances[5];
    scene.instances[7].mesh = 9;
    assert!(scene.validate().unwrap_err().to_string().contains("instance 7 uses mesh 9"));
    assert!(InstancedScene { instances: vec![], ..good.clone() }.validate().is_err());
    // an engine writes instances on the GPU unchecked: the build counts the bad ones, skips them
    let mut s = GpuInstancedScene::new(&g, &good, BuilderKind::Cpu).unwrap();
    let mut raw: Vec<KdInstance> = good.instances.iter().enumerate().map(|(i, x)| x.gpu(i as u32)).collect();
    raw[3].rows[0][3] = f32::NAN;
    raw[5].rows = [[0.0; 4]; 3];
    raw[7].mesh = 9;
    raw[8].rows[1][1] = f32::INFINITY;
    s.top.upload(&g.ctx, &raw).unwrap();
    let st = s.rebuild(&g).unwrap();
    assert_eq!(st.bad_instances, 4);
    let rays = camera_rays(&good, 64, 64);
    let (hits, _) = s.trace(&g, &rays, 0, u32::MAX).unwrap();
    assert!(hits.iter().all(|h| h.prim != KD_FAULT));
    assert!(hits.iter().filter(|h| h.prim < KD_SKIPPED).all(|h| ![3, 5, 7, 8].contains(&h.instance)));
    let mut kept = good.clone();
    for i in [3, 5, 7, 8] {
        kept.instances[i].mask = 0;
    }
    let truth = closest_hits_instanced(&kept, &rays, 0, u32::MAX);
    let v = compare_instanced(&hits, &truth, false);
    assert_eq!(v.report.mismatches, 0, "{:?}", v.report.examples);
}

/// A strip of `n` unit squares (two triangles each) along x, as one mesh.
fn strip(n: u32) -> Mesh {
    let mut m = Mesh { name: format!("strip of {n}"), ..Default::default() };
    for i in 0..=n {
        m.positions.push([i as f32, 0.0, 0.0]);
        m.positions.push([i as f32, 1.0, 0.0]);
    }
    for i in 0..n {
        let (a, b, c, d) = (2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1);
        m.indices.push([a, b, c]);
        m.indices.push([a, c, d]);
    }
    m
}

#[test]
fn no_ray_slips_through_an_instanced_meshs_shared_edges() {
    let Some(g) = gpu() else { return };
    // within an instance: one strip of 64 squares under transforms that round every vertex; rays
    // aimed at points on its shared edges (the diagonals and the squares' common sides) all hit
    let strip_mesh = strip(64);
    let xf = [
        Affine3A::from_scale_rotation_translation(
            Vec3::new(0.37, 1.3, 0.9),
            Quat::from_rotation_z(0.3),
            Vec3::new(0.1, 0.2, 0.3),
        ),
        Affine3A::from_scale_rotation_translation(
            Vec3::splat(1e3),
            Quat::from_euler(glam::EulerRot::XYZ, 0.4, 1.1, -0.7),
            Vec3::new(3e4, -1e4, 7e3),
        ),
        Affine3A::from_scale_rotation_translation(Vec3::new(-1.0, 1.0, 1.0), Quat::from_rotation_y(2.0), Vec3::ZERO),
    ];
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for (k, x) in xf.iter().enumerate() {
        let scene = InstancedScene {
            name: format!("strip under transform {k}"),
            meshes: vec![strip_mesh.clone()],
            instances: vec![Instance::new(0, *x)],
            colors: vec![],
        };
        let s = GpuInstancedScene::new(&g, &scene, BuilderKind::Gpu).unwrap();
        let n = x.transform_vector3(Vec3::Z).normalize();
        let rays: Vec<GpuRay> = (0..4000)
            .map(|i| {
                let sq = rng.gen_range(0..64) as f32;
                let f: f32 = rng.gen_range(0.01..0.99);
                // on a diagonal, or on a side between two squares
                let p = if i % 2 == 0 { Vec3::new(sq + f, f, 0.0) } else { Vec3::new(sq.max(1.0), f, 0.0) };
                let wp = x.transform_point3(p);
                let dir = (n + 0.4 * Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 0.0)).normalize();
                let o = wp + dir * 2.5 * x.matrix3.x_axis.length();
                GpuRay { org_tmin: o.extend(0.0).into(), dir_tmax: (-dir).extend(f32::MAX).into() }
            })
            .collect();
        let (hits, _) = s.trace(&g, &rays, 0, u32::MAX).unwrap();
        let lost = hits.iter().filter(|h| h.prim >= KD_SKIPPED).count();
        assert_eq!(lost, 0, "{}: {lost} of {} rays through shared edges slipped through", scene.name, rays.len());
    }
    // across instances: 64 single squares edge to edge. Each instance's copy of a shared edge is
    // rounded on its own, so a ray exactly on it may slip between; the count is what happens (not
    // asserted: no per-instance transform can make it exact). A scale of 1/3 rounds the edges.
    let square = strip(1);
    let sc = Vec3::splat(1.0 / 3.0);
    let scene = InstancedScene {
        name: "64 squares edge to edge".into(),
        meshes: vec![square],
        instances: (0..64)
            .map(|i| {
                Instance::new(
                    0,
                    Affine3A::from_scale_rotation_translation(sc, Quat::IDENTITY, Vec3::new(i as f32 / 3.0, 0.0, 0.0)),
                )
            })
            .collect(),
        colors: vec![],
    };
    let s = GpuInstancedScene::new(&g, &scene, BuilderKind::Cpu).unwrap();
    let rays: Vec<GpuRay> = (1..64)
        .flat_map(|i| {
            (0..50).map(move |j| {
                let p = Vec3::new(i as f32 / 3.0, (j as f32 + 0.5) / 150.0, 0.0);
                let o = p + Vec3::new(0.013 * (j as f32 - 25.0), 0.0, 1.0);
                GpuRay { org_tmin: o.extend(0.0).into(), dir_tmax: (p - o).normalize().extend(f32::MAX).into() }
            })
        })
        .collect();
    let (hits, _) = s.trace(&g, &rays, 0, u32::MAX).unwrap();
    let lost = hits.iter().filter(|h| h.prim >= KD_SKIPPED).count();
    eprintln!("across instance seams: {lost} of {} rays aimed at a seam slipped between two instances", rays.len());
    assert!(hits.iter().all(|h| h.prim != KD_FAULT));
}

#[test]
fn generated_meshes_are_closed_and_valid() {
    for m in [shapes::sphere(6, 10), shapes::boxes(2), shapes::torus(10, 6, 0.35)] {
        m.validate().unwrap();
        // closed: every edge used by exactly two triangles, once each way
        let mut e = std::collections::HashMap::new();
        for t in &m.indices {
            for k in 0..3 {
                *e.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert!(e.iter().all(|(&(a, b), &c)| c == 1 && e.get(&(b, a)) == Some(&1)), "{} is not closed", m.name);
    }
}

#[test]
fn a_frame_in_one_submission_renders_what_set_instances_and_render_do() {
    let Some(g) = gpu() else { return };
    let scene = scatter(120, 4);
    let cam = Camera::frame(&scene.bounds(), 45.0, 1.0);
    let light = scene.bounds().max + Vec3::splat(5.0);
    let mut moved = scene.clone();
    for (i, inst) in moved.instances.iter_mut().enumerate() {
        inst.transform = Affine3A::from_rotation_y(0.1 * i as f32) * inst.transform;
    }
    // the old way: upload, rebuild and render, each its own submission
    let mut a = GpuInstancedScene::new(&g, &scene, BuilderKind::Cpu).unwrap();
    a.set_instances(&g, &moved).unwrap();
    let want = a.render(&g, &cam, light, 48, 40).unwrap();
    // the frame: from the unmoved instances, moved inside the frame's own submission, twice (the
    // second reuses every buffer)
    let mut b = GpuInstancedScene::new(&g, &scene, BuilderKind::Cpu).unwrap();
    for _ in 0..2 {
        b.top_build_ms = -1.0;
        let got = b.frame(&g, &moved, &cam, light, (48, 40), true).unwrap();
        assert!(got.rgba == want.rgba, "the frame's pixels differ from the separate passes'");
        assert_eq!((got.primary_hits, got.shadow_rays), (want.primary_hits, want.shadow_rays));
        assert!(want.primary_hits > 100, "{} primary hits", want.primary_hits);
        assert!(b.top_build_ms > 0.0);
    }
    // the moved instances are the ones traced: the unmoved scene's image differs
    let still = b.frame(&g, &scene, &cam, light, (48, 40), true).unwrap();
    assert!(still.rgba != want.rgba);
    // a frame keeps the instance count: another count is an error, not a partial top level
    let fewer = InstancedScene { instances: scene.instances[..100].to_vec(), ..scene.clone() };
    let e = match b.frame(&g, &fewer, &cam, light, (48, 40), false) {
        Ok(_) => panic!("a frame of 100 of 120 instances was taken"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("120 instances"), "{e}");
    // bad instances are errors naming them, as `new`'s
    let mut bad = scene.clone();
    bad.instances[7].transform.translation.y = f32::NAN;
    let e = b.frame(&g, &bad, &cam, light, (48, 40), false).err().expect("a NaN transform").to_string();
    assert!(e.contains("instance 7 has a non-finite transform"), "{e}");
    bad.instances[7] = scene.instances[7];
    bad.meshes.push(shapes::sphere(4, 6));
    bad.instances[9].mesh = 4;
    let e = b.set_instances(&g, &bad).expect_err("a mesh the set lacks").to_string();
    assert!(e.contains("instance 9 uses mesh 4 but the GPU scene holds 4 meshes"), "{e}");
}
