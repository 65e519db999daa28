//! `bench` of a two-level scene (instances over per-mesh trees): the top level rebuilt every frame
//! and the mesh trees built once, against the driver's TLAS over the same instances and a BLAS per
//! mesh (PREFER_FAST_BUILD and PREFER_FAST_TRACE), on the same ray buffers: primary camera rays and
//! one shadow ray per primary hit of ours (any hit). A sample of each buffer is checked against the
//! f64 brute force over every instance (`closest_hits_instanced`), for ours and the driver's alike.
use super::workload::sample_tiles;
use super::{probe_clock, set_build_times, set_times, warm_clock, warm_up, BenchOptions, BenchRow};
use crate::gpu_types::{GpuRay, InstanceHit, TracePush, KD_SKIPPED, SENTINEL, TRACE_FLAG_ANY_HIT};
use crate::render::instanced::{compare_instanced, GpuInstancedScene};
use crate::render::reference::{closest_hits_instanced, RefInstHit};
use crate::render::{self, VerifyReport};
use crate::scene::{Camera, InstancedScene};
use crate::vk::{Buffer, BufferUsage};
use crate::{BuilderKind, Error, Gpu, Result};

/// The rays both structures trace and the f64 truth of their sample.
struct Rays {
    n: u32,
    primary: Buffer,
    shadow: Buffer,
    active: [u64; 2],
    sample: Vec<u32>,
    truth: [Vec<Option<RefInstHit>>; 2],
}

impl Rays {
    /// The sample of `hits` against the truth of kind `k` (0 primary, 1 shadow).
    fn check(&self, k: usize, hits: &[InstanceHit]) -> VerifyReport {
        let got: Vec<InstanceHit> = self.sample.iter().map(|&i| hits[i as usize]).collect();
        compare_instanced(&got, &self.truth[k], k == 1).report
    }
}

/// Benchmarks a two-level scene: a row for the kd-trees under our top level (config `balanced`,
/// the meshes' preset) and, where the device has ray tracing and `o.anchors`, a row per driver
/// preference. `build_ms_*` are the top level's per-frame rebuild; `mesh_build_ms` the meshes'
/// structures, built once.
#[allow(clippy::too_many_arguments)]
pub fn bench_instanced(
    g: &Gpu,
    name: &str,
    sc: &InstancedScene,
    cam: &Camera,
    light: glam::Vec3,
    o: &BenchOptions,
    mut clock: Option<&mut super::clock::Clock>,
    mut progress: impl FnMut(&str),
) -> Result<Vec<BenchRow>> {
    sc.validate()?;
    if o.configs.iter().any(|c| c != "balanced") {
        return Err(Error::Invalid(format!(
            "{name}: a two-level scene is benchmarked with the meshes' default preset (balanced) only, got {:?}",
            o.configs
        )));
    }
    let ctx = &g.ctx;
    let base = BenchRow {
        scene: name.into(),
        device: g.device_name().into(),
        triangles: sc.meshes.iter().map(|m| m.triangle_count()).sum(),
        instances: sc.instances.len() as u32,
        instanced_triangles: sc.instanced_triangles(),
        width: o.width,
        height: o.height,
        sah_cost: f64::NAN,
        sah_ratio: f64::NAN,
        ..Default::default()
    };
    progress("mesh trees and the top level");
    let mut s = GpuInstancedScene::new(g, sc, BuilderKind::Gpu)?;
    let mut row = BenchRow { config: "balanced".into(), mesh_build_ms: s.mesh_build_ms, ..base.clone() };
    warm_up(o.warmup, || s.rebuild(g).map(|_| ()))?;
    warm_clock(ctx, clock.as_deref_mut())?;
    let mut times = Vec::new();
    for _ in 0..o.repeat.max(1) {
        s.rebuild(g)?;
        times.push(s.top_build_ms);
    }
    row.clock_ratio = probe_clock(ctx, clock.as_deref_mut())?;
    set_build_times(&mut row, &mut times);
    row.tree_bytes = Some(s.bytes());
    // (the meshes' build scratch is freed once they are built: what stays is the set and the top level)
    row.gpu_memory_bytes = s.set.bytes() + s.top.bytes();
    // the rays: the camera's, then a shadow ray from each of our primary hits
    let (host, _) = render::camera_rays(cam, o.width, o.height);
    let n = host.len() as u32;
    let primary = Buffer::from_slice(ctx, "primary rays", &host)?;
    let hits = Buffer::new(ctx, "hits", n as u64 * std::mem::size_of::<InstanceHit>() as u64, BufferUsage::Storage)?;
    s.trace_buffer(g, &primary, n, &hits, 0, u32::MAX)?;
    let shadow = s.shadow_rays(g, &hits, n, cam.eye, light)?;
    let shadow_host: Vec<GpuRay> = ctx.read(&shadow, n as usize)?;
    let active = [n as u64, shadow_host.iter().filter(|r| r.dir_tmax[3] >= r.org_tmin[3]).count() as u64];
    let sample = sample_tiles(n as usize, (o.verify_size * o.verify_size) as usize);
    if !sample.is_empty() {
        progress("f64 brute force of the sample over every instance");
    }
    let pick = |v: &[GpuRay]| sample.iter().map(|&i| v[i as usize]).collect::<Vec<_>>();
    let truth = [
        closest_hits_instanced(sc, &pick(&host), 0, u32::MAX),
        closest_hits_instanced(sc, &pick(&shadow_host), TRACE_FLAG_ANY_HIT, u32::MAX),
    ];
    let rays = Rays { n, primary, shadow, active, sample, truth };
    progress("kd-tree trace");
    let ours = |k: usize| {
        let (buf, flags) = if k == 0 { (&rays.primary, 0) } else { (&rays.shadow, TRACE_FLAG_ANY_HIT) };
        s.trace_buffer(g, buf, n, &hits, flags, u32::MAX)
    };
    let primary_hits = time_and_check(g, o, &rays, &hits, &mut row, ours)?;
    set_time_to_image(&mut row);
    let mut rows = vec![row];
    if o.anchors && ctx.ray_tracing_supported() {
        for fast_trace in [false, true] {
            progress(if fast_trace { "driver TLAS + BLAS (fast trace)" } else { "driver TLAS + BLAS (fast build)" });
            rows.push(bench_driver(g, &base, sc, o, fast_trace, &rays, &hits, &primary_hits, clock.as_deref_mut())?);
        }
    }
    Ok(rows)
}

fn set_time_to_image(row: &mut BenchRow) {
    row.time_to_image_ms = row.build_ms_median + row.trace_primary_ms + row.trace_shadow_ms;
}

/// Times `trace(k)` (0: primary, 1: shadow; each fills `hits` with the sentinel first) after a
/// warm-up, sets the row's medians, checks each kind's sample; returns the primary hits.
fn time_and_check(
    g: &Gpu,
    o: &BenchOptions,
    rays: &Rays,
    hits: &Buffer,
    row: &mut BenchRow,
    trace: impl Fn(usize) -> Result<f64>,
) -> Result<Vec<InstanceHit>> {
    warm_up(o.warmup.max(1), || (0..2).try_for_each(|k| trace(k).map(|_| ())))?;
    let mut t = [Vec::new(), Vec::new(), vec![0.0]];
    for _ in 0..o.repeat.max(1) {
        for (k, v) in t.iter_mut().take(2).enumerate() {
            v.push(trace(k)?);
        }
    }
    set_times(row, o, [rays.active[0], rays.active[1], 0], &mut t);
    let mut primary = Vec::new();
    for k in 0..2 {
        trace(k)?;
        let got: Vec<InstanceHit> = g.ctx.read(hits, rays.n as usize)?;
        if let Some(i) = got.iter().position(|h| h.prim == SENTINEL && h.t.to_bits() == SENTINEL) {
            return Err(Error::Gpu(format!("{}: hit {i} was never written", row.config)));
        }
        if !rays.sample.is_empty() {
            let rep = rays.check(k, &got);
            if k == 0 {
                (row.mismatches, row.rays_checked) = (rep.mismatches, rep.rays);
            } else {
                row.shadow_mismatches = rep.mismatches;
            }
            row.max_rel_t_error = row.max_rel_t_error.max(rep.max_rel_t_error);
        }
        if k == 0 {
            primary = got;
        }
    }
    Ok(primary)
}

/// The driver's row: a BLAS per mesh (built once, `mesh_build_ms`), the TLAS over the instances
/// rebuilt per repeat (`build_ms_*`), and its pipeline on the same rays.
#[allow(clippy::too_many_arguments)]
fn bench_driver(
    g: &Gpu,
    base: &BenchRow,
    sc: &InstancedScene,
    o: &BenchOptions,
    fast_trace: bool,
    rays: &Rays,
    hits: &Buffer,
    ours: &[InstanceHit],
    mut clock: Option<&mut super::clock::Clock>,
) -> Result<BenchRow> {
    use crate::vk::rt::{RtInstances, RtMesh, RtPipeline};
    let ctx = &g.ctx;
    let mut bufs = Vec::with_capacity(sc.meshes.len());
    for m in &sc.meshes {
        bufs.push((
            Buffer::from_slice(ctx, "rt vertices", m.flat_positions())?,
            Buffer::from_slice(ctx, "rt indices", m.flat_indices())?,
        ));
    }
    let meshes: Vec<RtMesh> = sc
        .meshes
        .iter()
        .zip(&bufs)
        .map(|(m, (v, i))| RtMesh {
            verts: v,
            vertex_count: m.positions.len() as u32,
            indices: i,
            tri_count: m.triangle_count() as u32,
        })
        .collect();
    let inst: Vec<([[f32; 4]; 3], u32)> = sc.instances.iter().map(|i| (i.rows(), i.mesh)).collect();
    macro_rules! spv {
        ($n:literal) => {
            include_bytes!(concat!(env!("OUT_DIR"), "/", $n, ".spv"))
        };
    }
    let pipe = RtPipeline::new(
        ctx,
        spv!("rt_trace_instances_rgen"),
        spv!("rt_trace_instances_rmiss"),
        spv!("rt_trace_instances_rchit"),
    )?;
    let a = RtInstances::build(ctx, &meshes, &inst, fast_trace)?;
    let mut row = BenchRow {
        config: if fast_trace { "vk_as_fast_trace" } else { "vk_as_fast_build" }.into(),
        mesh_build_ms: a.blas_ms,
        gpu_memory_bytes: a.bytes() + a.scratch_bytes,
        tree_bytes: Some(a.bytes()),
        ..base.clone()
    };
    warm_up(o.warmup, || a.rebuild_top(ctx).map(|_| ()))?;
    warm_clock(ctx, clock.as_deref_mut())?;
    let mut times = Vec::new();
    for _ in 0..o.repeat.max(1) {
        times.push(a.rebuild_top(ctx)?);
    }
    row.clock_ratio = probe_clock(ctx, clock)?;
    set_build_times(&mut row, &mut times);
    let trace = |k: usize| {
        let buf = if k == 0 { &rays.primary } else { &rays.shadow };
        let push = TracePush::for_buffer(rays.n, k == 1);
        ctx.submit("fill", |cmd| {
            ctx.cmd_fill(cmd, hits, SENTINEL);
            ctx.transfer_to_compute(cmd);
            Ok(())
        })?;
        pipe.trace(ctx, &a.tlas, &push, buf, hits)
    };
    let theirs = time_and_check(g, o, rays, hits, &mut row, trace)?;
    // every primary ray: the driver's hit against ours (verify rules)
    let as_ref: Vec<Option<render::reference::RefHit>> = ours
        .iter()
        .map(|h| (h.prim < KD_SKIPPED).then_some(render::reference::RefHit { t: h.t as f64, prim: h.prim }))
        .collect();
    let theirs: Vec<crate::gpu_types::GpuHit> = theirs.iter().map(|h| h.hit()).collect();
    row.agreement_mismatches = Some(render::compare(&theirs, &as_ref).mismatches);
    set_time_to_image(&mut row);
    Ok(row)
}
