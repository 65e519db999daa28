//! The benchmark harness behind `kdtree-vk bench`: per scene, builds with each builder (GPU:
//! timestamps, warm-up, median/min/max of repeats; CPU: wall time), traces the scene's workload of
//! primary, shadow and diffuse rays at the requested size (`workload`: the same ray buffers for
//! every tree and for the driver's BVH; GPU timestamps, median), measures tree quality (SAH against
//! the CPU reference) and error (mismatches against the f64 brute force on a sample of each ray
//! buffer, and the image error). Rows are JSON-serialisable with stable keys.
pub mod clock;
pub mod instanced;
pub mod plot;
pub mod workload;
use crate::kdtree::{sah, KdTree};
use crate::kernels::build::expert::{Ablation, Plan, Tuning};
use crate::kernels::build::{
    build_on_gpu, build_with_capacities, read_tree, BuildInput, BuildParams, PhaseMs, Quality,
};
use crate::kernels::trace::{SceneRefs, TraceVariant};
use crate::render::{self, GpuScene, Renderer};
use crate::scene::{Camera, Mesh};
use crate::vk::Buffer;
use crate::{kdtree, Expert, Gpu, Result};
use workload::{RayKind, Workload};

#[derive(Clone, Debug)]
/// What `bench_scene` measures and how often.
pub struct BenchOptions {
    /// Timed repeats.
    pub repeat: usize,
    /// Untimed warm-up runs.
    pub warmup: usize,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// side of the square ray subset checked against the brute force (0: none)
    pub verify_size: u32,
    /// Also measure the CPU reference builder.
    pub cpu: bool,
    /// GPU builder configurations, by name (see `parse_config`)
    pub configs: Vec<String>,
    /// the driver's BVH anchors, where the device has ray tracing
    pub anchors: bool,
    /// Before each configuration's timed series, the GPU kept busy until its clocks are steady,
    /// and each row's `clock_ratio` probed after its series (`clock`); never on CPU devices.
    pub clock_warmup: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            repeat: 10,
            warmup: 2,
            width: 1920,
            height: 1080,
            verify_size: 128,
            cpu: true,
            configs: vec!["balanced".into()],
            anchors: true,
            clock_warmup: true,
        }
    }
}

/// A configuration of the benchmark: what changes the tree, the expert knobs and ablations, and the
/// ray-cast shortcuts.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchConfig {
    /// Builder parameters.
    pub build: BuildParams,
    /// Tuning knobs (`Tuning::apply_knob`), applied over the device's row.
    pub tuning_knobs: Vec<String>,
    /// The builder's ablations.
    pub ablations: Vec<Ablation>,
    /// Ray-cast shortcuts.
    pub render: render::RenderOptions,
}

impl BenchConfig {
    /// The tuning and ablations for `ctx`'s device.
    pub fn expert(&self, ctx: &crate::vk::Context) -> Expert {
        self.expert_over(Tuning::for_device(ctx))
    }

    /// The resolved plan of a build with this configuration on `ctx`'s device.
    pub fn plan(&self, ctx: &crate::vk::Context) -> Plan {
        let e = self.expert(ctx);
        Plan::new(&self.build, &e.tuning, &e.ablations)
    }

    /// The tuning and ablations with `base` as the device's tuning.
    pub fn expert_over(&self, base: Tuning) -> Expert {
        let mut e = Expert::with_tuning(base);
        for k in &self.tuning_knobs {
            // (checked by parse_config)
            let _ = e.tuning.apply_knob(k);
        }
        e.ablations = self.ablations.clone();
        e
    }
}

/// Parses a configuration name: a quality preset (`fast`, `balanced`, `high`) optionally followed
/// by comma-separated knobs: `leaf=1..64`, `depth=N` (the depth cap), `isect=X` (the SAH's
/// intersection cost) and `bonus=X` (its empty-side bonus: what changes the tree),
/// `trace=shipped|refs|norefine|hwdiv|ifif|stacked|ff|wg128|wg256|prefetch|f64prefetch|wide|f64wide|
/// boxes|f64boxes|culled|f64` (the trace kernel's ablations), the tuning knobs of `Tuning::KNOBS`,
/// and ablations (`Ablation`'s names). E.g. `balanced,no-empty-cut` or `fast,leaf=2,wg=256`.
pub fn parse_config(name: &str) -> std::result::Result<BenchConfig, String> {
    let mut parts = name.split(',').map(str::trim).peekable();
    let quality = match parts.peek().and_then(|f| f.parse::<Quality>().ok()) {
        Some(q) => {
            parts.next();
            q
        }
        None => Quality::default(),
    };
    let mut c = BenchConfig {
        build: BuildParams::preset(quality),
        tuning_knobs: Vec::new(),
        ablations: Vec::new(),
        render: Default::default(),
    };
    for k in parts {
        if let Some(v) = k.strip_prefix("trace=") {
            use crate::kernels::trace::TraceVariant as V;
            c.render.trace = match v {
                "shipped" => V::Shipped,
                "refs" => V::Refs,
                "norefine" => V::NoRefine,
                "hwdiv" => V::HwDiv,
                "ifif" => V::IfIf,
                "f64" => V::F64,
                "stacked" => V::Stacked,
                "ff" => V::FloatFloat,
                "wg128" => V::Wg128,
                "wg256" => V::Wg256,
                "prefetch" => V::Prefetch,
                "f64prefetch" => V::F64Prefetch,
                "wide" => V::Wide,
                "f64wide" => V::F64Wide,
                "boxes" => V::Boxes,
                "f64boxes" => V::F64Boxes,
                "culled" => V::Culled,
                _ => {
                    return Err(format!(
                        "config '{name}': trace must be shipped, refs, norefine, hwdiv, ifif, stacked, ff, wg128, \
                         wg256, prefetch, f64prefetch, wide, f64wide, boxes, f64boxes, \
                         culled or f64"
                    ))
                }
            };
            continue;
        }
        // a number in lo..=hi, or the knob's error
        let number = |v: &str, lo: f64, hi: f64, what: &str| {
            v.parse()
                .ok()
                .filter(|x: &f64| (lo..=hi).contains(x))
                .ok_or(format!("config '{name}': {what} must be a number in {lo}..={hi}"))
        };
        if let Some(v) = k.strip_prefix("isect=") {
            // the SAH's intersection cost against a traversal step of 1 (pbrt's 80 by default)
            c.build.costs.intersect = number(v, 0.1, 1000.0, "isect")?;
            continue;
        }
        if let Some(v) = k.strip_prefix("bonus=") {
            // the SAH's bonus for a split with an empty side: its cost times 1 - bonus (0 by default,
            // pbrt's 0.5)
            c.build.costs.empty_bonus = number(v, 0.0, 0.95, "bonus")?;
            continue;
        }
        if let Some(v) = k.strip_prefix("depth=") {
            // the depth cap (pbrt's 8 + 1.3 log2 n by default)
            let max = crate::kdtree::MAX_DEPTH_LIMIT;
            c.build.max_depth = Some(
                v.parse()
                    .ok()
                    .filter(|&n: &u32| (1..=max).contains(&n))
                    .ok_or(format!("config '{name}': depth must be 1..={max}"))?,
            );
            continue;
        }
        if let Some(v) = k.strip_prefix("leaf=") {
            c.build.max_leaf_refs = v
                .parse()
                .ok()
                .filter(|&n: &u32| (1..=64).contains(&n))
                .ok_or(format!("config '{name}': leaf must be 1..=64"))?;
            continue;
        }
        match Tuning::default().apply_knob(k) {
            Ok(true) => {
                c.tuning_knobs.push(k.to_string());
                continue;
            }
            Ok(false) => {}
            Err(e) => return Err(format!("config '{name}': {e}")),
        }
        match k.parse::<Ablation>() {
            Ok(Ablation::NoShadowSkip) => c.render.skip_unlit_shadow_rays = false,
            Ok(Ablation::NoAnyHit) => c.render.shadow_any_hit = false,
            Ok(a) => c.ablations.push(a),
            Err(e) => {
                return Err(format!(
                    "config '{name}': unknown knob '{k}': presets fast, balanced, high; leaf=N; depth=N; isect=X; \
                     bonus=X; trace=shipped|refs|norefine|hwdiv|ifif|stacked|ff|wg128|wg256|prefetch|f64prefetch|\
                     wide|f64wide|boxes|f64boxes|culled|f64; tuning {}; {}",
                    Tuning::KNOBS,
                    e.split_once('(').map_or("", |x| x.1).trim_end_matches(')').replace("one of", "ablations")
                ))
            }
        }
    }
    Ok(c)
}

#[derive(Clone, Debug, Default, serde::Serialize)]
/// One (scene, configuration) row of a benchmark; the JSON keys are stable.
pub struct BenchRow {
    /// Scene name.
    pub scene: String,
    /// Configuration name (`cpu_reference`, a preset with knobs, or `vk_as_fast_build` / `vk_as_fast_trace`).
    pub config: String,
    /// Vulkan device name.
    pub device: String,
    /// Number of triangles (a two-level scene: of its meshes, each counted once).
    pub triangles: usize,
    /// Two-level scenes: instances (0 for a one-level scene).
    pub instances: u32,
    /// Two-level scenes: triangles over all instances.
    pub instanced_triangles: u64,
    /// Two-level scenes: ms to build every mesh's structure once (GPU timestamps); the build ms
    /// are then the top level's, rebuilt every frame.
    pub mesh_build_ms: f64,
    /// Median build time, ms (GPU builds: rebuilds that keep the last build's capacities, see
    /// `build_ms_fresh`).
    pub build_ms_median: f64,
    /// Fastest build of the repeats, ms.
    pub build_ms_min: f64,
    /// Slowest build of the repeats, ms.
    pub build_ms_max: f64,
    /// Per-phase GPU ms of the build (medians; JSON keys `bounds_ms` ... `scatter_ms`, `subtree_ms`, of it
    /// `subtree_count_ms` and `subtree_place_ms`).
    #[serde(flatten)]
    pub phases: PhaseMs,
    /// Levels built.
    pub levels: usize,
    /// Nodes.
    pub nodes: usize,
    /// Number of leaves.
    pub leaves: usize,
    /// Maximum depth.
    pub max_depth: u32,
    /// Leaf references per triangle.
    pub refs_per_triangle: f64,
    /// SAH cost of the tree.
    pub sah_cost: f64,
    /// SAH cost over the CPU reference builder's.
    pub sah_ratio: f64,
    /// GPU ms of the primary rays (median).
    pub trace_primary_ms: f64,
    /// Primary rays per second, millions.
    pub primary_mrays_s: f64,
    /// GPU ms of the shadow rays (median).
    pub trace_shadow_ms: f64,
    /// Shadow rays per second, millions.
    pub shadow_mrays_s: f64,
    /// GPU ms of the diffuse bounce rays (median).
    pub trace_diffuse_ms: f64,
    /// Diffuse rays per second, millions.
    pub diffuse_mrays_s: f64,
    /// Primary rays of the sample that differ from the f64 brute force (verify rules).
    pub mismatches: u64,
    /// Shadow rays of the sample whose occlusion differs from the f64 brute force.
    pub shadow_mismatches: u64,
    /// Diffuse rays of the sample that differ from the f64 brute force (verify rules).
    pub diffuse_mismatches: u64,
    /// Rays of the sample compared with the brute force, per kind.
    pub rays_checked: u64,
    /// Profile (kd-tree rows): interior nodes visited per primary ray.
    pub primary_steps: f64,
    /// Leaves visited per primary ray.
    pub primary_leaves: f64,
    /// Ray/triangle tests per primary ray.
    pub primary_tests: f64,
    /// Interior nodes visited per shadow ray.
    pub shadow_steps: f64,
    /// Leaves visited per shadow ray.
    pub shadow_leaves: f64,
    /// Ray/triangle tests per shadow ray.
    pub shadow_tests: f64,
    /// Interior nodes visited per diffuse ray.
    pub diffuse_steps: f64,
    /// Leaves visited per diffuse ray.
    pub diffuse_leaves: f64,
    /// Ray/triangle tests per diffuse ray.
    pub diffuse_tests: f64,
    /// Node records loaded per primary ray (the `Wide` variants load fewer for the same nodes).
    pub primary_loads: f64,
    /// The same per shadow ray.
    pub shadow_loads: f64,
    /// The same per diffuse ray.
    pub diffuse_loads: f64,
    /// The most node records any primary ray loaded (its chain of dependent node loads).
    pub primary_longest_loads: u64,
    /// The same for the shadow rays.
    pub shadow_longest_loads: u64,
    /// The same for the diffuse rays.
    pub diffuse_longest_loads: u64,
    /// The deepest traversal stack of any ray of the three kinds.
    pub deepest_stack: u32,
    /// The most interior steps + triangle tests of any primary ray (a sparse workload's trace
    /// takes at least this chain of dependent loads).
    pub primary_longest: u64,
    /// The same for the shadow rays.
    pub shadow_longest: u64,
    /// The same for the diffuse rays.
    pub diffuse_longest: u64,
    /// The primary rays' steps + tests over what 32-ray warps of consecutive rays issue (each warp
    /// as long as its longest ray): 1 when no lane idles.
    pub primary_lane_use: f64,
    /// The same for the shadow rays.
    pub shadow_lane_use: f64,
    /// The same for the diffuse rays.
    pub diffuse_lane_use: f64,
    /// Largest relative distance error among rays both hit.
    pub max_rel_t_error: f64,
    /// RMSE (RGB, full scale 1) of the GPU-rendered image of the subset against the image rendered
    /// from the f64 brute force (`render::reference::reference_image`); not measured for anchors
    pub image_rmse: Option<f64>,
    /// Peak GPU memory of the build: every buffer it allocated, input excluded (kd-tree rows); the
    /// acceleration structures and their build scratch (the driver's rows).
    pub gpu_memory_bytes: u64,
    /// Bytes of the finished structure a trace reads: header, nodes, leaf references and the
    /// leaf-ordered triangles (kd-tree rows); BLAS + TLAS once compacted, queried on a separate
    /// build with ALLOW_COMPACTION (the driver's rows; null where the query failed).
    pub tree_bytes: Option<u64>,
    /// Times the last timed build overflowed a capacity and ran again larger (its GPU time is in
    /// the build ms).
    pub build_retries: u32,
    /// Levels the last timed build recorded as ranked levels (`Tuning::split_ranks`: no classify
    /// pass); 0 for the CPU and the driver.
    pub ranked_levels: u32,
    /// GPU ms of one build from fresh capacities, re-runs included (the build ms are rebuilds
    /// with the last build's capacities, `Capacities::levels` among them); 0 for the CPU and the
    /// driver, whose builds keep nothing.
    pub build_ms_fresh: f64,
    /// Build + primary + shadow ms: what a per-frame rebuild pays.
    pub time_to_image_ms: f64,
    /// anchors: primary rays where the driver's BVH and our kd-tree disagree (verify rules)
    pub agreement_mismatches: Option<u64>,
    /// The clock probe's time right after the timed builds over the fastest it ran in this
    /// scene's bench (`clock::Clock::probe`): 1 where the series ended at the best clock seen,
    /// more where the GPU ran slower; null without the clock warm-up (CPU devices,
    /// `--no-clock-warmup`) and for the CPU reference.
    pub clock_ratio: Option<f64>,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

/// Warm-up before timed repeats: at least `runs` runs and (when warming up at all) at least
/// `WARMUP_SECONDS` of them, so a GPU that idled while the CPU checked the previous configuration
/// is back at its working clocks (a fixed count of short builds was seen not to be enough).
fn warm_up(runs: usize, mut f: impl FnMut() -> Result<()>) -> Result<()> {
    let t0 = std::time::Instant::now();
    let mut i = 0;
    while i < runs || (runs > 0 && t0.elapsed().as_secs_f64() < WARMUP_SECONDS) {
        f()?;
        i += 1;
    }
    Ok(())
}

/// The bench's clock probe, where it warms the clocks (`BenchOptions::clock_warmup`; on GPUs
/// only: a CPU device's clocks are the host's, which no dispatch of ours warms). One for all the
/// scenes of a process (`bench_scene`, `instanced::bench_instanced`): its fastest dispatch is the
/// best clock the process has seen, which a later scene's warm-up must reach and its
/// `clock_ratio` is measured against (a probe of each scene's own let the 10M terrain's warm-up
/// settle on a step of the H100's clock ramp, about half its best clock, and report 1.0 for it:
/// BENCHMARKS.md, thirty-seventh session).
pub fn bench_clock(g: &Gpu, o: &BenchOptions) -> Result<Option<clock::Clock>> {
    (o.clock_warmup && !g.ctx.is_cpu()).then(|| clock::Clock::new(&g.ctx, clock::PROBE_GROUPS)).transpose()
}

/// The clock warm-up before a timed series, where the bench has one.
fn warm_clock(ctx: &crate::vk::Context, clock: Option<&mut clock::Clock>) -> Result<()> {
    clock.map(|c| c.warm(ctx)).transpose().map(|_| ())
}

/// The row's `clock_ratio`: the probe right after its timed series, where the bench has one.
fn probe_clock(ctx: &crate::vk::Context, clock: Option<&mut clock::Clock>) -> Result<Option<f64>> {
    clock.map(|c| c.probe(ctx)).transpose()
}

/// Least wall time of warm-up per timed series.
pub const WARMUP_SECONDS: f64 = 0.5;

/// The bench ablation `KDTREE_PREWARM_MB=N` (called before the first scene): N MiB of device
/// memory allocated, written and freed, so that the first scene's builds allocate from memory the
/// process has held before. A process's first series of builds has run slower than its later
/// ones; if the driver's handling of fresh allocations is why (every build makes its own), a
/// prewarmed process shows no such series (BENCHMARKS.md, thirtieth session).
pub fn prewarm(ctx: &crate::vk::Context, mib: u64) -> Result<()> {
    let piece = ctx.max_storage_buffer_range().min(256 << 20);
    let pieces = (mib << 20).div_ceil(piece);
    let bufs: Vec<Buffer> = (0..pieces)
        .map(|_| Buffer::new(ctx, "prewarm", piece, crate::vk::BufferUsage::Storage))
        .collect::<Result<_>>()?;
    ctx.submit("prewarm", |cmd| {
        bufs.iter().for_each(|b| ctx.cmd_fill(cmd, b, 0));
        Ok(())
    })
}

/// The bench ablation `KDTREE_TRACE_WARM=1`: each timed trace follows an untimed trace of the same
/// rays (ours and the driver's alike), so it finds the tree, the rays and the hits in the caches
/// the previous kind's trace (a buffer of 2M rays is larger than the H100's 50 MB L2) would have
/// left cold. Against the default order it tells what a trace spends on cache misses.
fn trace_warm() -> bool {
    static W: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *W.get_or_init(|| std::env::var("KDTREE_TRACE_WARM").is_ok_and(|v| v == "1"))
}

pub use crate::stats::median;

/// Times the workload's primary, shadow and diffuse rays through `scene`'s tree (one of each per
/// repeat, medians), then checks each buffer's sample against the brute force. `opts`: the shadow
/// rays of the `no-shadow-skip` ablation, closest hits for `no-any-hit`.
fn trace(
    g: &Gpu,
    mesh: &Mesh,
    w: &mut Workload,
    scene: SceneRefs,
    o: &BenchOptions,
    opts: render::RenderOptions,
    row: &mut BenchRow,
) -> Result<()> {
    let kinds = [
        RayKind::Primary,
        if opts.skip_unlit_shadow_rays { RayKind::Shadow } else { RayKind::ShadowAll },
        RayKind::Diffuse,
    ];
    for k in kinds {
        w.ensure(g, mesh, scene, k)?;
    }
    let (closest, v) = (!opts.shadow_any_hit, opts.trace);
    warm_up(o.warmup.max(1), || kinds.iter().try_for_each(|&k| w.trace(g, scene, k, v, closest, false).map(|_| ())))?;
    let mut t = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..o.repeat.max(1) {
        for (i, &k) in kinds.iter().enumerate() {
            if trace_warm() {
                w.trace(g, scene, k, v, closest, false)?;
            }
            t[i].push(w.trace(g, scene, k, v, closest, false)?.0);
        }
    }
    let active = kinds.map(|k| w.active(k));
    set_times(row, o, active, &mut t);
    if !w.sample.is_empty() {
        for (i, &k) in kinds.iter().enumerate() {
            let (_, hits) = w.trace(g, scene, k, v, closest, true)?;
            report(row, RayKind::ALL[i], &w.check(k, &hits));
        }
    }
    // the profile: what each ray did in this tree (the counting kernel, untimed)
    let (p0, p1, p2) =
        (w.profile(g, scene, kinds[0], v)?, w.profile(g, scene, kinds[1], v)?, w.profile(g, scene, kinds[2], v)?);
    (row.primary_loads, row.shadow_loads, row.diffuse_loads) = (p0.loads, p1.loads, p2.loads);
    (row.primary_longest_loads, row.shadow_longest_loads, row.diffuse_longest_loads) =
        (p0.longest_loads, p1.longest_loads, p2.longest_loads);
    (row.primary_steps, row.primary_leaves, row.primary_tests) = (p0.steps, p0.leaves, p0.tests);
    (row.shadow_steps, row.shadow_leaves, row.shadow_tests) = (p1.steps, p1.leaves, p1.tests);
    (row.diffuse_steps, row.diffuse_leaves, row.diffuse_tests) = (p2.steps, p2.leaves, p2.tests);
    row.deepest_stack = p0.deepest_stack.max(p1.deepest_stack).max(p2.deepest_stack);
    (row.primary_longest, row.shadow_longest, row.diffuse_longest) = (p0.longest, p1.longest, p2.longest);
    (row.primary_lane_use, row.shadow_lane_use, row.diffuse_lane_use) = (p0.lane_use, p1.lane_use, p2.lane_use);
    Ok(())
}

/// The row's median, fastest and slowest build of `times`.
fn set_build_times(row: &mut BenchRow, times: &mut [f64]) {
    row.build_ms_min = times.iter().copied().fold(f64::MAX, f64::min);
    row.build_ms_max = times.iter().copied().fold(0.0, f64::max);
    row.build_ms_median = median(times);
}

/// Medians of the primary, shadow and diffuse times, and rays per second of the `active` rays.
fn set_times(row: &mut BenchRow, o: &BenchOptions, active: [u64; 3], t: &mut [Vec<f64>; 3]) {
    let ms = t.each_mut().map(|v| median(v));
    let mrays = |k: usize| active[k] as f64 / ms[k].max(1e-9) / 1e3;
    (row.trace_primary_ms, row.trace_shadow_ms, row.trace_diffuse_ms) = (ms[0], ms[1], ms[2]);
    (row.primary_mrays_s, row.shadow_mrays_s, row.diffuse_mrays_s) = (mrays(0), mrays(1), mrays(2));
    row.width = o.width;
    row.height = o.height;
}

/// A sample's check into the row's fields for that kind of ray.
fn report(row: &mut BenchRow, kind: RayKind, rep: &render::VerifyReport) {
    match kind {
        RayKind::Primary => {
            row.mismatches = rep.mismatches;
            row.rays_checked = rep.rays;
        }
        RayKind::Shadow | RayKind::ShadowAll => row.shadow_mismatches = rep.mismatches,
        RayKind::Diffuse => row.diffuse_mismatches = rep.mismatches,
    }
    row.max_rel_t_error = row.max_rel_t_error.max(rep.max_rel_t_error);
}

fn quality(mesh: &Mesh, tree: &KdTree, cpu_sah: Option<f64>, row: &mut BenchRow) {
    let s = tree.stats();
    row.nodes = s.nodes;
    row.leaves = s.leaves;
    row.max_depth = s.max_depth;
    row.refs_per_triangle = s.leaf_refs as f64 / mesh.triangle_count() as f64;
    row.sah_cost = sah::tree_cost(tree, &Default::default());
    row.sah_ratio = cpu_sah.map_or(f64::NAN, |c| row.sah_cost / c);
}

/// The f64 truth of the image error: the brute-force image of the scene at the verify size
/// (`render::reference::shade_reference`), the same for every tree of a scene, so made once.
struct Truth {
    image: Vec<u8>,
    size: u32,
}

impl Truth {
    fn new(mesh: &Mesh, cam: &Camera, size: u32) -> Truth {
        let (rays, pix) = render::camera_rays(cam, size, size);
        let hits = render::reference::closest_hits(mesh, &rays, 64);
        let image =
            render::reference::shade_reference(mesh, cam, render::default_light(mesh), size, size, &rays, &pix, &hits);
        Truth { image, size }
    }
}

/// The RMSE of the whole pipeline's image (primary, shade, shadow rays, composite) at the verify
/// size against the brute force's.
fn image_error(
    g: &Gpu,
    mesh: &Mesh,
    scene: SceneRefs,
    cam: &Camera,
    opts: render::RenderOptions,
    truth: Option<&Truth>,
    row: &mut BenchRow,
) -> Result<()> {
    let Some(t) = truth else { return Ok(()) };
    let mut r = Renderer::new(&g.ctx, t.size, t.size)?;
    r.options = opts;
    let img = r.render(&g.ctx, &g.kernels, scene, cam, render::default_light(mesh), true)?;
    row.image_rmse = Some(render::reference::image_rmse(&img.rgba, &t.image));
    Ok(())
}

impl BenchRow {
    /// A row of the driver's acceleration structures (`vk_as_fast_build`, `vk_as_fast_trace`).
    pub fn is_driver(&self) -> bool {
        self.config.starts_with("vk_as_")
    }
}

/// Benchmarks one scene: a `cpu_reference` row (if enabled) and a `gpu` row.
pub fn bench_scene(
    g: &Gpu,
    name: &str,
    mesh: &Mesh,
    cam: &Camera,
    o: &BenchOptions,
    mut clock: Option<&mut clock::Clock>,
    mut progress: impl FnMut(&str),
) -> Result<Vec<BenchRow>> {
    mesh.validate()?;
    let dev = g.device_name().to_string();
    let base = BenchRow { scene: name.into(), device: dev, triangles: mesh.triangle_count(), ..Default::default() };
    let mut rows = Vec::new();
    let mut cpu_sah = None;
    if o.verify_size > 0 {
        progress("f64 brute force of the verify subset");
    }
    let truth = (o.verify_size > 0).then(|| Truth::new(mesh, cam, o.verify_size));
    let truth = truth.as_ref();
    let anchors = o.anchors && g.ctx.ray_tracing_supported();
    // made from the first tree's primary hits, then traced by every tree and the driver
    let mut wl = None;
    if o.cpu {
        progress("cpu build");
        let mut times = Vec::new();
        let mut tree = None;
        let reps = if mesh.triangle_count() > 300_000 { 1 } else { o.repeat.clamp(1, 3) };
        for _ in 0..reps {
            let t0 = std::time::Instant::now();
            tree = Some(kdtree::cpu::build(mesh, &Default::default()));
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        let tree = tree.unwrap();
        let mut row = BenchRow { config: "cpu_reference".into(), ..base.clone() };
        set_build_times(&mut row, &mut times);
        cpu_sah = Some(sah::tree_cost(&tree, &Default::default()));
        quality(mesh, &tree, cpu_sah, &mut row);
        progress("cpu trace");
        let scene = GpuScene::upload(&g.ctx, mesh, &tree)?;
        let sr = scene.refs();
        row.tree_bytes = Some(tree.gpu_bytes().len() as u64 + sr.refs.size + sr.leaf_tris.map_or(0, |t| t.size));
        let w = workload(&mut wl, g, mesh, scene.refs(), cam, o, &mut progress)?;
        trace(g, mesh, w, scene.refs(), o, Default::default(), &mut row)?;
        image_error(g, mesh, scene.refs(), cam, Default::default(), truth, &mut row)?;
        row.time_to_image_ms = row.build_ms_median + row.trace_primary_ms + row.trace_shadow_ms;
        rows.push(row);
    }
    for config in &o.configs {
        let c = parse_config(config).map_err(crate::Error::Invalid)?;
        rows.push(bench_gpu(
            g,
            &base,
            config,
            &c,
            mesh,
            cam,
            cpu_sah,
            o,
            &mut wl,
            truth,
            clock.as_deref_mut(),
            &mut progress,
        )?);
    }
    if let (true, Some(w)) = (anchors, wl.as_ref()) {
        for fast_trace in [false, true] {
            progress(if fast_trace { "driver BVH (fast trace)" } else { "driver BVH (fast build)" });
            rows.push(bench_anchor(g, name, mesh, o, fast_trace, w, clock.as_deref_mut())?);
        }
    }
    Ok(rows)
}

/// The scene's workload, made from `scene`'s tree if there is none yet.
fn workload<'a>(
    wl: &'a mut Option<Workload>,
    g: &Gpu,
    mesh: &Mesh,
    scene: SceneRefs,
    cam: &Camera,
    o: &BenchOptions,
    progress: &mut impl FnMut(&str),
) -> Result<&'a mut Workload> {
    if wl.is_none() {
        if o.verify_size > 0 {
            progress("ray workload and the f64 brute force of its sample");
        }
        *wl = Some(Workload::new(g, mesh, scene, cam, o.width, o.height, o.verify_size)?);
    }
    Ok(wl.as_mut().expect("made above"))
}

#[allow(clippy::too_many_arguments)]
fn bench_gpu(
    g: &Gpu,
    base: &BenchRow,
    config: &str,
    config_: &BenchConfig,
    mesh: &Mesh,
    cam: &Camera,
    cpu_sah: Option<f64>,
    o: &BenchOptions,
    wl: &mut Option<Workload>,
    truth: Option<&Truth>,
    mut clock: Option<&mut clock::Clock>,
    progress: &mut impl FnMut(&str),
) -> Result<BenchRow> {
    progress(&format!("gpu build ({config})"));
    let ctx = &g.ctx;
    let plan = &config_.plan(ctx);
    let verts = Buffer::from_slice(ctx, "vertices", mesh.flat_positions())?;
    let indices = Buffer::from_slice(ctx, "indices", mesh.flat_indices())?;
    let input = BuildInput {
        verts: &verts,
        indices: &indices,
        vertex_count: mesh.positions.len() as u32,
        tri_count: mesh.triangle_count() as u32,
    };
    warm_up(o.warmup, || build_on_gpu(ctx, g.kernels.build(), &input, plan).map(|_| ()))?;
    warm_clock(ctx, clock.as_deref_mut())?;
    // one build from fresh capacities (what a one-off build pays), then rebuilds that keep the
    // last one's capacities as a renderer rebuilding every frame does (Capacities::levels: no
    // empty levels recorded)
    let fresh = build_on_gpu(ctx, g.kernels.build(), &input, plan)?;
    let mut cap = fresh.capacities;
    // (and the rebuilds' own warm-up: their buffers, sized by the capacities, are not the fresh
    // build's; on the H100 the first series of a process was seen at up to 3x its later times)
    warm_up(o.warmup, || build_with_capacities(ctx, g.kernels.build(), &input, plan, cap).map(|_| ()))?;
    warm_clock(ctx, clock.as_deref_mut())?;
    let mut runs = Vec::new();
    for _ in 0..o.repeat.max(1) {
        let r = build_with_capacities(ctx, g.kernels.build(), &input, plan, cap)?;
        cap = r.capacities;
        runs.push(r);
    }
    let mut row = BenchRow { config: config.into(), ..base.clone() };
    row.clock_ratio = probe_clock(ctx, clock)?;
    row.build_ms_fresh = fresh.times.total_ms;
    row.build_ms_median = median(&mut runs.iter().map(|r| r.times.total_ms).collect::<Vec<_>>());
    row.phases = if plan.tuning.phase_timestamps {
        PhaseMs::median(&runs.iter().map(|r| r.times.phases).collect::<Vec<_>>())
    } else {
        // (the timed builds write the start and end alone: the phases from one more build with a
        // timestamp after each pass, untimed)
        let phased = Plan { tuning: Tuning { phase_timestamps: true, ..plan.tuning }, ..*plan };
        build_with_capacities(ctx, g.kernels.build(), &input, &phased, cap)?.times.phases
    };
    row.build_ms_min = runs.iter().map(|r| r.times.total_ms).fold(f64::MAX, f64::min);
    row.build_ms_max = runs.iter().map(|r| r.times.total_ms).fold(0.0, f64::max);
    let last = runs.pop().unwrap();
    row.levels = last.level_stats.len();
    row.gpu_memory_bytes = last.peak_bytes;
    row.tree_bytes = Some(last.bytes());
    row.build_retries = last.retries;
    row.ranked_levels = last.ranked_levels;
    let tree = read_tree(ctx, &last)?;
    quality(mesh, &tree, cpu_sah, &mut row);
    progress("gpu trace");
    // the wide node records for the `trace=wide` ablations (their pass's time is not the build's)
    let wide = match config_.render.trace {
        TraceVariant::Wide | TraceVariant::F64Wide => {
            Some(crate::kernels::trace::wide_nodes(ctx, &g.kernels, &last.tree, tree.nodes.len() as u32)?)
        }
        _ => None,
    };
    let mut scene = crate::kernels::trace::SceneRefs {
        tree: &last.tree,
        refs: &last.leaf_refs,
        verts: &verts,
        indices: &indices,
        leaf_tris: last.leaf_tris.as_ref(),
        wide: wide.as_ref(),
        boxes: last.leaf_boxes.as_ref(),
    };
    // the leaf boxes for the `trace=boxes` ablations where the build made none (likewise untimed)
    let boxes = match config_.render.trace {
        TraceVariant::Boxes | TraceVariant::F64Boxes if scene.boxes.is_none() => {
            Some(crate::kernels::trace::leaf_boxes(ctx, &g.kernels, scene, tree.nodes.len() as u32)?)
        }
        _ => None,
    };
    if boxes.is_some() {
        scene.boxes = boxes.as_ref();
    }
    let w = workload(wl, g, mesh, scene, cam, o, progress)?;
    // `trace=culled`: the shipped kernel over copies of the tree and its leaf triangles without the
    // triangles that cannot touch their leaf's cell (likewise untimed); the rays are the tree's own
    let culled = match config_.render.trace {
        TraceVariant::Culled => crate::kernels::trace::culled_leaves(ctx, &g.kernels, scene, tree.nodes.len() as u32)?,
        _ => None,
    };
    if let Some((t, lt)) = &culled {
        (scene.tree, scene.leaf_tris) = (t, Some(lt));
    }
    trace(g, mesh, w, scene, o, config_.render, &mut row)?;
    image_error(g, mesh, scene, cam, config_.render, truth, &mut row)?;
    row.time_to_image_ms = row.build_ms_median + row.trace_primary_ms + row.trace_shadow_ms;
    Ok(row)
}

/// A heightfield terrain of about `tris` triangles (procedural scaling scenes).
pub fn terrain(tris: usize) -> Mesh {
    let side = (((tris / 2) as f64).sqrt().ceil() as usize).max(2);
    let mut m = Mesh { name: format!("terrain:{tris}"), ..Default::default() };
    let h = |x: f32, z: f32| {
        0.08 * ((x * 9.0).sin() * (z * 7.0).cos()
            + 0.5 * (x * 31.0 + z * 17.0).sin()
            + 0.25 * (x * 77.0 - z * 53.0).cos())
    };
    for j in 0..=side {
        for i in 0..=side {
            let (x, z) = (i as f32 / side as f32, j as f32 / side as f32);
            m.positions.push([x, h(x, z), z]);
        }
    }
    let row = side as u32 + 1;
    for j in 0..side as u32 {
        for i in 0..side as u32 {
            let a = j * row + i;
            m.indices.push([a, a + 1, a + row + 1]);
            m.indices.push([a, a + row + 1, a + row]);
        }
    }
    m
}

/// Rows read back from `--json` output, enough of each for `plot::plot` (null numbers are NaN).
pub fn rows_from_json(text: &str) -> std::result::Result<Vec<BenchRow>, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let arr = v.as_array().ok_or("not a JSON array of benchmark rows")?;
    let num = |r: &serde_json::Value, k: &str| r.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
    arr.iter()
        .enumerate()
        .map(|(i, r)| {
            let text = |k: &str| {
                r.get(k).and_then(|x| x.as_str()).map(str::to_string).ok_or(format!("row {i} has no string '{k}'"))
            };
            Ok(BenchRow {
                scene: text("scene")?,
                config: text("config")?,
                device: text("device").unwrap_or_default(),
                triangles: num(r, "triangles") as usize,
                build_ms_median: num(r, "build_ms_median"),
                sah_ratio: num(r, "sah_ratio"),
                time_to_image_ms: num(r, "time_to_image_ms"),
                image_rmse: r.get("image_rmse").and_then(|x| x.as_f64()),
                ..Default::default()
            })
        })
        .collect()
}

const MIB: f64 = (1u64 << 20) as f64;

/// Markdown table of rows.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| scene | config | tris | build ms (med / min / max) | clock | CPU/GPU | ms per 1k tris | SAH | SAH ratio | \
         refs/tri | primary ms | Mrays/s | shadow ms | diffuse ms | mismatches (primary / shadow / diffuse) \
         | image RMSE | time to image ms | tree / build peak MiB |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let cpu = rows.iter().find(|c| c.scene == r.scene && c.config == "cpu_reference").map(|c| c.build_ms_median);
        let speedup = match (cpu, r.config.as_str()) {
            (_, "cpu_reference") | (_, "vk_as_fast_build") | (_, "vk_as_fast_trace") | (None, _) => "".into(),
            (Some(c), _) => format!("{:.1}x", c / r.build_ms_median),
        };
        s += &format!(
            "| {} | {} | {} | {:.3} / {:.3} / {:.3} | {} | {} | {:.4} | {:.2} | {:.4} | {:.2} | {:.3} | {:.1} | {:.3} \
             | {:.3} | {} / {} / {} of {} | {} | {:.2} | {} / {:.1} |\n",
            r.scene,
            r.config,
            r.triangles,
            r.build_ms_median,
            r.build_ms_min,
            r.build_ms_max,
            // (the clock probe after the series over its fastest: `clock_ratio`)
            r.clock_ratio.map_or("-".into(), |x| format!("{x:.2}")),
            speedup,
            r.build_ms_median / (r.triangles as f64 / 1e3),
            r.sah_cost,
            r.sah_ratio,
            r.refs_per_triangle,
            r.trace_primary_ms,
            r.primary_mrays_s,
            r.trace_shadow_ms,
            r.trace_diffuse_ms,
            r.mismatches,
            r.shadow_mismatches,
            r.diffuse_mismatches,
            r.rays_checked,
            r.image_rmse.map_or("-".into(), |e| format!("{e:.4}")),
            r.time_to_image_ms,
            r.tree_bytes.map_or("-".into(), |b| format!("{:.1}", b as f64 / MIB)),
            r.gpu_memory_bytes as f64 / MIB
        );
    }
    s
}

/// The driver's own BVH (VK_KHR_acceleration_structure, PREFER_FAST_BUILD or PREFER_FAST_TRACE) and
/// ray-tracing pipeline on the same triangles and the same ray buffers (`w`): build ms, primary,
/// shadow and diffuse trace ms, each sample's check against the brute force, and the primary hits'
/// agreement with the kd-tree's the workload was made from.
fn bench_anchor(
    g: &Gpu,
    name: &str,
    mesh: &Mesh,
    o: &BenchOptions,
    fast_trace: bool,
    w: &Workload,
    mut clock: Option<&mut clock::Clock>,
) -> Result<BenchRow> {
    use crate::gpu_types::KD_SKIPPED;
    use crate::vk::rt::{RtMesh, RtPipeline, RtScene};
    let ctx = &g.ctx;
    let verts = Buffer::from_slice(ctx, "rt vertices", mesh.flat_positions())?;
    let indices = Buffer::from_slice(ctx, "rt indices", mesh.flat_indices())?;
    let m = RtMesh {
        verts: &verts,
        vertex_count: mesh.positions.len() as u32,
        indices: &indices,
        tri_count: mesh.triangle_count() as u32,
    };
    macro_rules! spv {
        ($n:literal) => {
            include_bytes!(concat!(env!("OUT_DIR"), "/", $n, ".spv"))
        };
    }
    let pipe = RtPipeline::new(ctx, spv!("rt_trace_rgen"), spv!("rt_trace_rmiss"), spv!("rt_trace_rchit"))?;
    warm_up(o.warmup, || RtScene::build(ctx, m, fast_trace).map(|_| ()))?;
    warm_clock(ctx, clock.as_deref_mut())?;
    let mut times = Vec::new();
    let mut scene = None;
    for _ in 0..o.repeat.max(1) {
        let s = RtScene::build(ctx, m, fast_trace)?;
        times.push(s.build_ms);
        scene = Some(s);
    }
    let scene = scene.unwrap();
    let clock_ratio = probe_clock(ctx, clock)?;
    let mut row = BenchRow {
        scene: name.into(),
        config: if fast_trace { "vk_as_fast_trace" } else { "vk_as_fast_build" }.into(),
        device: g.device_name().into(),
        triangles: mesh.triangle_count(),
        gpu_memory_bytes: scene.blas.bytes + scene.tlas.bytes + scene.scratch_bytes,
        // no kd-tree: no SAH cost (null in JSON)
        sah_cost: f64::NAN,
        sah_ratio: f64::NAN,
        clock_ratio,
        ..Default::default()
    };
    set_build_times(&mut row, &mut times);
    // the size only: a failed query leaves null (and says why) rather than losing the timed rows
    row.tree_bytes = match RtScene::compacted_bytes(ctx, m, fast_trace) {
        Ok(b) => Some(b),
        Err(e) => {
            eprintln!("warning: {}: the compacted size of the driver's BVH: {e}", row.config);
            None
        }
    };
    let hits = w.hit_buffer();
    let one = |k: RayKind| {
        let push = crate::gpu_types::TracePush::for_buffer(w.n, k.any_hit());
        ctx.submit("fill", |cmd| {
            ctx.cmd_fill(cmd, hits, crate::gpu_types::SENTINEL);
            ctx.transfer_to_compute(cmd);
            Ok(())
        })?;
        pipe.trace(ctx, &scene.tlas, &push, w.rays(k), hits)
    };
    warm_up(o.warmup.max(1), || RayKind::ALL.iter().try_for_each(|&k| one(k).map(|_| ())))?;
    let mut t = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..o.repeat.max(1) {
        for (i, &k) in RayKind::ALL.iter().enumerate() {
            if trace_warm() {
                one(k)?;
            }
            t[i].push(one(k)?);
        }
    }
    set_times(&mut row, o, RayKind::ALL.map(|k| w.active(k)), &mut t);
    for k in RayKind::ALL {
        one(k)?;
        let theirs = w.read_hits(g)?;
        if !w.sample.is_empty() {
            report(&mut row, k, &w.check(k, &theirs));
        }
        if k == RayKind::Primary {
            let as_ref: Vec<Option<render::reference::RefHit>> = theirs
                .iter()
                .map(|h| (h.prim < KD_SKIPPED).then_some(render::reference::RefHit { t: h.t as f64, prim: h.prim }))
                .collect();
            row.agreement_mismatches = Some(render::compare(&w.primary_hits, &as_ref).mismatches);
        }
    }
    row.time_to_image_ms = row.build_ms_median + row.trace_primary_ms + row.trace_shadow_ms;
    Ok(row)
}

/// All rows as CSV, with the JSON keys as the header.
pub fn csv(rows: &[BenchRow]) -> String {
    let mut out = String::new();
    for (i, r) in rows.iter().enumerate() {
        let v = serde_json::to_value(r).expect("rows serialise");
        let obj = v.as_object().expect("an object");
        if i == 0 {
            out += &obj.keys().cloned().collect::<Vec<_>>().join(",");
            out.push('\n');
        }
        let cells: Vec<String> = obj
            .values()
            .map(|x| match x {
                serde_json::Value::String(s) => format!("\"{}\"", s.replace('"', "'")),
                serde_json::Value::Null => String::new(),
                other => other.to_string(),
            })
            .collect();
        out += &cells.join(",");
        out.push('\n');
    }
    out
}
