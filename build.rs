//! Compiles every `glsl/*.comp` (and the ray-tracing stages `*.rgen`, `*.rmiss`, `*.rchit`) to
//! SPIR-V with shaderc, ahead of time.
//!
//! `#include "x.glsl"` resolves from `glsl/`; each file read (entry points and includes) gets a
//! `cargo:rerun-if-changed`. A compile error fails the build and prints shaderc's message, which names
//! the file and line. The SPIR-V lands in `$OUT_DIR/<name>.spv` and is embedded with `include_bytes!`.
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

fn main() -> Result<()> {
    let glsl = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?).join("glsl");
    let out = PathBuf::from(std::env::var("OUT_DIR")?);
    println!("cargo:rerun-if-changed={}", glsl.display());

    let compiler = shaderc::Compiler::new().ok_or_else(|| anyhow!("shaderc: no compiler"))?;
    let examples = glsl.parent().unwrap().join("examples");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&glsl)
        .with_context(|| format!("reading {}", glsl.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    // the examples' own shaders (an engine's, including the shipped GLSL from glsl/)
    if let Ok(rd) = std::fs::read_dir(&examples) {
        println!("cargo:rerun-if-changed={}", examples.display());
        entries.extend(rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == "comp")));
    }
    entries.sort();
    for p in &entries {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    let mut failures = Vec::new();
    for path in entries.iter().filter(|p| p.extension().is_some_and(|e| ["comp", "rgen", "rmiss", "rchit"].contains(&e.to_str().unwrap_or("")))) {
        if let Err(e) = compile(&compiler, &glsl, path, &out) {
            failures.push(format!("{e:#}"));
        }
    }
    if !failures.is_empty() {
        return Err(anyhow!("shader compilation failed:\n{}", failures.join("\n")));
    }
    Ok(())
}

fn compile(compiler: &shaderc::Compiler, dir: &Path, path: &Path, out: &Path) -> Result<()> {
    let src = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut opts = shaderc::CompileOptions::new().ok_or_else(|| anyhow!("shaderc: no options"))?;
    opts.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
    opts.set_target_spirv(shaderc::SpirvVersion::V1_5);
    opts.set_optimization_level(shaderc::OptimizationLevel::Performance);
    opts.set_generate_debug_info();
    let dir = dir.to_path_buf();
    opts.set_include_callback(move |name, _ty, _from, _depth| {
        let p = dir.join(name);
        println!("cargo:rerun-if-changed={}", p.display());
        std::fs::read_to_string(&p)
            .map(|content| shaderc::ResolvedInclude { resolved_name: p.display().to_string(), content })
            .map_err(|e| format!("cannot include {}: {e}", p.display()))
    });
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let ext = path.extension().unwrap().to_string_lossy().to_string();
    let kind = match ext.as_str() {
        "rgen" => shaderc::ShaderKind::RayGeneration,
        "rmiss" => shaderc::ShaderKind::Miss,
        "rchit" => shaderc::ShaderKind::ClosestHit,
        _ => shaderc::ShaderKind::Compute,
    };
    let art = compiler
        .compile_into_spirv(&src, kind, &path.display().to_string(), "main", Some(&opts))
        .map_err(|e| anyhow!("{e}"))?;
    if art.get_num_warnings() > 0 {
        println!("cargo:warning={}: {}", name, art.get_warning_messages().replace('\n', " | "));
    }
    let stem = path.file_stem().unwrap().to_string_lossy();
    let file = if ext == "comp" { format!("{stem}.spv") } else { format!("{stem}_{ext}.spv") };
    std::fs::write(out.join(file), art.as_binary_u8())?;
    Ok(())
}
