//! Sharing one `Gpu` between threads (issue 14): the public types are `Send + Sync` (checked at
//! compile time), and 8 threads building, rendering and verifying at once on one device, with the
//! validation layer on (its thread-safety checks included), give the same trees and images as a
//! sequential run, with no validation message and no crash, 10 rounds in a row.
mod common;
use common::*;
use kdtree_vk::kernels::Kernels;
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::vk::{Context, DeviceSelect};
use kdtree_vk::{BuilderKind, Gpu};

fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn public_types_are_send_and_sync() {
    // a compile-time check: this test fails to build if any of them stops being Send + Sync
    assert_send_sync::<Gpu>();
    assert_send_sync::<Context>();
    assert_send_sync::<Kernels>();
    assert_send_sync::<kdtree_vk::embed::KdBuilder>();
    assert_send_sync::<kdtree_vk::embed::BuildOutputs>();
    assert_send_sync::<kdtree_vk::render::Renderer>();
    assert_send_sync::<kdtree_vk::render::GpuScene>();
    assert_send_sync::<kdtree_vk::vk::Buffer>();
    assert_send_sync::<kdtree_vk::vk::Kernel>();
    assert_send_sync::<kdtree_vk::vk::Timestamps>();
    assert_send_sync::<kdtree_vk::animate::Animator>();
}

/// A device of its own with the validation layer on (CI has it installed, and sets
/// KDTREE_VALIDATION=1: then a missing layer fails the test). Elsewhere (the GPU machine has no
/// layer) it runs without; without a device it skips unless KDTREE_REQUIRE_GPU=1.
fn validated_gpu() -> Option<Gpu> {
    let want = std::env::var("KDTREE_VALIDATION").as_deref() == Ok("1");
    let ctx = match Context::with_validation(DeviceSelect::Auto, true) {
        Ok(c) => c,
        Err(e) if !want && e.to_string().contains("not installed") => {
            eprintln!("no validation layer here ({e}): running without it");
            Context::with_validation(DeviceSelect::Auto, false).ok()?
        }
        Err(e) => {
            if std::env::var("KDTREE_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("KDTREE_REQUIRE_GPU=1 but no validated Vulkan device: {e}");
            }
            eprintln!("skipping: {e}");
            return None;
        }
    };
    let kernels = Kernels::new(&ctx).unwrap();
    Some(Gpu { ctx, kernels })
}

struct Job {
    mesh: Mesh,
    cam: Camera,
}

struct Outcome {
    nodes: Vec<u8>,
    refs: Vec<u32>,
    rgba: Vec<u8>,
    mismatches: u64,
    rays: u64,
}

fn run(g: &Gpu, j: &Job) -> Outcome {
    let built = g.build(&j.mesh, BuilderKind::Gpu).unwrap();
    let img = g.render(&j.mesh, &built, &j.cam, 48, 32).unwrap();
    let v = g.verify(&j.mesh, &built, &j.cam, 24, 16).unwrap();
    Outcome {
        nodes: built.tree().unwrap().gpu_bytes(),
        refs: built.tree().unwrap().refs.clone(),
        rgba: img.rgba,
        mismatches: v.mismatches,
        rays: v.rays,
    }
}

#[test]
fn eight_threads_share_one_gpu() {
    let Some(g) = validated_gpu() else { return };
    let validated = g.ctx.validation_enabled();
    let framed = |m: Mesh| {
        let cam = Camera::frame(&m.bounds(), 45.0, 1.5);
        Job { mesh: m, cam }
    };
    let jobs = vec![
        Job { mesh: scene::default_scene::mesh(), cam: scene::default_scene::camera() },
        framed(scene("suzanne.obj.gz")),
        framed(scene("CornellBox-Original.obj.gz")),
        framed(scene("CornellBox-Sphere.obj.gz")),
        framed(shapes::sphere(glam::DVec3::ZERO, 1.0, 24, 12)),
        framed(shapes::cube(glam::DVec3::ZERO, 1.0, 6)),
        framed(shapes::staircase(40)),
        framed(shapes::nested_boxes(5)),
    ];
    // the sequential answers
    let want: Vec<Outcome> = jobs.iter().map(|j| run(&g, j)).collect();
    g.ctx.check_validation().unwrap();
    for (j, w) in jobs.iter().zip(&want) {
        assert_eq!(w.mismatches, 0, "{}: the sequential run mismatches the brute force", j.mesh.name);
        assert!(w.rays > 0 && !w.nodes.is_empty());
    }
    for round in 0..10 {
        std::thread::scope(|s| {
            let handles: Vec<_> = jobs.iter().map(|j| s.spawn(|| run(&g, j))).collect();
            for ((h, j), w) in handles.into_iter().zip(&jobs).zip(&want) {
                let got = h.join().unwrap_or_else(|_| panic!("round {round}: the thread for {} panicked", j.mesh.name));
                assert!(
                    got.nodes == w.nodes && got.refs == w.refs,
                    "round {round}: {}: another tree than the sequential run",
                    j.mesh.name
                );
                assert!(got.rgba == w.rgba, "round {round}: {}: another image than the sequential run", j.mesh.name);
                assert_eq!(got.mismatches, 0, "round {round}: {}", j.mesh.name);
            }
        });
        let msgs = g.ctx.take_validation_messages();
        assert!(msgs.is_empty(), "round {round}: {} validation message(s), first: {}", msgs.len(), msgs[0]);
    }
    println!(
        "ROBUSTNESS | threads | 8 threads x (build + render + verify), one Gpu, validation {} | 10 rounds | \
         same trees and images, 0 messages",
        if validated { "on" } else { "off (no layer)" }
    );
}
