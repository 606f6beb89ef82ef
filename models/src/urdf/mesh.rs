//! Vertices of STL (binary or ASCII) and Wavefront OBJ meshes, without extra crates.

use nalgebra::Vector3;
use std::path::Path;

/// Reads the vertices of a `.stl` or `.obj` file (m, mesh frame); other formats are an error.
pub fn read_vertices(path: &Path) -> Result<Vec<Vector3<f64>>, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let v = match ext.as_str() {
        "stl" => stl(&bytes)?,
        "obj" => obj(&String::from_utf8_lossy(&bytes))?,
        _ => {
            return Err(format!(
                "unsupported mesh format \"{ext}\" (only .stl and .obj meshes are read)"
            ));
        }
    };
    if v.is_empty() {
        return Err("the mesh has no vertices".into());
    }
    Ok(v)
}

fn stl(bytes: &[u8]) -> Result<Vec<Vector3<f64>>, String> {
    // binary: 80-byte header, u32 count, 50 bytes per triangle
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * count {
            let f = |o: usize| {
                f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
            };
            let mut out = Vec::with_capacity(3 * count);
            for t in 0..count {
                let base = 84 + 50 * t + 12;
                for k in 0..3 {
                    let o = base + 12 * k;
                    out.push(Vector3::new(f(o), f(o + 4), f(o + 8)));
                }
            }
            return Ok(out);
        }
    }
    // ascii: "vertex x y z" lines
    let text = String::from_utf8_lossy(bytes);
    if !text.trim_start().starts_with("solid") {
        return Err("neither a binary nor an ASCII STL file".into());
    }
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            out.push(three(it, i + 1)?);
        }
    }
    Ok(out)
}

fn obj(text: &str) -> Result<Vec<Vector3<f64>>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() == Some("v") {
            out.push(three(it, i + 1)?);
        }
    }
    Ok(out)
}

fn three<'a>(mut it: impl Iterator<Item = &'a str>, line: usize) -> Result<Vector3<f64>, String> {
    let mut c = [0.0; 3];
    for x in &mut c {
        *x = it
            .next()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| format!("line {line}: expected three numbers"))?;
    }
    Ok(Vector3::new(c[0], c[1], c[2]))
}
