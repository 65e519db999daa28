//! The GPU builder end to end: its trees pass the checker, cast rays that agree with the f64 brute
//! force, are deterministic, and are within 10% of the CPU reference builder's SAH cost.
mod common;
use common::*;
use kdtree_vk::kdtree::{check::check, sah};
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::BuilderKind;

const CI_SCENES: &[&str] = &["CornellBox-Original.obj.gz", "CornellBox-Sphere.obj.gz", "suzanne.obj.gz", "teapot.obj.gz", "stanford-bunny.obj.gz", "sponza_dabrovic.obj.gz"];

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
        let r = check(&gb.tree, &m).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        assert_eq!(r.leaves_checked, gb.tree.stats().leaves);
        let cb = g.build(&m, BuilderKind::Cpu).unwrap();
        let (sg, sc) = (sah::tree_cost(&gb.tree, &Default::default()), sah::tree_cost(&cb.tree, &Default::default()));
        rows.push(format!("{}: gpu {sg:.2} cpu {sc:.2} ratio {:.4}", m.name, sg / sc));
        assert!(sg <= sc * 1.10, "{}: GPU SAH {sg} is more than 10% above the CPU's {sc}", m.name);
        let info = gb.gpu.unwrap();
        assert!(info.phases.total_ms > 0.0 && info.peak_bytes > 0 && info.levels > 1);
    }
    eprintln!("{}", rows.join("\n"));
}

#[test]
fn gpu_trees_trace_like_brute_force() {
    let Some(g) = gpu() else { return };
    for m in meshes() {
        let gb = g.build(&m, BuilderKind::Gpu).unwrap();
        let cam = if m.name.contains("default") { scene::default_scene::camera() } else { Camera::frame(&m.bounds(), 45.0, 1.0) };
        let rep = g.verify(&m, &gb.tree, &cam, 256, 256).unwrap();
        assert!(rep.hits > 5000, "{}: {} hits", m.name, rep.hits);
        assert_eq!(rep.mismatches, 0, "{}: {:?}", m.name, rep.examples);
    }
}

#[test]
fn two_gpu_builds_are_identical() {
    let Some(g) = gpu() else { return };
    for name in ["teapot.obj.gz", "sponza_dabrovic.obj.gz"] {
        let m = scene(name);
        let a = g.build(&m, BuilderKind::Gpu).unwrap().tree;
        let b = g.build(&m, BuilderKind::Gpu).unwrap().tree;
        assert_eq!(a.nodes, b.nodes, "{name}: nodes differ");
        assert_eq!(a.refs, b.refs, "{name}: leaf reference order differs");
        assert_eq!(a.bounds, b.bounds);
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
    let t = g.build(&m, BuilderKind::Gpu).unwrap().tree;
    check(&t, &m).unwrap();
    assert!(t.refs.iter().all(|&r| r < n0), "a degenerate triangle is in a leaf");
    let rep = g.verify(&m, &t, &Camera::frame(&m.bounds(), 45.0, 1.0), 128, 128).unwrap();
    assert_eq!(rep.mismatches, 0);
}
