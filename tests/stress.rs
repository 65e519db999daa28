//! The robustness suite (Embree `verify` style): named geometric stress cases traced through trees from
//! both builders and compared ray by ray with the f64 brute force, plus bad-input fuzzing and size
//! limits. Each case prints a `ROBUSTNESS |` line; ROBUSTNESS.md tabulates them per device.
mod common;
use common::shapes::*;
use common::*;
use glam::{DVec3, Vec3};
use kdtree_vk::gpu_types::{GpuRay, KD_SKIPPED};
use kdtree_vk::kdtree::check::check;
use kdtree_vk::render::{self, reference, GpuScene};
use kdtree_vk::scene::{parse_obj, Camera, Mesh};
use kdtree_vk::{BuilderKind, Gpu};
use rand::{Rng, SeedableRng};

/// Traces `rays` through CPU- and GPU-built trees; asserts zero mismatches (and, with `must_hit`,
/// that no ray escapes). Returns the number of reference hits.
fn case(g: &Gpu, category: &str, mesh: &Mesh, rays: &[GpuRay], must_hit: bool) -> u64 {
    mesh.validate().unwrap();
    let refh = reference::closest_hits(mesh, rays, 64);
    let ref_hits = refh.iter().filter(|h| h.is_some()).count() as u64;
    let mut line = format!(
        "ROBUSTNESS | {category} | {} | {} tris | {} rays | {} ref hits",
        mesh.name,
        mesh.triangle_count(),
        rays.len(),
        ref_hits
    );
    for b in [BuilderKind::Cpu, BuilderKind::Gpu] {
        let t = g.build(mesh, b).unwrap().into_tree().unwrap();
        check(&t, mesh).unwrap_or_else(|e| panic!("{category} / {} / {b:?}: checker: {e}", mesh.name));
        let s = GpuScene::upload(&g.ctx, mesh, &t).unwrap();
        let (hits, _) = render::trace_rays(&g.ctx, &g.kernels, s.refs(), rays, false).unwrap();
        let rep = render::compare(&hits, &refh);
        let escapes = hits.iter().filter(|h| h.prim >= KD_SKIPPED).count();
        for h in &hits {
            if h.prim < KD_SKIPPED {
                assert!(!mesh.is_degenerate(h.prim as usize), "{}: a zero-area triangle was hit", mesh.name);
            }
        }
        line += &format!(" | {}: {} mismatches, {} escapes", b.name(), rep.mismatches, escapes);
        assert_eq!(rep.mismatches, 0, "{category} / {} / {b:?}: {:?}", mesh.name, rep.examples);
        if must_hit {
            assert_eq!(escapes, 0, "{category} / {} / {b:?}: rays escaped a closed surface", mesh.name);
        }
    }
    if must_hit {
        assert_eq!(ref_hits, rays.len() as u64, "reference: rays escaped {}", mesh.name);
    }
    println!("{line}");
    ref_hits
}

#[test]
fn watertight_closed_surfaces_from_inside() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for (scale, centre) in [(1e-4, 0.0), (1.0, 0.0), (1e4, 0.0), (1.0, 1e3), (1e2, 1e5), (1e4, 1e5)] {
        let c = DVec3::new(centre, -0.5 * centre, 0.25 * centre);
        for mesh in [sphere(c, scale, 48, 24), cube(c, scale, 6)] {
            let rays: Vec<GpuRay> = (0..4000)
                .map(|_| {
                    let o = c + unit(&mut rng).as_dvec3() * scale * rng.gen_range(0.0..0.5);
                    ray(o.as_vec3(), unit(&mut rng))
                })
                .collect();
            case(&g, "watertight", &mesh, &rays, true);
        }
    }
}

#[test]
fn shared_vertices_and_edges() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    // a fan: straight down onto the shared centre vertex, and at interior edges from random points
    let m = fan(12);
    let mut rays = vec![
        ray(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)),
        ray(Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0)),
    ];
    for i in 0..12 {
        let a = std::f32::consts::TAU * i as f32 / 12.0;
        for f in [0.1f32, 0.5, 0.9] {
            let target = Vec3::new(a.cos() * f, a.sin() * f, 0.0);
            for _ in 0..20 {
                let o = Vec3::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0), rng.gen_range(0.5..3.0));
                rays.push(ray(o, (target - o).normalize()));
            }
        }
    }
    case(&g, "shared vertices/edges", &m, &rays, true);
    // a quad grid: every interior vertex and edge midpoint, straight down and obliquely
    let m = quad_grid(8, 0.0);
    let mut rays = Vec::new();
    for j in 2..15 {
        for i in 2..15 {
            let p = Vec3::new(i as f32 * 0.5, j as f32 * 0.5, 0.0);
            rays.push(ray(p + Vec3::Z, Vec3::new(0.0, -0.0, -1.0)));
            let o = p + Vec3::new(0.3, -0.2, 1.0);
            rays.push(ray(o, (p - o).normalize()));
        }
    }
    case(&g, "shared vertices/edges", &m, &rays, true);
}

#[test]
fn split_plane_cases() {
    let Some(g) = gpu() else { return };
    // integer-grid voxel terrain, axis-aligned ray grids through integer and half-integer lines
    let m = voxel_terrain(10);
    let mut rays = Vec::new();
    for j in 0..=20 {
        for i in 0..=20 {
            let (x, y) = (i as f32 * 0.5, j as f32 * 0.5);
            rays.push(ray(Vec3::new(x, y, 9.0), Vec3::new(0.0, 0.0, -1.0)));
            rays.push(ray(Vec3::new(x, y, 9.0), Vec3::new(-0.0, 0.0, -1.0)));
            // along +x and -y at integer heights: in split planes z = k, parallel to faces
            rays.push(ray(Vec3::new(-1.0, y, (i % 6) as f32 * 0.5), Vec3::new(1.0, 0.0, -0.0)));
            rays.push(ray(Vec3::new(x, 11.0, (j % 6) as f32 * 0.5), Vec3::new(0.0, -1.0, 0.0)));
            // diagonal in a plane x = const
            rays.push(ray(Vec3::new(x, -1.0, 6.0), Vec3::new(0.0, 1.0, -1.0).normalize()));
        }
    }
    case(&g, "split planes", &m, &rays, false);
    let m = staircase(12);
    let rays: Vec<GpuRay> = (0..=48)
        .flat_map(|i| {
            let x = i as f32 * 0.25;
            [
                ray(Vec3::new(x, 2.0, 20.0), Vec3::new(0.0, 0.0, -1.0)),
                ray(Vec3::new(-1.0, 2.0, x), Vec3::new(1.0, 0.0, 0.0)),
                ray(Vec3::new(-1.0, 2.0, -1.0 + x), Vec3::new(1.0, 0.0, 1.0).normalize()),
            ]
        })
        .collect();
    case(&g, "split planes", &m, &rays, false);
    // boxes inside boxes, from the centre: always the innermost
    let m = nested_boxes(6);
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    let mut rays: Vec<GpuRay> = (0..2000).map(|_| ray(Vec3::ZERO, unit(&mut rng))).collect();
    for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::ONE.normalize()] {
        rays.push(ray(Vec3::ZERO, d));
    }
    case(&g, "split planes", &m, &rays, true);
    // flat triangles lying exactly on a plane other geometry straddles; rays in and across the plane
    let mut m = quad_grid(6, 1.0);
    m.name = "flat grid on z=1 between boxes".into();
    add_box(&mut m, Vec3::new(0.5, 0.5, 0.0), Vec3::new(2.5, 2.5, 2.0));
    add_box(&mut m, Vec3::new(3.0, 3.0, 1.0), Vec3::new(5.0, 5.0, 3.0));
    let mut rays = Vec::new();
    for i in 0..=24 {
        let t = i as f32 * 0.25;
        rays.push(ray(Vec3::new(t, -1.0, 1.0), Vec3::new(0.0, 1.0, 0.0)));
        rays.push(ray(Vec3::new(-1.0, t, 1.0), Vec3::new(1.0, 0.0, 0.0)));
        rays.push(ray(Vec3::new(t, t + 0.1, 4.0), Vec3::new(0.0, 0.0, -1.0)));
        rays.push(ray(Vec3::new(t, 0.3, -1.0), Vec3::new(0.0, 0.5, 1.0).normalize()));
    }
    case(&g, "split planes", &m, &rays, false);
}

#[test]
fn hard_triangles() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(14);
    // zero-area triangles among real ones: never hit
    let mut m = quad_grid(4, 0.0);
    m.name = "grid with zero-area triangles".into();
    let b = m.positions.len() as u32;
    m.positions.extend([[0.5, 0.5, 0.5], [2.5, 2.5, 0.5], [3.5, 3.5, 0.5], [1.0, 3.0, 0.25]]);
    m.indices.extend([[b, b + 1, b + 2], [b + 3, b + 3, b + 3], [b, b, b + 1], [0, 1, 1]]);
    let rays: Vec<GpuRay> = (0..500)
        .map(|_| ray(Vec3::new(rng.gen_range(0.0..4.0), rng.gen_range(0.0..4.0), 2.0), Vec3::new(0.0, 0.0, -1.0)))
        .collect();
    case(&g, "hard triangles", &m, &rays, true);
    // needles: 1e-6 wide, 1 long; rays well inside and well outside
    let mut m = Mesh { name: "needles 1e-6 x 1".into(), ..Default::default() };
    for k in 0..8 {
        let z = k as f32;
        let b = m.positions.len() as u32;
        m.positions.extend([[0.0, 0.0, z], [1.0, 0.0, z], [0.5, 1e-6, z]]);
        m.indices.push([b, b + 1, b + 2]);
    }
    let mut rays = Vec::new();
    for i in 0..200 {
        let x = 0.3 + 0.4 * i as f32 / 200.0;
        let h = 1e-6 * (1.0 - 2.0 * (x - 0.5).abs());
        rays.push(ray(Vec3::new(x, 0.4 * h, 10.0), Vec3::new(0.0, 0.0, -1.0)));
        rays.push(ray(Vec3::new(x, 3e-6, 10.0), Vec3::new(0.0, 0.0, -1.0)));
        rays.push(ray(Vec3::new(x, -1e-6, 10.0), Vec3::new(0.0, 0.0, -1.0)));
    }
    assert!(case(&g, "hard triangles", &m, &rays, false) >= 200);
    // small triangles far from the origin, aimed at from the origin
    let mut m = Mesh { name: "0.05-wide triangles at 1e4".into(), ..Default::default() };
    let mut rays = Vec::new();
    for _ in 0..300 {
        let c = Vec3::new(1e4, 1e4, 1e4)
            + Vec3::new(rng.gen_range(-50.0..50.0), rng.gen_range(-50.0..50.0), rng.gen_range(-50.0..50.0));
        let b = m.positions.len() as u32;
        m.positions.extend([
            (c + Vec3::new(0.05, 0.0, 0.0)).to_array(),
            (c + Vec3::new(0.0, 0.05, 0.0)).to_array(),
            (c + Vec3::new(0.0, 0.0, 0.05)).to_array(),
        ]);
        m.indices.push([b, b + 1, b + 2]);
        let centroid = c + Vec3::splat(0.05 / 3.0);
        rays.push(ray(Vec3::ZERO, centroid.normalize()));
    }
    case(&g, "hard triangles", &m, &rays, false);
    // 1000 coincident copies of the same two triangles
    let mut m = quad_grid(1, 0.0);
    m.name = "1000 coincident copies".into();
    let tris = m.indices.clone();
    for _ in 0..999 {
        m.indices.extend_from_slice(&tris);
    }
    let rays: Vec<GpuRay> = (0..300)
        .map(|_| ray(Vec3::new(rng.gen_range(0.01..0.99), rng.gen_range(0.01..0.99), 1.0), Vec3::new(0.0, 0.0, -1.0)))
        .collect();
    case(&g, "hard triangles", &m, &rays, true);
    // one scene spanning 1e-3 to 1e6
    let mut m = Mesh { name: "sizes 1e-3 .. 1e6".into(), ..Default::default() };
    let mut rays = Vec::new();
    for k in 0..10 {
        let s = 10f32.powi(k - 3);
        let c = Vec3::new(s * 3.0, 0.0, 0.0);
        let b = m.positions.len() as u32;
        m.positions.extend([
            (c + Vec3::new(-s, -s, 0.0)).to_array(),
            (c + Vec3::new(s, -s, 0.0)).to_array(),
            (c + Vec3::new(0.0, s, 0.0)).to_array(),
        ]);
        m.indices.push([b, b + 1, b + 2]);
        for _ in 0..30 {
            let p = c + Vec3::new(rng.gen_range(-0.4..0.4) * s, rng.gen_range(-0.4..0.4) * s, 0.0);
            rays.push(ray(p + Vec3::new(0.0, 0.0, s), Vec3::new(0.0, 0.0, -1.0)));
        }
    }
    case(&g, "hard triangles", &m, &rays, false);
}

#[test]
fn random_cameras_on_a_real_scene() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(15);
    let m = scene("teapot.obj.gz");
    let b = m.bounds();
    let mut rays = Vec::new();
    for _ in 0..12 {
        let eye = b.center() + unit(&mut rng) * b.extent().length() * rng.gen_range(0.3..2.0);
        let target = b.min + b.extent() * Vec3::new(rng.gen(), rng.gen(), rng.gen());
        let cam = Camera { eye, target, up: unit(&mut rng), fov_deg: rng.gen_range(10.0..120.0) };
        if cam.validate().is_err() {
            continue;
        }
        rays.extend(render::camera_rays(&cam, 48, 48).0);
    }
    case(&g, "random", &m, &rays, false);
}

mod properties {
    use super::*;
    use proptest::prelude::{any, prop, proptest, ProptestConfig, Strategy};

    fn soup() -> impl Strategy<Value = (Vec<[[f32; 3]; 3]>, f32, [f32; 3])> {
        let tri = prop::array::uniform3(prop::array::uniform3(-1.0f32..1.0));
        (
            prop::collection::vec(tri, 1..80),
            prop::sample::select(vec![1e-2f32, 1.0, 1e3]),
            prop::array::uniform3(-1e3f32..1e3),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
        /// Random triangle soups (with random scale and offset) and random rays: both trees trace
        /// exactly like the brute force.
        #[test]
        fn random_soups_and_rays((tris, scale, off) in soup(), seed in any::<u64>()) {
            let Some(g) = gpu() else { return Ok(()) };
            let mut m = Mesh { name: "random soup".into(), ..Default::default() };
            let off = Vec3::from(off);
            for t in &tris {
                let b = m.positions.len() as u32;
                for v in t {
                    m.positions.push((Vec3::from(*v) * scale + off).into());
                }
                m.indices.push([b, b + 1, b + 2]);
            }
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            let rays: Vec<GpuRay> = (0..256)
                .map(|_| {
                    let r = -2.0..2.0;
                    let jitter = Vec3::new(rng.gen_range(r.clone()), rng.gen_range(r.clone()), rng.gen_range(r));
                    let o = off + jitter * scale;
                    ray(o, unit(&mut rng))
                })
                .collect();
            case(&g, "random", &m, &rays, false);
        }
    }
}

#[test]
fn obj_fuzz_never_panics() {
    let valid = b"# cube\n\
      v 0 0 0\n\
      v 1 0 0\n\
      v 1 1 0\n\
      v 0 1 0\n\
      v 0 0 1\n\
      v 1 0 1\n\
      v 1 1 1\n\
      v 0 1 1\n\
      f 1 2 3 4\n\
      f 5 6 7 8\n\
      f 1 2 6 5\n\
      f -1 -2 -3\n\
      vn 0 0 1\n\
      f 1//1 3//1 7//1\n\
      g x\n\
      o y\n\
      usemtl m\n\
      f 2/1/1 3/1/1 4/1/1\n\
      ";
    let mut rng = rand::rngs::StdRng::seed_from_u64(16);
    let mut errors = 0;
    let mut oks = 0;
    for i in 0..6000 {
        let bytes: Vec<u8> = if i < 2000 {
            (0..rng.gen_range(0..200)).map(|_| rng.gen()).collect()
        } else if i < 4000 {
            // random text made of OBJ-ish tokens
            let toks = [
                "v", "f", "vn", "vt", " ", "\n", "\t", "-", "1", "2", "0", "9", "/", ".", "e", "nan", "inf", "#", "o",
                "g", "usemtl", "mtllib", "x",
            ];
            (0..rng.gen_range(0..60))
                .flat_map(|_| toks[rng.gen_range(0..toks.len())].bytes().chain(std::iter::once(b' ')))
                .collect()
        } else {
            let mut v = valid.to_vec();
            for _ in 0..rng.gen_range(1..6) {
                let p = rng.gen_range(0..v.len());
                match rng.gen_range(0..3) {
                    0 => v[p] = rng.gen(),
                    1 => {
                        v.remove(p);
                    }
                    _ => v.insert(p, b"0123456789-/ \nvf"[rng.gen_range(0..16)]),
                }
            }
            v
        };
        let r = std::panic::catch_unwind(|| parse_obj("fuzz.obj", &bytes).and_then(|m| m.validate().map(|_| m)));
        match r {
            Err(_) => panic!("the loader panicked on input {:?}", String::from_utf8_lossy(&bytes)),
            Ok(Ok(m)) => {
                oks += 1;
                // whatever loads is safe to build over
                assert!(m.indices.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
            }
            Ok(Err(e)) => {
                errors += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    }
    println!("ROBUSTNESS | bad input | OBJ fuzz | 6000 inputs | {oks} loaded, {errors} clear errors, 0 panics");
    assert!(oks > 50 && errors > 1000, "{oks} {errors}");
}

#[test]
fn too_large_for_the_device_is_a_clear_error() {
    let Some(g) = gpu() else { return };
    let small = Gpu {
        ctx: g.ctx.with_storage_range_limit(256 * 1024),
        kernels: kdtree_vk::kernels::Kernels::new(&g.ctx).unwrap(),
    };
    let m = scene("stanford-bunny.obj.gz");
    let e = small.build(&m, BuilderKind::Gpu).err().expect("must not fit").to_string();
    assert!(e.contains("maxStorageBufferRange"), "{e}");
    let t = small.build(&scene("suzanne.obj.gz"), BuilderKind::Cpu).unwrap().into_tree().unwrap();
    let e = small
        .render(&scene("suzanne.obj.gz"), &t, &Camera::frame(&m.bounds(), 45.0, 1.0), 1920, 1080)
        .err()
        .expect("must not fit")
        .to_string();
    assert!(e.contains("maxStorageBufferRange"), "{e}");
    println!("ROBUSTNESS | bad input | too large for maxStorageBufferRange | 2 cases | clear errors");
}
