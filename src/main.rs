//! The `kdtree-vk` command line: parses arguments and calls the library; nothing else lives here.
use anyhow::{bail, Context as _, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::Vec3;
use kdtree_vk::scene::{self, Camera, Mesh};
use kdtree_vk::vk::DeviceSelect;
use kdtree_vk::{kdtree, BuilderKind, Gpu};
use serde_json::json;
use std::path::{Path, PathBuf};

/// `println!` that ends the process quietly when stdout is a closed pipe (`kdtree-vk stats X | head`)
/// instead of panicking, as std's does.
macro_rules! println {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            panic!("writing to stdout: {e}");
        }
    }};
}

#[derive(Parser)]
#[command(name = "kdtree-vk", version, about = "GPU kd-tree builder and Vulkan ray caster")]
struct Cli {
    /// Vulkan device index (see `kdtree-vk devices`); default: discrete, else integrated, else CPU
    #[arg(long, global = true)]
    device: Option<usize>,
    #[command(subcommand)]
    cmd: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Render a scene to a PNG
    Render {
        /// OBJ or .obj.gz file (with its MTL colours), `default` for the embedded scene, a glTF
        /// file (.gltf, .glb), or `instances:N[:M]` (N instances of M generated meshes)
        scene: String,
        #[arg(long, default_value = "kdtree.png")]
        out: PathBuf,
        #[command(flatten)]
        view: View,
        #[arg(long, value_enum, default_value_t = Builder::Gpu)]
        builder: Builder,
        /// Also write the primary hits (t: f32, prim: u32 per pixel, row-major, little-endian)
        #[arg(long)]
        hits_out: Option<PathBuf>,
    },
    /// Compare every GPU primary ray with an f64 brute-force reference
    Verify {
        /// OBJ or .obj.gz file, `default`, `terrain:N`, or `instances:N[:M]` for a two-level scene of
        /// N instances of M generated meshes (a top level over per-mesh trees)
        scene: String,
        #[command(flatten)]
        view: View,
        #[arg(long, value_enum, default_value_t = Builder::Gpu)]
        builder: Builder,
        /// Print one JSON object
        #[arg(long)]
        json: bool,
    },
    /// Tree statistics: nodes, leaves, depth, SAH cost, build time
    Stats {
        scene: String,
        #[arg(long, value_enum, default_value_t = Builder::Gpu)]
        builder: Builder,
        #[arg(long)]
        json: bool,
        /// Builds first and discarded (GPU clocks ramp up; the reported build is the one after)
        #[arg(long, default_value_t = 0)]
        warmup: u32,
        /// GPU builder configuration, as `bench --config` (e.g. `balanced,subtree`)
        #[arg(long, default_value = "balanced")]
        config: String,
        /// Every build after the first a rebuild from the previous tree's capacities (its levels
        /// and margin, ranked levels where they apply), as `bench`'s timed builds and an engine's
        /// rebuilds are; the reported build is one of them (at least one warm-up is built first)
        #[arg(long)]
        rebuild: bool,
    },
    /// Benchmark build time, trace time, tree quality and error; CPU reference alongside
    Bench {
        /// Scenes (OBJ paths, `default`, `terrain:N` for a procedural N-triangle heightfield, or a
        /// two-level scene: `instances:N[:M]`, `instances:N:A.obj,B.obj`, glTF); none: every scene
        /// in ../shared/scenes
        scenes: Vec<String>,
        #[arg(long, default_value_t = 10)]
        repeat: usize,
        #[arg(long, default_value_t = 2)]
        warmup: usize,
        #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
        width: u32,
        #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: u32,
        /// Side of the square ray subset compared with the f64 brute force (0: skip)
        #[arg(long, default_value_t = 128)]
        verify_size: u32,
        /// Skip the CPU reference builder
        #[arg(long)]
        no_cpu: bool,
        /// GPU builder configurations (repeatable): a preset (fast, balanced, high) and knobs, e.g.
        /// `balanced,no-empty-cut` or `fast,leaf=2,wg=256`; `kdtree-vk bench --config help` lists
        /// them (the README explains each)
        #[arg(long = "config", default_value = "balanced")]
        configs: Vec<String>,
        /// Skip the driver's acceleration-structure anchors
        #[arg(long)]
        no_anchors: bool,
        /// No clock warm-up before each timed series (the GPU kept busy until its clocks are
        /// steady; GPUs only), and no `clock_ratio` in the rows
        #[arg(long)]
        no_clock_warmup: bool,
        /// Write all rows as CSV
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write all rows as a JSON array
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write a PNG plot: time to image against SAH ratio and image error, one panel per scene
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Deform the mesh on the GPU every frame, rebuild the tree and cast the frame (one submission each)
    Animate {
        scene: String,
        #[arg(long, default_value_t = 100)]
        frames: u32,
        #[arg(long, default_value_t = 1920, value_parser = clap::value_parser!(u32).range(1..=16384))]
        width: u32,
        #[arg(long, default_value_t = 1080, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: u32,
        /// Write every frame as frame_NNNN.png here
        #[arg(long)]
        out_dir: Option<PathBuf>,
        /// Print the summary as JSON
        #[arg(long)]
        json: bool,
        /// The builds' configuration, as `bench --config` (builder parameters, tuning knobs and
        /// ablations; not the ray cast's: the frames trace with the shipped kernel), e.g.
        /// `balanced,margin=0`
        #[arg(long, default_value = "balanced")]
        config: String,
    },
    /// Plot the rows of a `bench --json` file again (no device needed)
    Plot {
        /// JSON written by `bench --json`
        json: PathBuf,
        /// PNG to write
        #[arg(long)]
        out: PathBuf,
    },
    /// List the Vulkan devices
    Devices {
        /// Print the list as JSON (index, name, kind, api_version, usable, unmet requirements)
        #[arg(long)]
        json: bool,
    },
    /// The compiler's statistics of the trace kernels (registers, spills, ...), where the device
    /// reports them (VK_KHR_pipeline_executable_properties)
    KernelStats {
        /// Print them as JSON ({kernel: {statistic: value}})
        #[arg(long)]
        json: bool,
        /// GPU builder configuration whose build kernels are listed, as `bench --config` (e.g.
        /// `balanced,sort`)
        #[arg(long, default_value = "balanced")]
        config: String,
    },
}

#[derive(Args, Clone)]
struct View {
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: Option<u32>,
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: Option<u32>,
    /// Camera position x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    eye: Option<Vec3>,
    /// Point looked at x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    target: Option<Vec3>,
    /// Up vector x,y,z
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    up: Option<Vec3>,
    /// Vertical field of view in degrees, in (0, 180)
    #[arg(long, value_parser = parse_fov, allow_negative_numbers = true)]
    fov: Option<f32>,
}

#[derive(Clone, Copy, ValueEnum)]
enum Builder {
    Cpu,
    Gpu,
}

impl From<Builder> for BuilderKind {
    fn from(b: Builder) -> Self {
        match b {
            Builder::Cpu => BuilderKind::Cpu,
            Builder::Gpu => BuilderKind::Gpu,
        }
    }
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let p: Vec<&str> = s.split(',').collect();
    if p.len() != 3 {
        return Err(format!("expected x,y,z, got '{s}'"));
    }
    let mut v = [0f32; 3];
    for (i, c) in p.iter().enumerate() {
        v[i] = c.trim().parse::<f32>().map_err(|_| format!("'{c}' is not a number"))?;
        if !v[i].is_finite() {
            return Err(format!("'{c}' is not finite"));
        }
    }
    Ok(Vec3::from(v))
}

fn parse_fov(s: &str) -> Result<f32, String> {
    let f: f32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !(f > 0.0 && f < 180.0) {
        return Err(format!("field of view must be in (0, 180) degrees, got {s}"));
    }
    Ok(f)
}

fn load_scene(s: &str) -> Result<(Mesh, Option<Camera>)> {
    if let Some(n) = s.strip_prefix("terrain:") {
        let n: usize = n.parse().with_context(|| format!("terrain:N needs a triangle count, got '{n}'"))?;
        if n == 0 || n > scene::MAX_TRIANGLES {
            bail!("terrain:N needs 1 <= N <= {}", scene::MAX_TRIANGLES);
        }
        return Ok((kdtree_vk::bench::terrain(n), None));
    }
    if s == "default" {
        return Ok((scene::default_scene::mesh(), Some(scene::default_scene::camera())));
    }
    Ok((scene::load(Path::new(s))?, None))
}

/// Whether `verify` takes the scene as a two-level one (instances:N[:M], glTF).
fn is_two_level_name(s: &str) -> bool {
    let l = s.to_ascii_lowercase();
    s.starts_with("instances:") || l.ends_with(".gltf") || l.ends_with(".glb")
}

/// `instances:N[:M]`: N instances of M generated meshes (10 by default), `scene::instanced::scatter`;
/// `instances:N:A.obj,B.obj.gz,...`: N instances of those meshes, each scaled to the same size
/// (`scatter_meshes`; a file named twice is picked twice as often).
fn load_instanced(s: &str) -> Result<scene::InstancedScene> {
    let rest = s.strip_prefix("instances:").unwrap_or(s);
    let (count, list) = rest.split_once(':').unwrap_or((rest, "10"));
    let n: usize = count.parse().with_context(|| format!("instances:N[:M] needs a count, got '{s}'"))?;
    if n == 0 || n > 1 << 24 {
        bail!("instances:N[:M] needs 1 <= N <= 2^24, got '{s}'");
    }
    if let Ok(m) = list.parse::<usize>() {
        if m == 0 || m > 1000 {
            bail!("instances:N:M needs 1 <= M <= 1000 generated meshes, got '{s}'");
        }
        return Ok(scene::instanced::scatter(n, m));
    }
    let (mut files, mut picks): (Vec<&str>, Vec<u32>) = (Vec::new(), Vec::new());
    for f in list.split(',') {
        if f.is_empty() {
            bail!("instances:N:FILES needs comma-separated mesh files or a mesh count, got '{s}'");
        }
        let k = files.iter().position(|g| *g == f).unwrap_or_else(|| {
            files.push(f);
            files.len() - 1
        });
        picks.push(k as u32);
    }
    let meshes: Vec<Mesh> = files.iter().map(|f| scene::load(Path::new(f))).collect::<Result<_, _>>()?;
    let mut sc = scene::instanced::scatter_meshes(n, meshes, &picks, 0x5EED ^ n as u64);
    let names: Vec<String> =
        files.iter().map(|f| Path::new(f).file_name().map_or(f.to_string(), |x| x.to_string_lossy().into())).collect();
    sc.name = format!("instances:{n}:{}", names.join(","));
    Ok(sc)
}

/// A scene's name in benchmark rows: file names without their directories.
fn short_name(s: &str) -> String {
    let base = |p: &str| Path::new(p).file_name().map_or(p.to_string(), |f| f.to_string_lossy().into_owned());
    match s.strip_prefix("instances:").and_then(|r| r.split_once(':')) {
        Some((n, list)) => format!("instances:{n}:{}", list.split(',').map(base).collect::<Vec<_>>().join(",")),
        None => base(s),
    }
}

/// The scene as a two-level one where it is one: `instances:N[:M]`, a glTF file, or an OBJ whose
/// materials give colours (one instance of it); None for the rest.
fn load_two_level(s: &str) -> Result<Loaded> {
    if s.starts_with("instances:") {
        return Ok(Loaded::Two(load_instanced(s)?));
    }
    let lower = s.to_ascii_lowercase();
    if lower.ends_with(".gltf") || lower.ends_with(".glb") {
        return Ok(Loaded::Two(scene::gltf::load_gltf(Path::new(s))?));
    }
    if lower.ends_with(".obj") || lower.ends_with(".obj.gz") {
        let (mesh, colors) = scene::load_obj_colors(Path::new(s))?;
        mesh.validate()?;
        if colors.is_empty() {
            return Ok(Loaded::One(mesh));
        }
        return Ok(Loaded::Two(scene::InstancedScene {
            name: mesh.name.clone(),
            instances: vec![scene::Instance::new(0, glam::Affine3A::IDENTITY)],
            meshes: vec![mesh],
            colors: vec![colors],
        }));
    }
    Ok(Loaded::Neither)
}

/// What `load_two_level` found: a two-level scene, an OBJ without colours (read once, for the
/// one-level path), or a scene of another kind (`load_scene`'s).
enum Loaded {
    Two(scene::InstancedScene),
    One(Mesh),
    Neither,
}

impl Loaded {
    fn two_level(self, name: &str) -> Result<scene::InstancedScene> {
        match self {
            Loaded::Two(sc) => Ok(sc),
            _ => bail!("{name} is not a two-level scene"),
        }
    }
}

/// A mesh of two points spanning the scene's bounds (what the camera framing and the light take).
fn bounds_mesh(sc: &scene::InstancedScene) -> Mesh {
    let b = sc.bounds();
    Mesh { name: sc.name.clone(), positions: vec![b.min.to_array(), b.max.to_array()], indices: vec![[0, 1, 1]] }
}

/// The render's trace line (both render paths).
fn print_trace(img: &kdtree_vk::render::RenderOutput) {
    println!(
        "trace      {:.2} ms primary + {:.2} ms shadow ({}x{}, {} + {} rays), {:.1} Mrays/s",
        img.primary_ms,
        img.shadow_ms,
        img.width,
        img.height,
        img.primary_rays,
        img.shadow_rays,
        img.mrays_per_s()
    );
}

fn render_instanced_cmd(
    device: Option<usize>,
    sc: &scene::InstancedScene,
    out: &Path,
    view: &View,
    builder: Builder,
) -> Result<()> {
    sc.validate()?;
    let (w, h) = (view.width.unwrap_or(1280), view.height.unwrap_or(720));
    let frame = bounds_mesh(sc);
    let cam = camera(view, &frame, None, w, h);
    cam.validate()?;
    let tmp = prepare_output(out)?;
    let res = (|| -> Result<()> {
        let g = gpu(device)?;
        let mut s = kdtree_vk::render::instanced::GpuInstancedScene::new(&g, sc, builder.into())?;
        let img = s.render(&g, &cam, kdtree_vk::render::default_light(&frame), w, h)?;
        img.save_png(&tmp)?;
        std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
        println!("device     {}", g.device_name());
        println!(
            "scene      {} ({} instances of {} meshes, {} instanced triangles{})",
            sc.name,
            sc.instances.len(),
            sc.meshes.len(),
            sc.instanced_triangles(),
            if s.has_colors { ", base colours" } else { "" }
        );
        println!(
            "build      {:.2} ms mesh trees ({} builder), {:.3} ms top level",
            s.mesh_build_ms,
            Into::<BuilderKind>::into(builder).name(),
            s.top_build_ms
        );
        print_trace(&img);
        println!("wrote      {}", out.display());
        Ok(())
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// `animate` of a two-level scene: every instance turns about its own centre and bobs, a little
/// more each frame; the instances are written, the top level rebuilt (its GPU ms reported apart)
/// and the frame cast, while the mesh trees stay as built.
fn animate_instanced_cmd(
    device: Option<usize>,
    name: &str,
    frames: u32,
    (w, h): (u32, u32),
    out_dir: Option<&Path>,
    as_json: bool,
) -> Result<i32> {
    if frames == 0 {
        bail!("--frames must be at least 1");
    }
    if let Some(d) = out_dir {
        std::fs::create_dir_all(d).with_context(|| format!("--out-dir {}", d.display()))?;
    }
    let rest = load_two_level(name)?.two_level(name)?;
    rest.validate()?;
    let frame_mesh = bounds_mesh(&rest);
    let b = frame_mesh.bounds();
    let grown = scene::Aabb { min: b.min - b.extent() * 0.15, max: b.max + b.extent() * 0.15 };
    let cam = Camera::frame(&grown, 45.0, w as f32 / h as f32);
    let light = kdtree_vk::render::default_light(&frame_mesh);
    let g = gpu(device)?;
    let mut s = kdtree_vk::render::instanced::GpuInstancedScene::new(&g, &rest, BuilderKind::Gpu)?;
    let bob = b.extent().max_element() * 0.01;
    let (mut top, mut trace) = (Vec::new(), Vec::new());
    let mut moved = rest.clone();
    for f in 0..frames {
        for (i, (m, r)) in moved.instances.iter_mut().zip(&rest.instances).enumerate() {
            let a = 0.05 * f as f32 + 0.37 * (i % 17) as f32;
            let c = glam::Vec3::from(r.transform.translation);
            let spin = glam::Affine3A::from_rotation_translation(
                glam::Quat::from_rotation_y(a),
                c + glam::Vec3::Y * bob * a.sin(),
            ) * glam::Affine3A::from_translation(-c);
            m.transform = spin * r.transform;
        }
        // the instances copied, the top level rebuilt and the frame cast in one submission
        let img = s.frame(&g, &moved, &cam, light, (w, h), out_dir.is_some())?;
        if let Some(d) = out_dir {
            img.save_png(&d.join(format!("frame_{f:04}.png")))?;
        }
        if !as_json {
            println!(
                "frame {f:4}: top level {:.3} ms, trace {:.3} ms (primary {:.3}, shadow {:.3}), total {:.3} ms",
                s.top_build_ms,
                img.total_ms,
                img.primary_ms,
                img.shadow_ms,
                s.top_build_ms + img.total_ms
            );
        }
        top.push(s.top_build_ms);
        trace.push(img.total_ms);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let (tm, rm) = (median(&mut top), median(&mut trace));
    if as_json {
        println!(
            "{}",
            json!({"scene": name, "device": g.device_name(), "frames": frames, "width": w, "height": h,
                   "instances": rest.instances.len(), "meshes": rest.meshes.len(),
                   "mesh_build_ms": s.mesh_build_ms, "top_build_ms_median": tm, "trace_ms_median": rm})
        );
    } else {
        println!(
            "{} frames of {} instances of {} meshes: mesh trees built once in {:.2} ms; \
             per frame (median) top level {:.3} ms, trace {:.3} ms",
            frames,
            rest.instances.len(),
            rest.meshes.len(),
            s.mesh_build_ms,
            tm,
            rm
        );
    }
    Ok(0)
}

/// `verify` of a two-level scene: every primary ray through the top level and the mesh trees,
/// against the f64 brute force over every instance.
fn verify_instanced_cmd(device: Option<usize>, name: &str, view: &View, builder: Builder, json: bool) -> Result<i32> {
    let sc = load_two_level(name)?.two_level(name)?;
    sc.validate()?;
    let (w, h) = (view.width.unwrap_or(256), view.height.unwrap_or(256));
    let frame_mesh = bounds_mesh(&sc);
    let cam = camera(view, &frame_mesh, None, w, h);
    cam.validate()?;
    let g = gpu(device)?;
    let s = kdtree_vk::render::instanced::GpuInstancedScene::new(&g, &sc, builder.into())?;
    let (rays, _) = kdtree_vk::render::camera_rays(&cam, w, h);
    let (hits, trace_ms) = s.trace(&g, &rays, 0, u32::MAX)?;
    let truth = kdtree_vk::render::reference::closest_hits_instanced(&sc, &rays, 0, u32::MAX);
    let v = kdtree_vk::render::instanced::compare_instanced(&hits, &truth, false);
    let rep = &v.report;
    if json {
        println!(
            "{}",
            json!({"scene": name, "device": g.device_name(), "builder": Into::<BuilderKind>::into(builder).name(),
                   "meshes": sc.meshes.len(), "instances": sc.instances.len(),
                   "instanced_triangles": sc.instanced_triangles(), "width": w, "height": h,
                   "rays": rep.rays, "hits": rep.hits, "mismatches": rep.mismatches,
                   "other_instance": v.other_instance, "max_rel_t_error": rep.max_rel_t_error,
                   "top_build_ms": s.top_build_ms, "trace_ms": trace_ms, "examples": rep.examples})
        );
    } else {
        println!(
            "scene      {name} ({} instances of {} meshes, {} instanced triangles)",
            sc.instances.len(),
            sc.meshes.len(),
            sc.instanced_triangles()
        );
        println!("device     {}", g.device_name());
        println!(
            "rays       {} ({w}x{h})\nhits       {}\nmismatches {}\nmax rel t error {:.3e}\ntop level  {:.3} ms",
            rep.rays, rep.hits, rep.mismatches, rep.max_rel_t_error, s.top_build_ms
        );
        for e in &rep.examples {
            println!("  ray {}: gpu prim {} t {} | reference prim {} t {}", e.0, e.1, e.2, e.3, e.4);
        }
    }
    Ok(if rep.mismatches == 0 { 0 } else { 1 })
}

fn camera(view: &View, mesh: &Mesh, preset: Option<Camera>, w: u32, h: u32) -> Camera {
    let fov = view.fov.unwrap_or(45.0);
    let mut c = match (preset, view.eye.is_none() && view.target.is_none()) {
        (Some(p), true) => p,
        _ => Camera::frame(&mesh.bounds(), fov, w as f32 / h as f32),
    };
    if let Some(e) = view.eye {
        c.eye = e;
    }
    if let Some(t) = view.target {
        c.target = t;
    }
    if let Some(u) = view.up {
        c.up = u;
    }
    if view.fov.is_some() {
        c.fov_deg = fov;
    }
    c
}

/// Fails before any work if `out` cannot be written; the image goes to a temporary file first and
/// is renamed over `out` only when complete.
fn prepare_output(out: &Path) -> Result<PathBuf> {
    if out.is_dir() {
        bail!("--out {} is a directory", out.display());
    }
    let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        bail!("--out {}: directory {} does not exist", out.display(), dir.display());
    }
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        out.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
        std::process::id()
    ));
    std::fs::File::create(&tmp)
        .with_context(|| format!("--out {}: cannot write in {}", out.display(), dir.display()))?;
    Ok(tmp)
}

fn gpu(device: Option<usize>) -> Result<Gpu> {
    Ok(Gpu::new(device.map(DeviceSelect::Index).unwrap_or_default())?)
}

fn run() -> Result<i32> {
    let cli = Cli::parse();
    match cli.cmd {
        None => {
            let out = PathBuf::from("kdtree.png");
            let view = View { width: None, height: None, eye: None, target: None, up: None, fov: None };
            render_cmd(cli.device, "default", &out, &view, Builder::Gpu, None)?;
            Ok(0)
        }
        Some(Cmd::Render { scene, out, view, builder, hits_out }) => {
            render_cmd(cli.device, &scene, &out, &view, builder, hits_out.as_deref())?;
            Ok(0)
        }
        Some(Cmd::Verify { scene, view, builder, json }) if is_two_level_name(&scene) => {
            verify_instanced_cmd(cli.device, &scene, &view, builder, json)
        }
        Some(Cmd::Verify { scene, view, builder, json }) => {
            let (mesh, preset) = load_scene(&scene)?;
            let (w, h) = (view.width.unwrap_or(256), view.height.unwrap_or(256));
            let cam = camera(&view, &mesh, preset, w, h);
            cam.validate()?;
            let g = gpu(cli.device)?;
            let built = g.build(&mesh, builder.into())?;
            let rep = g.verify(&mesh, &built, &cam, w, h)?;
            if json {
                println!(
                    "{}",
                    json!({"scene": scene, "device": g.device_name(), "builder": built.builder.name(),
                           "width": w, "height": h, "rays": rep.rays, "hits": rep.hits,
                           "mismatches": rep.mismatches, "max_rel_t_error": rep.max_rel_t_error,
                           "examples": rep.examples})
                );
            } else {
                println!("scene      {scene}\ndevice     {}\nbuilder    {}", g.device_name(), built.builder.name());
                println!(
                    "rays       {} ({w}x{h})\nhits       {}\nmismatches {}\nmax rel t error {:.3e}",
                    rep.rays, rep.hits, rep.mismatches, rep.max_rel_t_error
                );
                for e in &rep.examples {
                    println!("  ray {}: gpu prim {} t {} | reference prim {} t {}", e.0, e.1, e.2, e.3, e.4);
                }
            }
            Ok(if rep.mismatches == 0 { 0 } else { 1 })
        }
        Some(Cmd::Stats { scene, builder, json, warmup, config, rebuild }) => {
            let c = kdtree_vk::bench::parse_config(&config).map_err(kdtree_vk::Error::Invalid)?;
            let (mesh, _) = load_scene(&scene)?;
            if c.tuning_knobs.iter().any(|k| k == "st-clock") {
                // (read when the device is opened: the subtree pass's stage clock needs VK_KHR_shader_clock)
                std::env::set_var("KDTREE_SHADER_CLOCK", "1");
            }
            let g = gpu(cli.device)?;
            let mut expert = c.expert(&g.ctx);
            // (the per-phase and per-level times are what `stats` is for: a timestamp after each
            // pass unless the configuration says `coarse-ts`)
            expert.tuning.phase_timestamps |= !c.tuning_knobs.iter().any(|k| k == "coarse-ts");
            let rebuild = rebuild && matches!(builder, Builder::Gpu);
            // (with --rebuild, each build after the first from the one before it)
            let build = |last: &Option<kdtree_vk::Built>| match (last, rebuild) {
                (Some(p), true) => g.rebuild_expert(&mesh, &c.build, &expert, p),
                _ => g.build_expert(&mesh, builder.into(), &c.build, &expert),
            };
            let mut last = None;
            for _ in 0..if rebuild { warmup.max(1) } else { warmup } {
                last = Some(build(&last)?);
            }
            let built = build(&last)?;
            let s = built.tree()?.stats();
            let costs = Default::default();
            let sah = kdtree::sah::tree_cost(built.tree()?, &costs);
            // the GPU tree's quality is judged against the CPU reference builder's
            let cpu_sah = match built.builder {
                BuilderKind::Cpu => sah,
                BuilderKind::Gpu => kdtree::sah::tree_cost(g.build(&mesh, BuilderKind::Cpu)?.tree()?, &costs),
            };
            let tris = mesh.triangle_count() as f64;
            if json {
                let mut v = json!({"scene": scene, "device": g.device_name(), "builder": built.builder.name(),
                       "triangles": mesh.triangle_count(), "nodes": s.nodes, "leaves": s.leaves,
                       "empty_leaves": s.empty_leaves, "max_depth": s.max_depth,
                       "leaf_refs": s.leaf_refs, "refs_per_triangle": s.leaf_refs as f64 / tris,
                       "sah_cost": sah, "cpu_sah_cost": cpu_sah, "sah_ratio": sah / cpu_sah,
                       "build_ms": built.build_ms, "digest": format!("{:016x}", built.tree()?.digest())});
                if let Some(info) = &built.gpu {
                    v["levels"] = json!(info.levels);
                    v["phases_ms"] = json!(info.phases);
                    v["level_stats"] = json!(info.level_stats);
                    v["gpu_memory_bytes"] = json!(info.peak_bytes);
                    v["retries"] = json!(info.retries);
                    v["continuations"] = json!(info.continuations);
                    v["addressed"] = json!(info.addressed);
                    v["subtree_clock"] = json!(info.subtree_clock);
                }
                println!("{v}");
            } else {
                println!(
                    "scene       {scene}\ndevice      {}\nbuilder     {}\ntriangles   {}",
                    g.device_name(),
                    built.builder.name(),
                    mesh.triangle_count()
                );
                println!(
                    "nodes       {}\nleaves      {} ({} empty)\nmax depth   {}\nleaf refs   {} ({:.2} per triangle)",
                    s.nodes,
                    s.leaves,
                    s.empty_leaves,
                    s.max_depth,
                    s.leaf_refs,
                    s.leaf_refs as f64 / tris
                );
                println!("SAH cost    {sah:.3} (CPU reference {cpu_sah:.3}, ratio {:.4})", sah / cpu_sah);
                println!(
                    "digest      {:016x} (the same tree node for node gives the same digest)",
                    built.tree()?.digest()
                );
                println!(
                    "build       {:.3} ms{}",
                    built.build_ms,
                    if built.builder == BuilderKind::Gpu { " (GPU timestamps)" } else { " (wall)" }
                );
                if let Some(info) = &built.gpu {
                    let p = &info.phases;
                    let ph = &p.phases;
                    println!(
                        "  phases    bounds {:.3}  bin {:.3}  split {:.3}  classify {:.3}  scan {:.3}  scatter {:.3}  \
                         subtree {:.3} ms (count {:.3}, place {:.3})",
                        ph.bounds_ms,
                        ph.bin_ms,
                        ph.split_ms,
                        ph.classify_ms,
                        ph.scan_ms,
                        ph.scatter_ms,
                        ph.subtree_ms,
                        ph.subtree_count_ms,
                        ph.subtree_place_ms
                    );
                    println!(
                        "  levels    {}   GPU memory {:.1} MiB{}{}{}",
                        info.levels,
                        info.peak_bytes as f64 / (1 << 20) as f64,
                        if info.addressed { ", arrays through buffer device addresses" } else { "" },
                        if info.retries > 0 {
                            format!(", {} re-runs after overflows", info.retries)
                        } else {
                            String::new()
                        },
                        if info.continuations > 0 {
                            format!(", continued {} times", info.continuations)
                        } else {
                            String::new()
                        }
                    );
                    let c = &info.subtree_clock;
                    if c[6] > 0 {
                        println!(
                            "  st-clock  cycles from a counting workgroup's start (the most of {}): root loaded {}, \
                             masks {}, built {} ({} frontier levels), kept {}; the last workgroup's fold {} (its \
                             build {}); a frontier level's steps summed: sweep {}, offer {}, decisions {}, writes {}",
                            c[6], c[0], c[1], c[2], c[5], c[3], c[4], c[7], c[8], c[9], c[10], c[11]
                        );
                    }
                    // levels recorded past the last one with nodes still run their (empty) dispatches
                    let listed: f64 = p.levels.iter().map(|t| t.iter().sum::<f64>()).sum();
                    let all = p.phases.bin_ms
                        + p.phases.split_ms
                        + p.phases.classify_ms
                        + p.phases.scan_ms
                        + p.phases.scatter_ms;
                    println!(
                        "  empty     {} recorded levels without nodes: {:.3} ms",
                        p.recorded_levels.saturating_sub(p.levels.len() as u32),
                        all - listed
                    );
                    for (d, (l, t)) in info.level_stats.iter().zip(&p.levels).enumerate() {
                        println!(
                            "    level {d:2}: {:7} nodes {:8} refs {:7} leaves {:6} large {:6} group {:6} mid {:6} \
                             subtree | bin {:.3} split {:.3} classify {:.3} scan {:.3} scatter {:.3} ms",
                            l[0], l[1], l[2], l[3], l[4], l[5], l[6], t[0], t[1], t[2], t[3], t[4]
                        );
                    }
                }
            }
            Ok(0)
        }
        Some(Cmd::Bench {
            scenes,
            repeat,
            warmup,
            width,
            height,
            verify_size,
            no_cpu,
            configs,
            no_anchors,
            no_clock_warmup,
            csv,
            json: json_out,
            plot,
        }) => {
            for c in &configs {
                kdtree_vk::bench::parse_config(c).map_err(anyhow::Error::msg)?;
            }
            let all_shared = scenes.is_empty();
            let scenes = if all_shared {
                let dir = Path::new("../shared/scenes");
                let mut v: Vec<String> = std::fs::read_dir(dir)
                    .with_context(|| format!("no scenes given and {} cannot be read", dir.display()))?
                    .filter_map(|e| e.ok().map(|e| e.path().display().to_string()))
                    .filter(|p| p.ends_with(".obj.gz") || p.ends_with(".obj"))
                    .collect();
                v.sort();
                v.push("default".into());
                v
            } else {
                scenes
            };
            let g = gpu(cli.device)?;
            let o = kdtree_vk::bench::BenchOptions {
                repeat,
                warmup,
                width,
                height,
                verify_size,
                cpu: !no_cpu,
                configs,
                anchors: !no_anchors,
                clock_warmup: !no_clock_warmup,
            };
            let mut rows = Vec::new();
            // a progress bar on a terminal; plain lines in a log
            let steps = (if o.cpu { 2 } else { 0 }
                + 2 * o.configs.len()
                + if o.anchors && g.ctx.ray_tracing_supported() { 2 } else { 0 })
                * scenes.len();
            let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
            let bar = if tty { indicatif::ProgressBar::new(steps as u64) } else { indicatif::ProgressBar::hidden() };
            bar.set_style(
                indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            let no_view = View { width: None, height: None, eye: None, target: None, up: None, fov: None };
            if let Some(mib) = std::env::var("KDTREE_PREWARM_MB").ok().and_then(|v| v.parse().ok()) {
                kdtree_vk::bench::prewarm(&g.ctx, mib)?;
            }
            // (one clock probe for every scene: bench::bench_clock)
            let mut clock = kdtree_vk::bench::bench_clock(&g, &o)?;
            let t0 = std::time::Instant::now();
            for s in &scenes {
                let short = short_name(s);
                let mut first = true;
                let progress = |what: &str| {
                    if !std::mem::take(&mut first) {
                        bar.inc(1);
                    }
                    bar.set_message(format!("{short}: {what}"));
                    if !tty {
                        // (the seconds since the first scene: to line a log up with the GPU's clocks)
                        eprintln!("[bench +{:.1} s] {short}: {what}", t0.elapsed().as_secs_f64());
                    }
                };
                let r = if is_two_level_name(s) {
                    // instances over per-mesh trees, against the driver's TLAS + BLAS
                    let sc = load_two_level(s)?.two_level(s)?;
                    let frame = bounds_mesh(&sc);
                    let cam = camera(&no_view, &frame, None, width, height);
                    let light = kdtree_vk::render::default_light(&frame);
                    kdtree_vk::bench::instanced::bench_instanced(
                        &g,
                        &short,
                        &sc,
                        &cam,
                        light,
                        &o,
                        clock.as_mut(),
                        progress,
                    )
                } else {
                    let (mesh, preset) = load_scene(s)?;
                    let cam = camera(&no_view, &mesh, preset, width, height);
                    kdtree_vk::bench::bench_scene(&g, &short, &mesh, &cam, &o, clock.as_mut(), progress)
                };
                bar.inc(1);
                let r = match r {
                    // with no scenes named, the shared scenes that fit the device: skip the others
                    Err(kdtree_vk::Error::TooLarge(why)) if all_shared => {
                        bar.suspend(|| eprintln!("[bench] skipping {short}: {why}"));
                        continue;
                    }
                    other => other.with_context(|| format!("benchmarking {s}"))?,
                };
                rows.extend(r);
            }
            bar.finish_and_clear();
            println!(
                "device: {}  ({}x{}, {} repeats after {} warm-up)\n",
                g.device_name(),
                width,
                height,
                repeat,
                warmup
            );
            println!("{}", kdtree_vk::bench::table(&rows));
            if let Some(p) = json_out {
                std::fs::write(&p, serde_json::to_string_pretty(&rows)?)
                    .with_context(|| format!("writing {}", p.display()))?;
            }
            if let Some(p) = csv {
                std::fs::write(&p, kdtree_vk::bench::csv(&rows)).with_context(|| format!("writing {}", p.display()))?;
            }
            if let Some(p) = plot {
                kdtree_vk::bench::plot::plot(&rows, &p)?;
            }
            // the exit status is ours: the driver's BVH rows report their mismatches (a diffuse ray
            // starts just off a surface, where its pipeline may take a hit the shared tmin rule
            // excludes) without failing the run
            let count = |r: &&kdtree_vk::bench::BenchRow| r.mismatches + r.shadow_mismatches + r.diffuse_mismatches;
            let (driver, ours): (Vec<_>, Vec<_>) = rows.iter().partition(|r| r.is_driver());
            let driver_bad: u64 = driver.iter().map(count).sum();
            if driver_bad > 0 {
                eprintln!("note: the driver's BVH rows traced {driver_bad} sampled rays unlike the f64 brute force");
            }
            let bad: u64 = ours.iter().map(count).sum();
            Ok(if bad == 0 { 0 } else { 1 })
        }
        Some(Cmd::Animate { scene, frames, width, height, out_dir, json: as_json, config })
            if is_two_level_name(&scene) =>
        {
            if config != "balanced" {
                bail!("--config {config}: a two-level scene animates with the meshes' default preset (balanced) only");
            }
            animate_instanced_cmd(cli.device, &scene, frames, (width, height), out_dir.as_deref(), as_json)
        }
        Some(Cmd::Animate { scene, frames, width, height, out_dir, json: as_json, config }) => {
            if frames == 0 {
                bail!("--frames must be at least 1");
            }
            let c = kdtree_vk::bench::parse_config(&config).map_err(anyhow::Error::msg)?;
            if c.render != Default::default() {
                bail!("--config {config}: animate takes the builder's knobs only (no trace=)");
            }
            if let Some(d) = &out_dir {
                std::fs::create_dir_all(d).with_context(|| format!("--out-dir {}", d.display()))?;
            }
            let (mesh, preset) = load_scene(&scene)?;
            let g = gpu(cli.device)?;
            let b = mesh.bounds();
            // frame the whole swing: the twist can move points out to the bounding cylinder
            let r = (b.extent().x.max(b.extent().z)) * 0.75;
            let framed = scene::Aabb {
                min: b.center() - glam::Vec3::new(r, b.extent().y * 0.5, r),
                max: b.center() + glam::Vec3::new(r, b.extent().y * 0.5, r),
            };
            let cam = preset.unwrap_or_else(|| Camera::frame(&framed, 45.0, width as f32 / height as f32));
            let mut anim = kdtree_vk::animate::Animator::with_plan(&g, &mesh, width, height, &c.plan(&g.ctx))?;
            let bytes0 = anim.gpu_bytes();
            let mut times = Vec::new();
            // memory after frame 100 (or the last, if fewer) and after the last: a soak run checks
            // that neither the process nor the GPU allocations grow
            let sample = || (kdtree_vk::animate::process_rss_bytes().unwrap_or(0), g.ctx.memory_report());
            let mut at100 = None;
            for i in 0..frames {
                let (t, img) = anim.frame(&g, i, &cam, out_dir.is_some())?;
                if i == frames.min(100) - 1 {
                    at100 = Some(sample());
                }
                if let Some(d) = &out_dir {
                    img.save_png(&d.join(format!("frame_{i:04}.png")))?;
                }
                if !as_json {
                    println!(
                        "frame {i:4}: deform {:.3} build {:.3} trace {:.3} total {:.3} ms",
                        t.deform_ms, t.build_ms, t.trace_ms, t.total_ms
                    );
                }
                times.push(t);
            }
            let stat = |f: &dyn Fn(&kdtree_vk::animate::FrameTimes) -> f64| {
                let mut v: Vec<f64> = times.iter().map(f).collect();
                let worst = v.iter().copied().fold(0.0, f64::max);
                (kdtree_vk::bench::median(&mut v), worst)
            };
            let (rss100, mem100) = at100.unwrap_or_else(sample);
            let (rss_last, mem_last) = sample();
            let (bm, bw) = stat(&|t| t.build_ms);
            let (tm, tw) = stat(&|t| t.trace_ms);
            let (am, aw) = stat(&|t| t.total_ms);
            let continued = times.iter().filter(|t| t.continued).count();
            let redone = times.iter().filter(|t| t.redone).count();
            let v = json!({"scene": scene, "device": g.device_name(), "triangles": mesh.triangle_count(),
                           "config": config, "frames": frames, "width": width, "height": height,
                           "continued_frames": continued, "redone_frames": redone,
                           "build_ms_median": bm, "build_ms_worst": bw, "trace_ms_median": tm, "trace_ms_worst": tw,
                           "total_ms_median": am, "total_ms_worst": aw,
                           "gpu_bytes": anim.gpu_bytes(), "reallocated": anim.gpu_bytes() != bytes0,
                           "rss_bytes_frame100": rss100, "rss_bytes_last": rss_last,
                           "gpu_allocated_frame100": mem100.allocated_bytes,
                           "gpu_allocated_last": mem_last.allocated_bytes,
                           "gpu_reserved_frame100": mem100.reserved_bytes,
                           "gpu_reserved_last": mem_last.reserved_bytes});
            if as_json {
                println!("{v}");
            } else {
                println!(
                    "device {}  {} triangles  {frames} frames at {width}x{height}",
                    g.device_name(),
                    mesh.triangle_count()
                );
                println!("build  median {bm:.3} ms  worst {bw:.3} ms");
                println!("trace  median {tm:.3} ms  worst {tw:.3} ms (primary + shadow rays)");
                println!("total  median {am:.3} ms  worst {aw:.3} ms (deform + build + trace)");
                println!("continued {continued} of {frames} frames (a tree deeper than the levels recorded: {config})");
                println!("redone {redone} of {frames} frames (a level wider than the dispatch bounds: {config})");
                println!(
                    "memory after frame {} and {frames}: RSS {rss100} -> {rss_last} bytes, \
                     GPU buffers {} -> {} bytes, allocator blocks {} -> {} bytes",
                    frames.min(100),
                    mem100.allocated_bytes,
                    mem_last.allocated_bytes,
                    mem100.reserved_bytes,
                    mem_last.reserved_bytes
                );
            }
            Ok(0)
        }
        Some(Cmd::Plot { json: path, out }) => {
            let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
            let rows =
                kdtree_vk::bench::rows_from_json(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            kdtree_vk::bench::plot::plot(&rows, &out)?;
            println!("wrote {} ({} rows)", out.display(), rows.len());
            Ok(0)
        }
        Some(Cmd::KernelStats { json: as_json, config }) => {
            let c = kdtree_vk::bench::parse_config(&config).map_err(kdtree_vk::Error::Invalid)?;
            // (read when the device is opened: statistics are captured for its pipelines only)
            std::env::set_var("KDTREE_PIPELINE_STATS", "1");
            let g = gpu(cli.device)?;
            let mut all: Vec<(String, _)> =
                g.kernels.trace_statistics(&g.ctx)?.into_iter().map(|(k, st)| (k.to_string(), st)).collect();
            all.extend(g.kernels.build_statistics(&g.ctx, &c.plan(&g.ctx))?);
            if all.iter().all(|(_, st)| st.is_empty()) {
                bail!("{} reports no pipeline statistics (VK_KHR_pipeline_executable_properties)", g.device_name());
            }
            if as_json {
                let m: serde_json::Map<String, serde_json::Value> = all
                    .iter()
                    .map(|(k, st)| {
                        let o = st.iter().map(|(n, v)| (n.clone(), serde_json::Value::String(v.clone()))).collect();
                        (k.to_string(), serde_json::Value::Object(o))
                    })
                    .collect();
                println!("{}", serde_json::to_string_pretty(&m)?);
                return Ok(0);
            }
            println!("{}", g.device_name());
            for (k, st) in all {
                let list: Vec<String> = st.iter().map(|(n, v)| format!("{n} {v}")).collect();
                println!("{k}: {}", list.join(", "));
            }
            Ok(0)
        }
        Some(Cmd::Devices { json: as_json }) => {
            let list = kdtree_vk::vk::list_devices()?;
            if as_json {
                println!("{}", serde_json::to_string_pretty(&list)?);
                return Ok(0);
            }
            for d in list {
                let state = if d.usable { "usable" } else { "not usable" };
                println!("{}: {} [{}, Vulkan {}] {state}", d.index, d.name, d.kind, d.api_version);
                for u in &d.unmet {
                    println!("    unmet: {u}");
                }
            }
            Ok(0)
        }
    }
}

fn render_cmd(
    device: Option<usize>,
    scene_arg: &str,
    out: &Path,
    view: &View,
    builder: Builder,
    hits_out: Option<&Path>,
) -> Result<()> {
    // a two-level scene (an OBJ's colours among them) renders through the top level; --hits-out is
    // the one-level path's (an OBJ then renders without its colours)
    let lower = scene_arg.to_ascii_lowercase();
    let obj = lower.ends_with(".obj") || lower.ends_with(".obj.gz");
    let loaded = if hits_out.is_some() && obj { Loaded::Neither } else { load_two_level(scene_arg)? };
    let (mesh, preset) = match loaded {
        Loaded::Two(_) if hits_out.is_some() => {
            bail!("--hits-out writes one-level hits; {scene_arg} is a two-level scene")
        }
        Loaded::Two(sc) => return render_instanced_cmd(device, &sc, out, view, builder),
        Loaded::One(mesh) => (mesh, None),
        Loaded::Neither => load_scene(scene_arg)?,
    };
    let (w, h) = (view.width.unwrap_or(1280), view.height.unwrap_or(720));
    let cam = camera(view, &mesh, preset, w, h);
    cam.validate()?;
    let tmp = prepare_output(out)?;
    let res = (|| -> Result<()> {
        let g = gpu(device)?;
        let built = g.build(&mesh, builder.into())?;
        let img = g.render(&mesh, &built, &cam, w, h)?;
        img.save_png(&tmp)?;
        std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
        if let Some(h) = hits_out {
            let raw: Vec<u8> =
                img.hits.iter().flat_map(|h| h.t.to_le_bytes().into_iter().chain(h.prim.to_le_bytes())).collect();
            std::fs::write(h, raw).with_context(|| format!("writing {}", h.display()))?;
        }
        let s = built.tree()?.stats();
        println!("device     {}", g.device_name());
        println!("scene      {} ({} triangles)", mesh.name, mesh.triangle_count());
        println!(
            "tree       {} nodes, {} leaves, depth {}, {:.2} refs/triangle",
            s.nodes,
            s.leaves,
            s.max_depth,
            s.leaf_refs as f64 / mesh.triangle_count() as f64
        );
        println!("build      {:.2} ms ({} builder)", built.build_ms, built.builder.name());
        print_trace(&img);
        println!("wrote      {}", out.display());
        Ok(())
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

fn main() {
    match run() {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(2);
        }
    }
}
