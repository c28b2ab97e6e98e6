//! Shared pieces of the human reports and JSON outputs: number formatting, matrices as arrays of
//! rows, complex lists as `[re, im]` pairs, and atomic file writes.

use odsmc_lti::linalg::to_rows;
use odsmc_lti::{MatRef, c64};
use serde_json::{Value, json};
use std::io::Write;
use std::path::Path;

/// A matrix as a JSON array of rows (zero rows: `[]`; zero columns: a list of empty rows).
pub fn mat_json(m: MatRef<'_, f64>) -> Value {
    json!(to_rows(m))
}

/// Complex numbers as a JSON list of `[re, im]`.
pub fn complex_json(v: &[c64]) -> Value {
    Value::Array(v.iter().map(|z| json!([z.re, z.im])).collect())
}

/// A complex number for humans: `0.9`, `0.8018 ± 0.1032i` is written as two entries. An
/// imaginary part that would print as `±0.000000i` (a numerically split repeated real pole) is
/// left out, and so is the sign of a real part that prints as zero; the JSON keeps the exact
/// values.
pub fn fmt_c(z: c64) -> String {
    if format!("{:.6}", z.im.abs()) == "0.000000" {
        let re = format!("{:.6}", z.re);
        if re == "-0.000000" { "0.000000".into() } else { re }
    } else {
        format!("{:.6}{}{:.6}i", z.re, if z.im < 0.0 { "-" } else { "+" }, z.im.abs())
    }
}

/// A list of complex numbers with their moduli, one line: `{0.9 (|0.9|), …}`.
pub fn fmt_cs(v: &[c64]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter().map(|&z| fmt_c(z)).collect::<Vec<_>>().join(", ")
}

/// A matrix for humans, indented, 6 significant decimals.
pub fn fmt_mat(m: MatRef<'_, f64>, indent: usize) -> String {
    if m.nrows() == 0 || m.ncols() == 0 {
        return format!("{}[] ({}×{})", " ".repeat(indent), m.nrows(), m.ncols());
    }
    let cells: Vec<Vec<String>> =
        (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| format!("{:.6}", m[(i, j)])).collect()).collect();
    let w = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    cells
        .iter()
        .map(|row| {
            format!("{}[{}]", " ".repeat(indent), row.iter().map(|c| format!("{c:>w$}")).collect::<Vec<_>>().join("  "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Writes `contents` to `path` atomically: a temporary file in the same directory, flushed and
/// synced, then renamed over the target, so that a failure never leaves a half-written file.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    let file_name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}
