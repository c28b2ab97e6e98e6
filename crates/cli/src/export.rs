//! Code export: a designed controller as a self-contained C99 module or a Rust module running on
//! `odsmc-runtime` (`odsmc export DESIGN.json --lang c|rust -o DIR [--name NAME]`).
//!
//! # Design file
//! The input is the JSON written by `odsmc design --json` (or `-o FILE`). Keys read:
//!
//! | key | required | meaning |
//! |---|---|---|
//! | `controller` | yes | the controller, layout of `odsmc_lti::ControllerJson`: `sample_time, order, A, B_y, B_r, C, D_y, D_r` (`x_c(k+1) = A x_c + B_y y_p + B_r r`, `u = C x_c + D_y y_p + D_r r`) |
//! | `name` | no | plant name (provenance) |
//! | `method` | no | design method, e.g. `"static"`, `"static-integral"`, `"dynamic"`, `"dynamic-integral"` (provenance) |
//! | `closed_loop_poles` | no | list of `[re, im]` (or plain numbers) (provenance) |
//! | `robustness` | no | `{ mu, rho1, normalisation, verified }` (provenance; ρ₁ = 1/√μ, errata 10) |
//! | `integrator_states` | no | list of indices into `x_c` that are integrator states `x_r` ((5.2.3)); default none |
//! | `saturation` | no | `{ u_min: [...], u_max: [...] }`, one entry per plant input; `null` (or an omitted list) = unbounded on that side; default: no saturation |
//! | `anti_windup` | no | `{ method, gain }`, `method` one of `"none"`, `"conditional"`, `"back-calculation"`, `"conditional+back-calculation"`; needs `saturation`; default none |
//! | `safe_output` | no | the output while a fault is latched (one entry per input); default `clamp(0, u_min, u_max)` |
//!
//! The provenance keys are read tolerantly (a value of an unexpected type is quoted as JSON in
//! the comments); the keys that change the generated code are checked strictly, and an error
//! names the key. Other keys are ignored.
//!
//! `anti_windup.gain` (back-calculation only) is either a number `g`, `0 < g < 2`, turned into
//! `K_aw = g · C_Iᵀ (C_I C_Iᵀ)⁻¹` on the integrator states `I` (so that one sample removes the
//! fraction `g` of the saturation excess; needs `integrator_states` with `C_I` of full row rank),
//! or a full `order × n_u` matrix `K_aw` (list of rows), used as given. Conditional integration
//! needs `integrator_states`. The semantics of saturation, both anti-windup schemes, the bumpless
//! reset and the latched fault state are those of `odsmc-runtime` (see its crate documentation);
//! the C module implements them operation for operation, so that C and the runtime agree bitwise.
//!
//! # Generated C (contract)
//! For `--name NAME` (default `odsmc`), `NAME.h` defines the integer constant macros `NAME_NX`,
//! `NAME_NY`, `NAME_NR`, `NAME_NU`, the complete struct type `NAME_state` (callers declare
//! `NAME_state s;`), and declares `void NAME_init(NAME_state *s)`,
//! `void NAME_step(NAME_state *s, const double *y, const double *r, double *u)` (u(k) from
//! y_p(k), r(k), then the state advances), `void NAME_clear_fault(NAME_state *s)` and
//! `int NAME_reset_bumpless(NAME_state *s, const double *y, const double *r, const double *u_now)`.
//! `NAME.c` holds the matrices as `static const double` arrays. No `malloc`, no library calls:
//! `<math.h>` is included only for the `isfinite` and `HUGE_VAL` macros, so no `-lm` is needed.
//!
//! # Generated Rust
//! `NAME.rs` holds the matrices as `f64` constants in `odsmc_runtime::Matrices` and
//! `config::<T>()` / `controller::<T>()` building an `odsmc_runtime::Controller` in `f32` or `f64`.

use faer::Mat;
use odsmc_lti::linalg;
use odsmc_lti::{Controller, ControllerJson, LtiError};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Errors of the export: a malformed design file, an invalid module name, or I/O.
///
/// Each message is complete in itself (it includes the underlying error's text), so the
/// underlying errors are deliberately not chained as `source()`: the CLI prints the cause chain
/// (`{:#}`), and a chained source would repeat its text in the same line.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The file is not JSON.
    #[error("design file is not valid JSON: {0}")]
    Json(serde_json::Error),
    /// A key has the wrong type or value.
    #[error("design key `{key}`: {reason}")]
    Key {
        /// JSON key path, e.g. `saturation.u_min[1]`.
        key: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The `controller` key does not describe a valid controller.
    #[error("design key `controller`: {0}")]
    Controller(LtiError),
    /// `--name` is not usable as a C (or Rust) identifier prefix.
    #[error("invalid module name `{name}`: {reason}")]
    Name {
        /// The rejected name.
        name: String,
        /// Why.
        reason: String,
    },
    /// Writing the output failed.
    #[error("writing {path}: {error}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The OS error.
        error: std::io::Error,
    },
}

impl From<serde_json::Error> for ExportError {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(e)
    }
}

fn key_err(key: impl Into<String>, reason: impl Into<String>) -> ExportError {
    ExportError::Key { key: key.into(), reason: reason.into() }
}

/// The language of the generated module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Lang {
    /// C99: `NAME.h` + `NAME.c`.
    C,
    /// Rust: `NAME.rs` using `odsmc-runtime`.
    Rust,
}

/// Where a design came from (read tolerantly; each field is what the design file said).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Provenance {
    /// Plant name (`name`).
    pub plant: Option<String>,
    /// Design method (`method`).
    pub method: Option<String>,
    /// Closed-loop poles (`closed_loop_poles`), as text.
    pub poles: Option<String>,
    /// μ (`robustness.mu`), as text.
    pub mu: Option<String>,
    /// ρ₁ (`robustness.rho1`), as text; if absent but μ is a positive number, `1/√μ` is shown
    /// and marked as computed.
    pub rho1: Option<String>,
    /// `robustness.normalisation`, as text.
    pub normalisation: Option<String>,
    /// `robustness.verified`, as text.
    pub verified: Option<String>,
}

/// Anti-windup of an exported design.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiWindup {
    /// Conditional integration on the integrator states.
    pub conditional: bool,
    /// Back-calculation gain `K_aw` (order × n_u), if any.
    pub back_calculation: Option<Mat<f64>>,
}

/// A validated design, ready for code generation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportDesign {
    /// The controller.
    pub controller: Controller,
    /// Provenance for the comments.
    pub provenance: Provenance,
    /// `integrator[k]`: `x_c[k]` is an integrator state.
    pub integrator: Vec<bool>,
    /// Saturation `(u_min, u_max)` with `±∞` for unbounded sides.
    pub saturation: Option<(Vec<f64>, Vec<f64>)>,
    /// Anti-windup (only with saturation).
    pub anti_windup: AntiWindup,
    /// Output while a fault is latched.
    pub safe_output: Vec<f64>,
    /// Bumpless-reset map `M = C_Sᵀ (C_S C_Sᵀ)⁻¹` (order × n_u, zero rows outside S) and the
    /// mask of S, if a reset can match any `u` (same rule as `odsmc-runtime`).
    pub reset: Option<(Mat<f64>, Vec<bool>)>,
}

/// A generated file: its name inside the output directory and its contents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GeneratedFile {
    /// File name (no directory).
    pub file_name: String,
    /// Full text.
    pub contents: String,
}

/// Parses and validates a design file (see the module documentation for the keys).
///
/// # Errors
/// [`ExportError::Json`] for invalid JSON, [`ExportError::Controller`] for an invalid controller,
/// [`ExportError::Key`] naming the offending key otherwise.
pub fn parse_design(text: &str) -> Result<ExportDesign, ExportError> {
    let v: Value = serde_json::from_str(text)?;
    let obj = v.as_object().ok_or_else(|| key_err("(top level)", "expected a JSON object"))?;
    let cj = obj.get("controller").ok_or_else(|| {
        key_err("controller", "missing (expected the output of `odsmc design --json` or `odsmc design -o FILE`)")
    })?;
    let cj: ControllerJson = serde_json::from_value(cj.clone()).map_err(|e| key_err("controller", e.to_string()))?;
    let controller = Controller::from_json(&cj).map_err(ExportError::Controller)?;
    let (q, nu) = (controller.order(), controller.nu());
    if nu == 0 {
        return Err(key_err("controller", "the controller drives no plant input (D_y has no rows)"));
    }
    let provenance = provenance(obj);

    let mut integrator = vec![false; q];
    if let Some(list) = obj.get("integrator_states").filter(|v| !v.is_null()) {
        let list = list.as_array().ok_or_else(|| key_err("integrator_states", "expected a list of state indices"))?;
        for (i, e) in list.iter().enumerate() {
            let key = format!("integrator_states[{i}]");
            let k = e.as_u64().ok_or_else(|| key_err(&key, format!("expected a state index, got {e}")))?;
            let k = usize::try_from(k).ok().filter(|&k| k < q).ok_or_else(|| {
                key_err(&key, format!("state index {k} out of range: the controller has {q} states (0..{q})"))
            })?;
            if integrator[k] {
                return Err(key_err(&key, format!("state {k} listed twice")));
            }
            integrator[k] = true;
        }
    }

    let saturation = match obj.get("saturation").filter(|v| !v.is_null()) {
        None => None,
        Some(s) => Some(parse_saturation(s, nu)?),
    };

    let mut anti_windup = AntiWindup { conditional: false, back_calculation: None };
    if let Some(aw) = obj.get("anti_windup").filter(|v| !v.is_null()) {
        let aw = aw.as_object().ok_or_else(|| key_err("anti_windup", "expected an object { method, gain }"))?;
        let method = aw
            .get("method")
            .and_then(Value::as_str)
            .ok_or_else(|| key_err("anti_windup.method", "missing or not a string"))?;
        let (cond, bc) = match method {
            "none" => (false, false),
            "conditional" => (true, false),
            "back-calculation" => (false, true),
            "conditional+back-calculation" => (true, true),
            other => {
                return Err(key_err(
                    "anti_windup.method",
                    format!(
                        "unknown method {other:?}; expected \"none\", \"conditional\", \"back-calculation\" or \"conditional+back-calculation\""
                    ),
                ));
            }
        };
        if (cond || bc) && saturation.is_none() {
            return Err(key_err(
                "anti_windup",
                "anti-windup needs `saturation` limits (without them u is never clipped)",
            ));
        }
        if cond && !integrator.iter().any(|&b| b) {
            return Err(key_err(
                "anti_windup.method",
                "conditional integration needs `integrator_states` (which states of x_c integrate r − y_p)",
            ));
        }
        anti_windup.conditional = cond;
        if bc {
            let gain = aw.get("gain").ok_or_else(|| {
                key_err("anti_windup.gain", "back-calculation needs a gain (a number 0 < g < 2 or an order×n_u matrix)")
            })?;
            anti_windup.back_calculation = Some(back_calculation_gain(gain, &controller, &integrator)?);
        } else if aw.get("gain").is_some_and(|g| !g.is_null()) {
            return Err(key_err(
                "anti_windup.gain",
                format!("a gain only applies to back-calculation, not to {method:?}"),
            ));
        }
    }

    let safe_output = match obj.get("safe_output").filter(|v| !v.is_null()) {
        None => {
            (0..nu).map(|i| saturation.as_ref().map_or(0.0, |(lo, hi)| 0.0f64.clamp(lo[i], hi[i]))).collect::<Vec<_>>()
        }
        Some(s) => {
            let list = s.as_array().ok_or_else(|| key_err("safe_output", "expected a list of numbers"))?;
            if list.len() != nu {
                return Err(key_err(
                    "safe_output",
                    format!("expected {nu} entries (one per plant input), got {}", list.len()),
                ));
            }
            let mut out = Vec::with_capacity(nu);
            for (i, e) in list.iter().enumerate() {
                let x = e.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                    key_err(format!("safe_output[{i}]"), format!("expected a finite number, got {e}"))
                })?;
                if let Some((lo, hi)) = &saturation
                    && !(lo[i]..=hi[i]).contains(&x)
                {
                    return Err(key_err(
                        format!("safe_output[{i}]"),
                        format!("{x} lies outside the saturation limits [{}, {}]", lo[i], hi[i]),
                    ));
                }
                out.push(x);
            }
            out
        }
    };

    let reset = reset_map(controller.c.as_ref(), &integrator);
    Ok(ExportDesign { controller, provenance, integrator, saturation, anti_windup, safe_output, reset })
}

fn parse_saturation(s: &Value, nu: usize) -> Result<(Vec<f64>, Vec<f64>), ExportError> {
    let s = s.as_object().ok_or_else(|| key_err("saturation", "expected an object { u_min: [...], u_max: [...] }"))?;
    if !s.contains_key("u_min") && !s.contains_key("u_max") {
        return Err(key_err("saturation", "needs `u_min` and/or `u_max` (one entry per plant input)"));
    }
    let side = |name: &str, unbounded: f64| -> Result<Vec<f64>, ExportError> {
        let key = format!("saturation.{name}");
        match s.get(name).filter(|v| !v.is_null()) {
            None => Ok(vec![unbounded; nu]),
            Some(list) => {
                let list = list.as_array().ok_or_else(|| key_err(&key, "expected a list (numbers or null)"))?;
                if list.len() != nu {
                    return Err(key_err(
                        &key,
                        format!("expected {nu} entries (one per plant input), got {}", list.len()),
                    ));
                }
                list.iter()
                    .enumerate()
                    .map(|(i, e)| match e {
                        Value::Null => Ok(unbounded),
                        _ => e.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                            key_err(
                                format!("{key}[{i}]"),
                                format!("expected a finite number or null (unbounded), got {e}"),
                            )
                        }),
                    })
                    .collect()
            }
        }
    };
    let (lo, hi) = (side("u_min", f64::NEG_INFINITY)?, side("u_max", f64::INFINITY)?);
    for i in 0..nu {
        if lo[i] > hi[i] {
            return Err(key_err(format!("saturation[{i}]"), format!("u_min = {} > u_max = {}", lo[i], hi[i])));
        }
    }
    Ok((lo, hi))
}

/// `C_Sᵀ (C_S C_Sᵀ)⁻¹` on the columns in `sel` (zero rows elsewhere), if `C_S` has full row rank.
fn min_norm_map(c: faer::MatRef<'_, f64>, sel: &[bool]) -> Option<Mat<f64>> {
    let cols: Vec<usize> = (0..c.ncols()).filter(|&k| sel[k]).collect();
    let nu = c.nrows();
    let cs = Mat::from_fn(nu, cols.len(), |i, j| c[(i, cols[j])]);
    if cols.len() < nu || linalg::rank(cs.as_ref(), None).ok()? < nu {
        return None;
    }
    let gram = &cs * cs.transpose();
    let ginv = linalg::inverse("C_S·C_Sᵀ", gram.as_ref(), "bumpless-reset map").ok()?;
    let ms = cs.transpose() * &ginv;
    let mut m = Mat::zeros(c.ncols(), nu);
    for (j, &k) in cols.iter().enumerate() {
        for i in 0..nu {
            m[(k, i)] = ms[(j, i)];
        }
    }
    linalg::check_finite("M", m.as_ref()).ok()?;
    Some(m)
}

/// The rule of `odsmc-runtime`: integrator states if any and `C_I` has full row rank, else all
/// states if `C` has, else none.
fn reset_map(c: faer::MatRef<'_, f64>, integrator: &[bool]) -> Option<(Mat<f64>, Vec<bool>)> {
    if integrator.iter().any(|&b| b)
        && let Some(m) = min_norm_map(c, integrator)
    {
        return Some((m, integrator.to_vec()));
    }
    let all = vec![true; c.ncols()];
    min_norm_map(c, &all).map(|m| (m, all))
}

fn back_calculation_gain(gain: &Value, k: &Controller, integrator: &[bool]) -> Result<Mat<f64>, ExportError> {
    let (q, nu) = (k.order(), k.nu());
    if let Some(g) = gain.as_f64() {
        if !(g > 0.0 && g < 2.0) {
            return Err(key_err(
                "anti_windup.gain",
                format!("scalar gain g = {g} outside (0, 2): the saturation excess decays like (1 − g)^k"),
            ));
        }
        if !integrator.iter().any(|&b| b) {
            return Err(key_err(
                "anti_windup.gain",
                "a scalar gain needs `integrator_states` (or give an order×n_u matrix)",
            ));
        }
        let m = min_norm_map(k.c.as_ref(), integrator).ok_or_else(|| {
            key_err(
                "anti_windup.gain",
                "a scalar gain needs C restricted to the integrator states to have full row rank n_u; give an order×n_u matrix instead",
            )
        })?;
        return Ok(m * faer::Scale(g));
    }
    let rows = gain
        .as_array()
        .ok_or_else(|| key_err("anti_windup.gain", "expected a number or an order×n_u matrix (list of rows)"))?;
    if rows.len() != q {
        return Err(key_err(
            "anti_windup.gain",
            format!("expected {q} rows (order × n_u = {q}×{nu}), got {}", rows.len()),
        ));
    }
    let mut out = Mat::zeros(q, nu);
    for (i, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .filter(|r| r.len() == nu)
            .ok_or_else(|| key_err(format!("anti_windup.gain[{i}]"), format!("expected a row of {nu} numbers")))?;
        for (j, e) in row.iter().enumerate() {
            out[(i, j)] = e.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                key_err(format!("anti_windup.gain[{i}][{j}]"), format!("expected a finite number, got {e}"))
            })?;
        }
    }
    Ok(out)
}

fn as_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn provenance(obj: &serde_json::Map<String, Value>) -> Provenance {
    let get = |k: &str| obj.get(k).filter(|v| !v.is_null());
    let poles = get("closed_loop_poles").map(|p| match p.as_array() {
        Some(list) => list
            .iter()
            .map(|e| match (e.as_f64(), e.as_array().map(Vec::as_slice)) {
                (Some(re), _) => lit(re),
                (None, Some([re, im])) if re.is_number() && im.is_number() => {
                    let (re, im) = (re.as_f64().unwrap_or(f64::NAN), im.as_f64().unwrap_or(f64::NAN));
                    if im == 0.0 {
                        lit(re)
                    } else if im > 0.0 {
                        format!("{}+{}i", lit(re), lit(im))
                    } else {
                        format!("{}{}i", lit(re), lit(im))
                    }
                }
                _ => e.to_string(),
            })
            .collect::<Vec<_>>()
            .join(", "),
        None => as_text(p),
    });
    let rob = get("robustness");
    let rget = |k: &str| rob.and_then(|r| r.get(k)).filter(|v| !v.is_null());
    let mu = rget("mu").map(as_text);
    let rho1 = rget("rho1").map(as_text).or_else(|| {
        rget("mu")
            .and_then(Value::as_f64)
            .filter(|m| *m > 0.0)
            .map(|m| format!("{} (computed as 1/sqrt(mu))", 1.0 / m.sqrt()))
    });
    Provenance {
        plant: get("name").map(as_text),
        method: get("method").map(as_text),
        poles,
        mu,
        rho1,
        normalisation: rget("normalisation").map(as_text),
        verified: rget("verified").map(as_text),
    }
}

const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
];

const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self",
    "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "abstract",
    "become", "box", "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try",
];

/// Checks that `name` is a C identifier that can prefix the generated identifiers: ASCII letters,
/// digits and `_`, starting with a letter, not a C99 keyword. A leading `_` is refused: every
/// generated name (`NAME_step`, `NAME_state`, the `static` tables) has file scope, and C99
/// §7.1.3 reserves all identifiers that begin with an underscore for file scope (and those
/// beginning with `__` or `_` and an upper-case letter everywhere). For Rust also not a Rust
/// keyword (the file `NAME.rs` becomes `mod NAME;`).
///
/// # Errors
/// [`ExportError::Name`] saying which rule failed.
pub fn validate_name(name: &str, lang: Lang) -> Result<(), ExportError> {
    let bad = |reason: &str| Err(ExportError::Name { name: name.to_string(), reason: reason.to_string() });
    let mut chars = name.chars();
    match chars.next() {
        None => return bad("empty"),
        Some(c) if !(c.is_ascii_alphabetic() || c == '_') => {
            return bad("a C identifier starts with an ASCII letter (or `_`, reserved here)");
        }
        _ => {}
    }
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return bad("a C identifier has only ASCII letters, digits and `_`");
    }
    if name.len() > 40 {
        return bad("longer than 40 characters (the generated identifiers add up to 19 more)");
    }
    let b = name.as_bytes();
    if b[0] == b'_' && b.len() > 1 && (b[1] == b'_' || b[1].is_ascii_uppercase()) {
        return bad("identifiers starting with `__` or `_` + upper-case letter are reserved in C");
    }
    if b[0] == b'_' {
        return bad(
            "identifiers starting with `_` are reserved at file scope in C (C99 §7.1.3), where the generated functions, types and tables live",
        );
    }
    if C_KEYWORDS.contains(&name) {
        return bad("a C keyword");
    }
    if lang == Lang::Rust && RUST_KEYWORDS.contains(&name) {
        return bad("a Rust keyword (the module `NAME.rs` could not be declared as `mod NAME;`)");
    }
    Ok(())
}

/// Makes free text safe inside a C block comment or a Rust line comment: one line, printable
/// ASCII for C (non-ASCII becomes `?`), no `*/`.
fn comment_text(s: &str, ascii: bool) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_control() {
                ' '
            } else if ascii && !c.is_ascii() {
                '?'
            } else {
                c
            }
        })
        .collect();
    while out.contains("*/") {
        out = out.replace("*/", "* /");
    }
    out
}

/// A shortest round-trip decimal literal (valid in C and Rust): `{:?}` of `f64`.
fn lit(v: f64) -> String {
    format!("{v:?}")
}

/// Provenance lines (without comment markers).
fn provenance_lines(d: &ExportDesign, source: Option<&str>, ascii: bool) -> Vec<String> {
    let p = &d.provenance;
    let t = |s: &str| comment_text(s, ascii);
    let (mu, rho) = if ascii { ("mu", "rho1") } else { ("μ", "ρ₁") };
    let k = &d.controller;
    let mut v = vec![format!("Generated by odsmc export (odsmc-cli {}); do not edit.", env!("CARGO_PKG_VERSION"))];
    if let Some(s) = source {
        v.push(format!("Design file: {}", t(s)));
    }
    v.push(format!("Plant: {}", p.plant.as_deref().map_or("(not stated)".to_string(), t)));
    v.push(format!("Method: {}", p.method.as_deref().map_or("(not stated)".to_string(), t)));
    v.push(format!(
        "Sample time: {} s; order {}; {} measurement(s), {} reference(s), {} input(s)",
        lit(k.ts),
        k.order(),
        k.ny(),
        k.nr(),
        k.nu()
    ));
    v.push(format!("Closed-loop poles: {}", p.poles.as_deref().map_or("(not stated)".to_string(), t)));
    v.push(format!(
        "Robustness: {mu} = {}, {rho} = {}{}{}",
        p.mu.as_deref().map_or("(not stated)".to_string(), t),
        p.rho1.as_deref().map_or("(not stated)".to_string(), t),
        p.normalisation.as_deref().map_or(String::new(), |n| format!(", normalisation {}", t(n))),
        p.verified.as_deref().map_or(String::new(), |n| format!(", verified {}", t(n))),
    ));
    let ints: Vec<String> = (0..k.order()).filter(|&i| d.integrator[i]).map(|i| i.to_string()).collect();
    v.push(format!(
        "Integrator states (indices into x_c): {}",
        if ints.is_empty() { "none".to_string() } else { ints.join(", ") }
    ));
    match &d.saturation {
        None => v.push("Saturation: off".to_string()),
        Some((lo, hi)) => {
            let ch: Vec<String> = lo.iter().zip(hi).map(|(l, h)| format!("[{}, {}]", lit(*l), lit(*h))).collect();
            v.push(format!("Saturation: u in {}", ch.join(" x ")));
        }
    }
    v.push(format!(
        "Anti-windup: {}",
        match (d.anti_windup.conditional, d.anti_windup.back_calculation.is_some()) {
            (false, false) => "off",
            (true, false) => "conditional integration",
            (false, true) => "back-calculation",
            (true, true) => "conditional integration + back-calculation",
        }
    ));
    v.push(format!(
        "Bumpless reset: {}",
        match &d.reset {
            None => "not possible (C restricted to any state set lacks full row rank)".to_string(),
            Some((_, sel)) if sel == &d.integrator => "sets the integrator states".to_string(),
            Some(_) => "sets all states".to_string(),
        }
    ));
    v
}

fn mat_rows(m: faer::MatRef<'_, f64>) -> Vec<Vec<f64>> {
    linalg::to_rows(m)
}

/// Generates the files of `lang` for `design` under the module name `name` (validated).
/// `source` is the design file name quoted in the provenance comments.
///
/// # Errors
/// [`ExportError::Name`] if `name` is not a valid identifier for `lang`.
pub fn generate(
    design: &ExportDesign,
    lang: Lang,
    name: &str,
    source: Option<&str>,
) -> Result<Vec<GeneratedFile>, ExportError> {
    validate_name(name, lang)?;
    Ok(match lang {
        Lang::C => {
            let (h, c) = generate_c(design, name, source);
            vec![
                GeneratedFile { file_name: format!("{name}.h"), contents: h },
                GeneratedFile { file_name: format!("{name}.c"), contents: c },
            ]
        }
        Lang::Rust => vec![GeneratedFile { file_name: format!("{name}.rs"), contents: generate_rust(design, source) }],
    })
}

fn c_matrix(out: &mut String, name: &str, rows: &[Vec<f64>], ncols: usize, what: &str) {
    if rows.is_empty() || ncols == 0 {
        let _ = writeln!(out, "/* {name}: {what}, empty ({}x{ncols}) */", rows.len());
        return;
    }
    let _ = writeln!(out, "/* {what} */");
    let _ = writeln!(out, "static const double {name}[{}][{ncols}] = {{", rows.len());
    for r in rows {
        let cells: Vec<String> = r.iter().map(|&v| lit(v)).collect();
        let _ = writeln!(out, "    {{{}}},", cells.join(", "));
    }
    let _ = writeln!(out, "}};");
}

fn c_vector(out: &mut String, name: &str, v: &[f64], what: &str) {
    let cells: Vec<String> = v
        .iter()
        .map(|&x| {
            if x == f64::INFINITY {
                "HUGE_VAL".to_string()
            } else if x == f64::NEG_INFINITY {
                "-HUGE_VAL".to_string()
            } else {
                lit(x)
            }
        })
        .collect();
    let _ = writeln!(out, "/* {what} */");
    let _ = writeln!(out, "static const double {name}[{}] = {{{}}};", v.len(), cells.join(", "));
}

/// The C99 header and source (see the module documentation for the contract).
fn generate_c(d: &ExportDesign, n: &str, source: Option<&str>) -> (String, String) {
    let k = &d.controller;
    let (q, ny, nr, nu) = (k.order(), k.ny(), k.nr(), k.nu());
    let prov = provenance_lines(d, source, true);
    let mut h = String::new();
    let _ = writeln!(h, "/* {n}.h -- discrete-time output-feedback sliding mode controller");
    for l in &prov {
        let _ = writeln!(h, " * {l}");
    }
    h.push_str(
        &r" *
 * The controller (x_c: controller state, y: measured plant output y_p, r: reference, u: input)
 *   x_c(k+1) = A x_c(k) + B_y y(k) + B_r r(k)
 *   u(k)     = C x_c(k) + D_y y(k) + D_r r(k)
 * followed, where the design enables them, by output saturation and anti-windup (odsmc-runtime
 * semantics; odsmc export documentation).
 *
 * Usage: NAME_state s; NAME_init(&s); then once per sample period, with the newest measurement,
 *   NAME_step(&s, y, r, u);   y: NAME_NY doubles, r: NAME_NR doubles (may be NULL if NAME_NR
 *                             is 0), u: NAME_NU doubles written; u must not overlap y or r.
 * Faults: a NaN/infinite y or r, or an overflow, makes NAME_step write the safe output and latch
 * s.fault (NAME_FAULT_*); the state is not updated, and every later step writes the safe output
 * until NAME_clear_fault, NAME_init or a successful NAME_reset_bumpless.
 * NAME_reset_bumpless(&s, y, r, u_now) sets the state so that the next NAME_step with the same
 * y, r outputs u_now (switching the controller in without a bump); returns NAME_RESET_*.
 *
 * Self-contained C99: no dynamic memory, no library calls (<math.h> only for the isfinite and
 * HUGE_VAL macros; no -lm needed), bounded execution time (fixed loop counts). Compile with
 * floating-point contraction off (GCC/Clang: -ffp-contract=off, the default under -std=c99) for
 * results bitwise identical to odsmc; with contraction they agree to rounding.
 */
"
        .replace("NAME", n),
    );
    let guard = format!("{n}_H_INCLUDED");
    let _ = write!(
        h,
        r#"#ifndef {guard}
#define {guard}

#ifdef __cplusplus
extern "C" {{
#endif

/* Dimensions */
#define {n}_NX {q}
#define {n}_NY {ny}
#define {n}_NR {nr}
#define {n}_NU {nu}
/* Sample time (s) */
#define {n}_SAMPLE_TIME {ts}

/* Fault codes ({n}_state.fault) */
#define {n}_FAULT_NONE 0
#define {n}_FAULT_MEASUREMENT 1 /* y[fault_index] not finite */
#define {n}_FAULT_REFERENCE 2   /* r[fault_index] not finite */
#define {n}_FAULT_OVERFLOW 3    /* output or next state not finite */

/* Return codes of {n}_reset_bumpless */
#define {n}_RESET_OK 0
#define {n}_RESET_NON_FINITE 1    /* an argument is NaN or infinite; nothing changed */
#define {n}_RESET_NOT_REACHABLE 2 /* no state reproduces an arbitrary u; nothing changed */
#define {n}_RESET_OVERFLOW 3      /* the new state would not be finite; nothing changed */

/* Controller state; declare it as a plain variable and call {n}_init before the first step. */
typedef struct {n}_state {{
"#,
        ts = lit(k.ts)
    );
    if q > 0 {
        let _ = writeln!(h, "    double x[{q}];       /* x_c(k) */");
    }
    let _ = write!(
        h,
        r"    int fault;         /* {n}_FAULT_* (latched) */
    int fault_index;   /* offending channel of a measurement/reference fault */
}} {n}_state;

void {n}_init({n}_state *s);
void {n}_step({n}_state *s, const double *y, const double *r, double *u);
void {n}_clear_fault({n}_state *s);
int {n}_reset_bumpless({n}_state *s, const double *y, const double *r, const double *u_now);

#ifdef __cplusplus
}}
#endif

#endif /* {guard} */
"
    );

    // ---- source ----
    let mut c = String::new();
    let _ = writeln!(c, "/* {n}.c -- see {n}.h");
    for l in &prov {
        let _ = writeln!(c, " * {l}");
    }
    let _ = writeln!(c, " */\n#include \"{n}.h\"\n#include <math.h> /* isfinite, HUGE_VAL (macros only) */\n");
    c_matrix(&mut c, &format!("{n}_A"), &mat_rows(k.a.as_ref()), q, "A: order x order");
    c_matrix(&mut c, &format!("{n}_B_Y"), &mat_rows(k.b_y.as_ref()), ny, "B_y: order x n_y");
    c_matrix(&mut c, &format!("{n}_B_R"), &mat_rows(k.b_r.as_ref()), nr, "B_r: order x n_r");
    c_matrix(&mut c, &format!("{n}_C"), &mat_rows(k.c.as_ref()), q, "C: n_u x order");
    c_matrix(&mut c, &format!("{n}_D_Y"), &mat_rows(k.d_y.as_ref()), ny, "D_y: n_u x n_y");
    c_matrix(&mut c, &format!("{n}_D_R"), &mat_rows(k.d_r.as_ref()), nr, "D_r: n_u x n_r");
    c_vector(&mut c, &format!("{n}_SAFE"), &d.safe_output, "safe output (written while a fault is latched)");
    if let Some((lo, hi)) = &d.saturation {
        c_vector(&mut c, &format!("{n}_U_MIN"), lo, "saturation: lower limits (-HUGE_VAL: unbounded)");
        c_vector(&mut c, &format!("{n}_U_MAX"), hi, "saturation: upper limits (HUGE_VAL: unbounded)");
    }
    if let Some(g) = &d.anti_windup.back_calculation {
        c_matrix(&mut c, &format!("{n}_K_AW"), &mat_rows(g.as_ref()), nu, "back-calculation gain K_aw: order x n_u");
    }
    if let Some((m, sel)) = &d.reset {
        c_matrix(&mut c, &format!("{n}_M"), &mat_rows(m.as_ref()), nu, "bumpless-reset map M = C_S' (C_S C_S')^-1");
        let flags: Vec<&str> = sel.iter().map(|&b| if b { "1" } else { "0" }).collect();
        let _ = writeln!(c, "/* reset states S (1: set by {n}_reset_bumpless) */");
        let _ = writeln!(c, "static const int {n}_RESET_SET[{q}] = {{{}}};", flags.join(", "));
    }
    if d.anti_windup.conditional {
        let flags: Vec<&str> = d.integrator.iter().map(|&b| if b { "1" } else { "0" }).collect();
        let _ = writeln!(c, "/* integrator states (1: frozen by conditional integration) */");
        let _ = writeln!(c, "static const int {n}_INTEGRATOR[{q}] = {{{}}};", flags.join(", "));
    }

    // Helpers.
    let _ = write!(
        c,
        r"
static void {n}_safe(double *u)
{{
    int i;
    for (i = 0; i < {nu}; ++i) {{
        u[i] = {n}_SAFE[i];
    }}
}}

static void {n}_latch({n}_state *s, int fault, int index, double *u)
{{
    s->fault = fault;
    s->fault_index = index;
    {n}_safe(u);
}}

void {n}_init({n}_state *s)
{{
"
    );
    if q > 0 {
        let _ = writeln!(c, "    int i;\n    for (i = 0; i < {q}; ++i) {{\n        s->x[i] = 0.0;\n    }}");
    }
    let _ = write!(
        c,
        r"    s->fault = {n}_FAULT_NONE;
    s->fault_index = 0;
}}

void {n}_clear_fault({n}_state *s)
{{
    s->fault = {n}_FAULT_NONE;
    s->fault_index = 0;
}}

"
    );

    // Affine row sums, in the order of odsmc_lti::Controller::step: P x, then Q y, then R r.
    let affine = |out: &str, p: &str, xs: &str, q_: &str, rm: &str, rows: usize| -> String {
        let mut s = String::new();
        let _ = writeln!(s, "    for (i = 0; i < {rows}; ++i) {{\n        double acc = 0.0;");
        if q > 0 {
            let _ = writeln!(
                s,
                "        for (j = 0; j < {q}; ++j) {{\n            acc += {p}[i][j] * {xs}[j];\n        }}"
            );
        }
        if ny > 0 {
            let _ =
                writeln!(s, "        for (j = 0; j < {ny}; ++j) {{\n            acc += {q_}[i][j] * y[j];\n        }}");
        }
        if nr > 0 {
            let _ =
                writeln!(s, "        for (j = 0; j < {nr}; ++j) {{\n            acc += {rm}[i][j] * r[j];\n        }}");
        }
        let _ = writeln!(s, "        {out}[i] = acc;\n    }}");
        s
    };
    let uses_j = q > 0 || ny > 0 || nr > 0;

    // step
    let _ = writeln!(c, "void {n}_step({n}_state *s, const double *y, const double *r, double *u)\n{{");
    let _ = writeln!(c, "    double v[{nu}];    /* u(k) of the linear law */");
    let _ = writeln!(c, "    double u_out[{nu}]; /* u(k) applied */");
    if q > 0 {
        let _ = writeln!(c, "    double xn[{q}];    /* x_c(k+1) */");
    }
    let _ = writeln!(c, "    int i{};", if uses_j { ", j" } else { "" });
    if d.saturation.is_some() {
        let _ = writeln!(c, "    int dir[{nu}];     /* +1 above u_max, -1 below u_min, 0 inside */");
    }
    if q == 0 && ny == 0 && nr == 0 {
        let _ = writeln!(c, "    (void)y;\n    (void)r;");
    } else {
        if ny == 0 {
            let _ = writeln!(c, "    (void)y;");
        }
        if nr == 0 {
            let _ = writeln!(c, "    (void)r;");
        }
    }
    let _ = writeln!(c, "    if (s->fault != {n}_FAULT_NONE) {{\n        {n}_safe(u);\n        return;\n    }}");
    if ny > 0 {
        let _ = writeln!(
            c,
            "    for (j = 0; j < {ny}; ++j) {{\n        if (!isfinite(y[j])) {{\n            {n}_latch(s, {n}_FAULT_MEASUREMENT, j, u);\n            return;\n        }}\n    }}"
        );
    }
    if nr > 0 {
        let _ = writeln!(
            c,
            "    for (j = 0; j < {nr}; ++j) {{\n        if (!isfinite(r[j])) {{\n            {n}_latch(s, {n}_FAULT_REFERENCE, j, u);\n            return;\n        }}\n    }}"
        );
    }
    let _ = writeln!(c, "    /* v = C x_c + D_y y + D_r r */");
    c.push_str(&affine("v", &format!("{n}_C"), "s->x", &format!("{n}_D_Y"), &format!("{n}_D_R"), nu));
    if q > 0 {
        let _ = writeln!(c, "    /* xn = A x_c + B_y y + B_r r */");
        c.push_str(&affine("xn", &format!("{n}_A"), "s->x", &format!("{n}_B_Y"), &format!("{n}_B_R"), q));
    }
    let _ = writeln!(
        c,
        "    for (i = 0; i < {nu}; ++i) {{\n        if (!isfinite(v[i])) {{\n            {n}_latch(s, {n}_FAULT_OVERFLOW, 0, u);\n            return;\n        }}\n    }}"
    );
    if q > 0 {
        let _ = writeln!(
            c,
            "    for (i = 0; i < {q}; ++i) {{\n        if (!isfinite(xn[i])) {{\n            {n}_latch(s, {n}_FAULT_OVERFLOW, 0, u);\n            return;\n        }}\n    }}"
        );
    }
    if d.saturation.is_some() {
        let _ = write!(
            c,
            r"    /* saturation */
    for (i = 0; i < {nu}; ++i) {{
        if (v[i] > {n}_U_MAX[i]) {{
            u_out[i] = {n}_U_MAX[i];
            dir[i] = 1;
        }} else if (v[i] < {n}_U_MIN[i]) {{
            u_out[i] = {n}_U_MIN[i];
            dir[i] = -1;
        }} else {{
            u_out[i] = v[i];
            dir[i] = 0;
        }}
    }}
"
        );
        if d.anti_windup.conditional {
            let _ = write!(
                c,
                r"    /* conditional integration: freeze an integrator whose increment pushes a saturated
       output further out (C(i,k) * delta has the sign of the violation) */
    for (j = 0; j < {q}; ++j) {{
        if ({n}_INTEGRATOR[j]) {{
            double delta = xn[j] - s->x[j];
            int freeze = 0;
            for (i = 0; i < {nu}; ++i) {{
                double push = {n}_C[i][j] * delta;
                if ((dir[i] > 0 && push > 0.0) || (dir[i] < 0 && push < 0.0)) {{
                    freeze = 1;
                }}
            }}
            if (freeze) {{
                xn[j] = s->x[j];
            }}
        }}
    }}
"
            );
        }
        if d.anti_windup.back_calculation.is_some() {
            let _ = write!(
                c,
                r"    /* back-calculation: xn += K_aw (u_sat - v) */
    for (j = 0; j < {q}; ++j) {{
        double acc = xn[j];
        for (i = 0; i < {nu}; ++i) {{
            acc += {n}_K_AW[j][i] * (u_out[i] - v[i]);
        }}
        xn[j] = acc;
    }}
    for (j = 0; j < {q}; ++j) {{
        if (!isfinite(xn[j])) {{
            {n}_latch(s, {n}_FAULT_OVERFLOW, 0, u);
            return;
        }}
    }}
"
            );
        }
        if !d.anti_windup.conditional {
            let _ = writeln!(c, "    (void)dir; /* no conditional integration in this design */");
        }
    } else {
        let _ = writeln!(
            c,
            "    /* no saturation in this design */\n    for (i = 0; i < {nu}; ++i) {{\n        u_out[i] = v[i];\n    }}"
        );
    }
    if q > 0 {
        let _ = writeln!(c, "    for (i = 0; i < {q}; ++i) {{\n        s->x[i] = xn[i];\n    }}");
    }
    let _ = writeln!(c, "    for (i = 0; i < {nu}; ++i) {{\n        u[i] = u_out[i];\n    }}\n}}\n");

    // bumpless reset
    let _ =
        writeln!(c, "int {n}_reset_bumpless({n}_state *s, const double *y, const double *r, const double *u_now)\n{{");
    let uses_j_reset = ny > 0 || nr > 0 || d.reset.is_some();
    let _ = writeln!(c, "    int i{};", if uses_j_reset { ", j" } else { "" });
    if ny > 0 {
        let _ = writeln!(
            c,
            "    for (j = 0; j < {ny}; ++j) {{\n        if (!isfinite(y[j])) {{\n            return {n}_RESET_NON_FINITE;\n        }}\n    }}"
        );
    } else {
        let _ = writeln!(c, "    (void)y;");
    }
    if nr > 0 {
        let _ = writeln!(
            c,
            "    for (j = 0; j < {nr}; ++j) {{\n        if (!isfinite(r[j])) {{\n            return {n}_RESET_NON_FINITE;\n        }}\n    }}"
        );
    } else {
        let _ = writeln!(c, "    (void)r;");
    }
    let _ = writeln!(
        c,
        "    for (i = 0; i < {nu}; ++i) {{\n        if (!isfinite(u_now[i])) {{\n            return {n}_RESET_NON_FINITE;\n        }}\n    }}"
    );
    if d.reset.is_some() {
        let _ = write!(
            c,
            r"    {{
        /* x_S = M (u_now - C_Sbar x_Sbar - D_y y - D_r r); the states outside S are kept */
        double kept[{q}], v[{nu}], xn[{q}];
        for (i = 0; i < {q}; ++i) {{
            kept[i] = {n}_RESET_SET[i] ? 0.0 : s->x[i];
        }}
"
        );
        c.push_str(
            &affine("v", &format!("{n}_C"), "kept", &format!("{n}_D_Y"), &format!("{n}_D_R"), nu)
                .lines()
                .map(|l| format!("    {l}\n"))
                .collect::<String>(),
        );
        let _ = write!(
            c,
            r"        for (i = 0; i < {nu}; ++i) {{
            v[i] = u_now[i] - v[i];
        }}
        for (j = 0; j < {q}; ++j) {{
            if ({n}_RESET_SET[j]) {{
                double acc = 0.0;
                for (i = 0; i < {nu}; ++i) {{
                    acc += {n}_M[j][i] * v[i];
                }}
                xn[j] = acc;
            }} else {{
                xn[j] = s->x[j];
            }}
            if (!isfinite(xn[j])) {{
                return {n}_RESET_OVERFLOW;
            }}
        }}
        for (j = 0; j < {q}; ++j) {{
            s->x[j] = xn[j];
        }}
    }}
    {n}_clear_fault(s);
    return {n}_RESET_OK;
}}
"
        );
    } else {
        let _ = writeln!(c, "    (void)s;\n    return {n}_RESET_NOT_REACHABLE;\n}}");
    }
    (h, c)
}

fn rust_rows(rows: &[Vec<f64>]) -> String {
    let inner: Vec<String> =
        rows.iter().map(|r| format!("[{}]", r.iter().map(|&v| lit(v)).collect::<Vec<_>>().join(", "))).collect();
    format!("[{}]", inner.join(", "))
}

fn rust_vec(v: &[f64]) -> String {
    let cells: Vec<String> = v
        .iter()
        .map(|&x| {
            if x == f64::INFINITY {
                "f64::INFINITY".to_string()
            } else if x == f64::NEG_INFINITY {
                "f64::NEG_INFINITY".to_string()
            } else {
                lit(x)
            }
        })
        .collect();
    format!("[{}]", cells.join(", "))
}

/// The Rust module (see the module documentation).
fn generate_rust(d: &ExportDesign, source: Option<&str>) -> String {
    let k = &d.controller;
    let mut s = String::new();
    for l in provenance_lines(d, source, false) {
        let _ = writeln!(s, "//! {l}");
    }
    let _ = write!(
        s,
        r"//!
//! The controller `x_c(k+1) = A x_c + B_y y_p + B_r r`, `u = C x_c + D_y y_p + D_r r` as
//! constants, run by `odsmc_runtime::Controller` (saturation, anti-windup, bumpless reset and the
//! fault state as documented there). Use `controller::<f64>()` or `controller::<f32>()`.
// An application need not use every constant.
#![allow(dead_code)]

use odsmc_runtime::{{Config, ConfigError, Controller, Matrices, Real, Saturation}};

/// Number of controller states.
pub const NX: usize = {q};
/// Number of measured plant outputs.
pub const NY: usize = {ny};
/// Number of reference channels.
pub const NR: usize = {nr};
/// Number of plant inputs.
pub const NU: usize = {nu};
/// Sample time (s).
pub const SAMPLE_TIME: f64 = {ts};

/// The controller matrices.
pub const MATRICES: Matrices<f64, NX, NY, NR, NU> = Matrices {{
    a: {a},
    b_y: {b_y},
    b_r: {b_r},
    c: {c},
    d_y: {d_y},
    d_r: {d_r},
}};

/// Integrator states of `x_c`.
pub const INTEGRATOR_STATES: [bool; NX] = [{ints}];

/// Output saturation (`None`: off).
pub const SATURATION: Option<Saturation<f64, NU>> = {sat};

/// Conditional integration.
pub const CONDITIONAL_INTEGRATION: bool = {cond};

/// Back-calculation gain `K_aw` (`None`: off).
pub const BACK_CALCULATION: Option<[[f64; NU]; NX]> = {bc};

/// Output while a fault is latched.
pub const SAFE_OUTPUT: [f64; NU] = {safe};

/// The runtime configuration in precision `T` (constants rounded to nearest for `f32`).
pub fn config<T: Real>() -> Config<T, NX, NY, NR, NU> {{
    Config {{
        matrices: MATRICES,
        integrator_states: INTEGRATOR_STATES,
        saturation: SATURATION,
        conditional_integration: CONDITIONAL_INTEGRATION,
        back_calculation: BACK_CALCULATION,
        safe_output: SAFE_OUTPUT,
    }}
    .convert()
}}

/// A ready controller in precision `T` (state zero, no fault).
///
/// # Errors
/// Only if the constants were edited into an invalid configuration.
pub fn controller<T: Real>() -> Result<Controller<T, NX, NY, NR, NU>, ConfigError> {{
    Controller::new(config())
}}
",
        q = k.order(),
        ny = k.ny(),
        nr = k.nr(),
        nu = k.nu(),
        ts = lit(k.ts),
        a = rust_rows(&mat_rows(k.a.as_ref())),
        b_y = rust_rows(&mat_rows(k.b_y.as_ref())),
        b_r = rust_rows(&mat_rows(k.b_r.as_ref())),
        c = rust_rows(&mat_rows(k.c.as_ref())),
        d_y = rust_rows(&mat_rows(k.d_y.as_ref())),
        d_r = rust_rows(&mat_rows(k.d_r.as_ref())),
        ints = d.integrator.iter().map(|b| b.to_string()).collect::<Vec<_>>().join(", "),
        sat = match &d.saturation {
            None => "None".to_string(),
            Some((lo, hi)) => format!("Some(Saturation {{ u_min: {}, u_max: {} }})", rust_vec(lo), rust_vec(hi)),
        },
        cond = d.anti_windup.conditional,
        bc = match &d.anti_windup.back_calculation {
            None => "None".to_string(),
            Some(g) => format!("Some({})", rust_rows(&mat_rows(g.as_ref()))),
        },
        safe = rust_vec(&d.safe_output),
    );
    s
}

/// Writes `files` into `dir` (created if missing) atomically: every file is first written in
/// full to a temporary file in `dir` and synced, and only when all are written are they renamed
/// over their final names (a rename is atomic on POSIX file systems); a directory in the way of
/// an output file is refused before anything is written. On any failure the temporary files are
/// removed, so no half-written file is left behind. Returns the final paths.
///
/// # Errors
/// [`ExportError::Io`] naming the path that failed.
pub fn write_atomically(dir: &Path, files: &[GeneratedFile]) -> Result<Vec<PathBuf>, ExportError> {
    use std::io::Write as _;
    std::fs::create_dir_all(dir).map_err(|error| ExportError::Io { path: dir.to_path_buf(), error })?;
    // A directory in the way would make its rename fail after others succeeded: refuse up front.
    for f in files {
        let target = dir.join(&f.file_name);
        if target.is_dir() {
            return Err(ExportError::Io {
                path: target,
                error: std::io::Error::other("a directory is in the way of the output file"),
            });
        }
    }
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::new();
    let cleanup = |temps: &[(PathBuf, PathBuf)]| {
        for (t, _) in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for f in files {
        let target = dir.join(&f.file_name);
        let tmp = dir.join(format!(".{}.tmp-{}", f.file_name, std::process::id()));
        let res = (|| -> std::io::Result<()> {
            let mut h = std::fs::File::create(&tmp)?;
            h.write_all(f.contents.as_bytes())?;
            h.sync_all()
        })();
        temps.push((tmp, target.clone()));
        if let Err(error) = res {
            cleanup(&temps);
            // Name the file the user asked for (the temporary name is an implementation detail).
            return Err(ExportError::Io { path: target, error });
        }
    }
    let mut done = Vec::new();
    for (i, (tmp, target)) in temps.iter().enumerate() {
        if let Err(error) = std::fs::rename(tmp, target) {
            cleanup(&temps[i..]);
            return Err(ExportError::Io { path: target.clone(), error });
        }
        done.push(target.clone());
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(extra: &str) -> String {
        // §5.5.2 DC-motor law (1 integrator state): u = 0.7538 x_r − 0.6675 y_p + 0.0226 r.
        format!(
            r#"{{"controller": {{"sample_time": 0.03, "order": 1, "A": [[1.0]], "B_y": [[-0.03]], "B_r": [[0.03]],
                "C": [[0.7538]], "D_y": [[-0.6675]], "D_r": [[0.0226]]}} {extra}}}"#
        )
    }

    fn err(extra: &str) -> String {
        parse_design(&design(extra)).unwrap_err().to_string()
    }

    #[test]
    fn strict_keys_are_checked_and_named() {
        assert_eq!(
            err(r#", "integrator_states": [1]"#),
            "design key `integrator_states[0]`: state index 1 out of range: the controller has 1 states (0..1)"
        );
        assert_eq!(
            err(r#", "saturation": {"u_min": [-1, 0]}"#),
            "design key `saturation.u_min`: expected 1 entries (one per plant input), got 2"
        );
        assert_eq!(
            err(r#", "saturation": {"u_min": [1], "u_max": [0]}"#),
            "design key `saturation[0]`: u_min = 1 > u_max = 0"
        );
        assert_eq!(
            err(r#", "anti_windup": {"method": "conditional"}"#),
            "design key `anti_windup`: anti-windup needs `saturation` limits (without them u is never clipped)"
        );
        assert!(
            err(r#", "saturation": {"u_max": [1]}, "anti_windup": {"method": "conditional"}"#)
                .contains("conditional integration needs `integrator_states`")
        );
        assert!(
            err(r#", "saturation": {"u_max": [1]}, "integrator_states": [0], "anti_windup": {"method": "back-calculation", "gain": 2.5}"#)
                .contains("outside (0, 2)")
        );
        assert_eq!(
            err(r#", "saturation": {"u_min": [0.5]}, "safe_output": [0.0]"#),
            "design key `safe_output[0]`: 0 lies outside the saturation limits [0.5, inf]"
        );
        // Without `safe_output` the default is 0 clamped into the limits.
        assert_eq!(parse_design(&design(r#", "saturation": {"u_min": [0.5]}"#)).unwrap().safe_output, vec![0.5]);
        assert!(err(r#", "anti_windup": {"method": "clamp"}"#).contains("unknown method \"clamp\""));
        assert!(parse_design("{}").unwrap_err().to_string().contains("`controller`: missing"));
        assert!(matches!(parse_design("{"), Err(ExportError::Json(_))));
    }

    #[test]
    fn scalar_back_calculation_gain_is_g_over_c_on_the_integrator() {
        let d = parse_design(&design(
            r#", "integrator_states": [0], "saturation": {"u_min": [-1], "u_max": [null]},
               "anti_windup": {"method": "back-calculation", "gain": 0.5}"#,
        ))
        .unwrap();
        let g = d.anti_windup.back_calculation.unwrap();
        // K_aw = g / C for a scalar integrator (C_I⁺ = 1/C): the only rounding is in 1/C and g·(1/C).
        assert!((g[(0, 0)] - 0.5 / 0.7538).abs() < 1e-15);
        assert_eq!(d.saturation, Some((vec![-1.0], vec![f64::INFINITY])));
        assert_eq!(d.safe_output, vec![0.0]);
        let (m, sel) = d.reset.unwrap();
        assert!((m[(0, 0)] * 0.7538 - 1.0).abs() < 1e-15 && sel == vec![true]);
    }

    #[test]
    fn provenance_is_read_tolerantly() {
        let d = parse_design(&design(
            r#", "name": "dc_motor", "method": "static-integral", "closed_loop_poles": [[0.8018, 0.1034], [0.8018, -0.1034], 0.9545, "odd"],
               "robustness": {"mu": 16.7278, "normalisation": {"coordinates": "original"}, "verified": true}"#,
        ))
        .unwrap();
        let p = &d.provenance;
        assert_eq!(p.plant.as_deref(), Some("dc_motor"));
        assert_eq!(p.poles.as_deref(), Some("0.8018+0.1034i, 0.8018-0.1034i, 0.9545, \"odd\""));
        let d =
            parse_design(&design(r#", "closed_loop_poles": [[-1.2123096605440926e-16, 0.0], [1.0, -2.0]]"#)).unwrap();
        assert_eq!(d.provenance.poles.as_deref(), Some("-1.2123096605440926e-16, 1.0-2.0i"));
        // ρ₁ = 1/√μ (errata 10); thesis §5.5.2 prints 0.2445 for μ = 16.7278.
        assert!(p.rho1.as_deref().unwrap().starts_with("0.2445"));
        assert_eq!(p.normalisation.as_deref(), Some(r#"{"coordinates":"original"}"#));
        assert_eq!(p.verified.as_deref(), Some("true"));
    }

    #[test]
    fn names_must_be_c_identifiers() {
        for ok in ["odsmc", "motor_1", "ctl_2", "M"] {
            validate_name(ok, Lang::C).unwrap();
        }
        for (bad, why) in [
            ("", "empty"),
            ("1abc", "starts with"),
            ("a-b", "only ASCII"),
            ("int", "C keyword"),
            ("__x", "reserved"),
            ("_X", "reserved"),
            // `_x_step`, `struct _x_state` would be file-scope identifiers starting with `_`.
            ("_x", "reserved at file scope"),
            ("_", "reserved at file scope"),
            ("mötor", "only ASCII"),
        ] {
            let e = validate_name(bad, Lang::C).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
        assert!(validate_name("fn", Lang::C).is_ok());
        assert!(validate_name("fn", Lang::Rust).unwrap_err().to_string().contains("Rust keyword"));
    }

    #[test]
    fn comments_cannot_be_closed_by_design_text() {
        assert_eq!(comment_text("a */ b\n*/*/", true), "a * / b * /* /");
        assert_eq!(comment_text("μ", true), "?");
        assert_eq!(comment_text("μ", false), "μ");
    }
}
