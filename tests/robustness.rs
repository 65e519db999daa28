//! Faults and exhaustion (issue 14): a submission that outlasts the wait limit fails with a clear
//! timeout and leaves the context unusable (every later call fails clearly, nothing is freed under
//! the pending work, drop waits for it); a scene whose buffers exceed the memory available fails
//! with the bytes needed and available and leaks nothing; 200 animated frames hold RSS and GPU
//! memory steady.
mod common;
use common::*;
use kdtree_vk::render::{GpuScene, Renderer};
use kdtree_vk::scene::Camera;
use kdtree_vk::vk::DeviceSelect;
use kdtree_vk::{BuilderKind, Error, Gpu};
use std::time::Duration;

#[test]
fn a_submission_past_the_wait_limit_times_out_and_poisons_the_context() {
    // a context of its own: this one ends unusable
    let g = match Gpu::new(DeviceSelect::Auto) {
        Ok(g) => g,
        Err(e) => {
            assert!(std::env::var("KDTREE_REQUIRE_GPU").as_deref() != Ok("1"), "no device: {e}");
            return;
        }
    };
    let m = scene("teapot.obj.gz");
    let tree = g.build(&m, BuilderKind::Cpu).unwrap().into_tree().unwrap();
    let s = GpuScene::upload(&g.ctx, &m, &tree).unwrap();
    let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
    let mut r = Renderer::new(&g.ctx, 512, 512).unwrap();
    // 262k primary and shadow rays take milliseconds on any device; the limit is 1 microsecond
    g.ctx.set_wait_limit(Duration::from_micros(1));
    let e = r
        .render(&g.ctx, &g.kernels, s.refs(), &cam, kdtree_vk::render::default_light(&m), false)
        .err()
        .expect("must time out");
    match &e {
        Error::Timeout { what, limit_ms } => {
            assert!(what.contains("render"), "{e}");
            assert!(*limit_ms < 0.01, "{e}");
        }
        other => panic!("expected a timeout, got: {other}"),
    }
    let reason = g.ctx.unusable_reason().expect("poisoned");
    assert!(reason.contains("render") && reason.contains("wait limit"), "{reason}");
    // every later call fails clearly, without touching the pending work
    g.ctx.set_wait_limit(Duration::from_secs(60));
    let e2 = g.build(&m, BuilderKind::Gpu).err().expect("a poisoned context must refuse").to_string();
    assert!(e2.contains("can no longer be used") && e2.contains("render"), "{e2}");
    let e3 = r
        .render(&g.ctx, &g.kernels, s.refs(), &cam, kdtree_vk::render::default_light(&m), false)
        .err()
        .unwrap()
        .to_string();
    assert!(e3.contains("can no longer be used"), "{e3}");
    assert!(kdtree_vk::vk::Buffer::new(&g.ctx, "after", 64, kdtree_vk::vk::BufferUsage::Storage).is_err());
    // the renderer's buffers are dropped while the render may still run: their destruction waits
    // for the device (the validation layer, when on, reports any use after free at drop)
    drop(r);
    drop(s);
    drop(g);
    println!(
        "ROBUSTNESS | faults | wait limit 1 us on a 512x512 render | timeout named, context poisoned, \
         3 later calls refused, clean drop"
    );
}

#[test]
fn a_build_beyond_the_memory_limit_fails_clearly_and_leaks_nothing() {
    let Some(g) = gpu() else { return };
    let bunny = scene("stanford-bunny.obj.gz");
    let before = g.ctx.memory_report();
    assert!(before.available_bytes > 0 && before.heap_bytes > 0, "{before:?}");
    // room for 1 MiB more than the context holds now: far less than a 69k-triangle build needs
    struct Unlimit<'a>(&'a Gpu);
    impl Drop for Unlimit<'_> {
        fn drop(&mut self) {
            self.0.ctx.set_memory_limit(None);
        }
    }
    let _restore = Unlimit(&g);
    g.ctx.set_memory_limit(Some(before.allocated_bytes + (1 << 20)));
    let e = g.build(&bunny, BuilderKind::Gpu).err().expect("must not fit").to_string();
    assert!(
        e.contains("GPU memory") && e.contains("needs") && e.contains("available") && e.contains("memory limit"),
        "{e}"
    );
    let e = g
        .render(
            &bunny,
            &g.build(&bunny, BuilderKind::Cpu).unwrap().into_tree().unwrap(),
            &Camera::frame(&bunny.bounds(), 45.0, 1.0),
            1920,
            1080,
        )
        .err()
        .expect("must not fit")
        .to_string();
    assert!(e.contains("needs") && e.contains("available"), "{e}");
    let kb = kdtree_vk::embed::KdBuilder::new(&g.ctx).unwrap();
    let e = kb.create_outputs(69451, 35947, &Default::default()).err().expect("must not fit").to_string();
    assert!(e.contains("needs") && e.contains("available"), "{e}");
    assert_eq!(g.ctx.memory_report().allocated_bytes, before.allocated_bytes, "a refused build left buffers behind");
    g.ctx.set_memory_limit(None);
    // the next build on the same context succeeds, and gives everything back
    let t = g.build(&bunny, BuilderKind::Gpu).unwrap();
    assert!(t.tree().unwrap().nodes.len() > 1);
    // (the build's tree and mesh stay on the GPU while it is alive)
    assert!(g.ctx.memory_report().allocated_bytes > before.allocated_bytes);
    drop(t);
    drop(kb);
    assert_eq!(g.ctx.memory_report().allocated_bytes, before.allocated_bytes, "a build left buffers behind");
    println!(
        "ROBUSTNESS | exhaustion | memory limit 1 MiB above use | build, render, outputs refused with \
         needs/available; next build ok; 0 bytes leaked"
    );
}

#[test]
fn two_hundred_frames_hold_memory_steady() {
    let Some(g) = gpu() else { return };
    let m = scene("suzanne.obj.gz");
    let cam = Camera::frame(&m.bounds(), 45.0, 64.0 / 48.0);
    let mut a = kdtree_vk::animate::Animator::new(&g, &m, 64, 48).unwrap();
    let mut at100 = None;
    for i in 0..200 {
        a.frame(&g, i, &cam, i % 50 == 0).unwrap();
        if i == 99 {
            at100 = Some((kdtree_vk::animate::process_rss_bytes(), g.ctx.memory_report()));
        }
    }
    let (rss100, mem100) = at100.unwrap();
    let (rss, mem) = (kdtree_vk::animate::process_rss_bytes(), g.ctx.memory_report());
    #[cfg(target_os = "linux")]
    assert!(rss100.is_some() && rss.is_some(), "RSS must be readable on Linux");
    assert_eq!(mem.allocated_bytes, mem100.allocated_bytes, "GPU buffers grew between frame 100 and 200");
    assert_eq!(mem.reserved_bytes, mem100.reserved_bytes, "gpu-allocator's blocks grew between frame 100 and 200");
    if let (Some(a), Some(b)) = (rss100, rss) {
        let growth = b as f64 / a as f64 - 1.0;
        assert!(growth.abs() <= 0.01, "RSS {a} -> {b} bytes ({:+.2}%) between frame 100 and 200", growth * 100.0);
        println!(
            "ROBUSTNESS | soak | 200 frames suzanne 64x48 | RSS {a} -> {b} ({:+.3}%), GPU {} -> {} bytes",
            growth * 100.0,
            mem100.allocated_bytes,
            mem.allocated_bytes
        );
    }
}
