//! Wavefront OBJ (and gzip-compressed `.obj.gz`) through tobj. Only positions and faces matter;
//! polygons are triangulated by tobj, materials are ignored (a missing `.mtl` is fine).
//! Every failure is an `Error::Scene` naming the file and the problem.
use super::Mesh;
use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Loads an OBJ or .obj.gz file (not yet validated).
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::Scene(format!("cannot read {name}: {e}")))?;
    if meta.is_dir() {
        return Err(Error::Scene(format!("cannot read {name}: it is a directory, not an OBJ file")));
    }
    let raw = std::fs::read(path).map_err(|e| Error::Scene(format!("cannot read {name}: {e}")))?;
    let gz = path.to_string_lossy().ends_with(".gz") || raw.starts_with(&[0x1f, 0x8b]);
    let bytes = if gz {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(|e| Error::Scene(format!("cannot read {name}: broken or truncated gzip data ({e})")))?;
        out
    } else {
        raw
    };
    parse_obj(&name, &bytes)
}

/// Parses OBJ text already in memory; `name` is used in messages.
pub fn parse_obj(name: &str, bytes: &[u8]) -> Result<Mesh> {
    if bytes.is_empty() {
        return Err(Error::Scene(format!("{name}: the file is empty")));
    }
    if bytes.contains(&0) || std::str::from_utf8(bytes).is_err() {
        return Err(Error::Scene(format!("{name}: not an OBJ file (binary data, not text)")));
    }
    let (nv, nf) = check_faces(name, bytes)?;
    if nf == 0 {
        return Err(Error::Scene(if nv == 0 {
            format!("{name}: the mesh is empty (no vertices and no faces)")
        } else {
            format!("{name}: the mesh has {nv} vertices but no triangles (no 'f' lines with three or more vertices)")
        }));
    }
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let mut reader = std::io::BufReader::new(bytes);
    // tobj is not trusted with hostile input: a panic inside it becomes an error.
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
    }));
    let (models, _) = match res {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => return Err(Error::Scene(format!("{name}: not a valid OBJ file ({e})"))),
        Err(_) => return Err(Error::Scene(format!("{name}: not a valid OBJ file (the parser gave up)"))),
    };
    let mut mesh = Mesh { name: name.to_string(), ..Default::default() };
    for m in &models {
        let p = &m.mesh.positions;
        if p.len() % 3 != 0 || m.mesh.indices.len() % 3 != 0 {
            return Err(Error::Scene(format!("{name}: malformed mesh '{}'", m.name)));
        }
        let nv = p.len() / 3;
        let part = Mesh {
            name: String::new(),
            positions: p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            indices: m.mesh.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        if let Some(bad) = part.indices.iter().flatten().find(|&&i| i as usize >= nv) {
            return Err(Error::Scene(format!(
                "{name}: a face uses vertex index {} but there are only {nv} vertices",
                *bad as u64 + 1
            )));
        }
        mesh.append(&part);
    }
    Ok(mesh)
}

/// Checks what tobj would silently accept or mangle: face indices of zero, out of range (positive or
/// negative), non-numeric, and faces with fewer than three vertices. Reports the line.
fn check_faces(name: &str, bytes: &[u8]) -> Result<(usize, usize)> {
    let text = std::str::from_utf8(bytes).expect("checked utf-8");
    let total_v = text.lines().filter(|l| l.split_whitespace().next() == Some("v")).count() as i64;
    let mut nv: i64 = 0;
    let mut nf = 0usize;
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<_> = it.take(3).collect();
                if c.len() < 3 {
                    return Err(Error::Scene(format!("{name}:{}: vertex with fewer than three coordinates", ln + 1)));
                }
                for s in &c {
                    match s.parse::<f32>() {
                        Ok(v) if v.is_finite() => {}
                        Ok(_) => {
                            return Err(Error::Scene(format!(
                                "{name}:{}: vertex {} has a non-finite coordinate '{s}'",
                                ln + 1,
                                nv + 1
                            )))
                        }
                        Err(_) => {
                            return Err(Error::Scene(format!(
                                "{name}:{}: vertex {} has a coordinate that is not a number: '{s}'",
                                ln + 1,
                                nv + 1
                            )))
                        }
                    }
                }
                nv += 1;
            }
            Some("f") => {
                let mut count = 0;
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| Error::Scene(format!("{name}:{}: face vertex '{tok}' is not an index", ln + 1)))?;
                    if i == 0 {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index 0 is out of range (OBJ indices start at 1)",
                            ln + 1
                        )));
                    }
                    if i < 0 && nv + 1 + i < 1 {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index {i} is out of range (only {nv} vertices defined before it)",
                            ln + 1
                        )));
                    }
                    if i > total_v {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index {i} is out of range (the file has {total_v} vertices)",
                            ln + 1
                        )));
                    }
                    count += 1;
                }
                if count < 3 {
                    return Err(Error::Scene(format!(
                        "{name}:{}: face with {count} vertices (a face needs at least three)",
                        ln + 1
                    )));
                }
                nf += 1;
            }
            _ => {}
        }
    }
    Ok((nv as usize, nf))
}
