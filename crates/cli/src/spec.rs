//! Spec files: a TOML description of a plant, its design request and its scenarios.
//!
//! ```toml
//! name = "dc-motor"
//! [plant]
//! sample_time = 0.03             # seconds; required
//! G = [[1.0, 0.0646, 0.0065], [0.0, 0.6282, 0.0791], [0.0, -0.3591, -0.043]]   # discrete plant: rows
//! H = [[0.0405], [1.106], [1.5651]]
//! C = [[1.0, 0.0, 0.0]]
//! # or A = …, B = …, C = … instead of G, H, C: continuous, discretised by zero-order hold at sample_time
//! # optional: D, state_names, input_names, output_names
//! [design]
//! method = "static-integral"      # "static", "static-integral", "dynamic", "dynamic-integral"
//! K = [[-1.2]]                    # or F = [[…]], or sliding_poles = […], or K = "auto"
//! coordinates = "computed"        # or "as-given"
//! [robustness]
//! normalisation = "original"      # or "canonical"
//! [[scenario]]                    # see odsmc_sim::scenario
//! name = "step"
//! ```
//!
//! Loading never panics: every problem is a [`SpecError`] naming the key (with line and column
//! where the TOML parser knows them) and what is wrong.

use odsmc_lti::linalg::from_rows_with_cols;
use odsmc_lti::{Mat, StateSpace, c64};
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// A problem with a spec file.
#[derive(Debug, Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("cannot read spec file {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or a key of the wrong type / unknown key.
    #[error("{path}: {message}")]
    Parse {
        /// The path.
        path: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A semantically invalid value.
    #[error("{path}: key `{key}`: {problem}")]
    Invalid {
        /// The path.
        path: String,
        /// The dotted key, e.g. `plant.H`.
        key: String,
        /// What is wrong.
        problem: String,
    },
}

/// A matrix in a spec: a list of rows.
pub type Rows = Vec<Vec<f64>>;

/// A pole: a real number or `[re, im]`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum PoleSpec {
    /// A real pole.
    Real(f64),
    /// A complex pole `[re, im]` (its conjugate must be listed too).
    Complex([f64; 2]),
}

impl PoleSpec {
    /// As a complex number.
    pub fn to_c64(self) -> c64 {
        match self {
            PoleSpec::Real(x) => c64::new(x, 0.0),
            PoleSpec::Complex([re, im]) => c64::new(re, im),
        }
    }
}

/// A matrix or the word `"auto"`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum MatrixOrAuto {
    /// An explicit matrix.
    Matrix(Rows),
    /// `"auto"`: let odsmc choose.
    Word(String),
}

/// A matrix or a plain number (accepted for 1×1 matrices, e.g. `Sr = 0.005`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum MatrixOrScalar {
    /// A plain number.
    Scalar(f64),
    /// An explicit matrix.
    Matrix(Rows),
}

/// The `[plant]` table.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Sample time τ in seconds (required).
    pub sample_time: Option<f64>,
    /// Discrete state matrix.
    #[serde(rename = "G")]
    pub g: Option<Rows>,
    /// Discrete input matrix.
    #[serde(rename = "H")]
    pub h: Option<Rows>,
    /// Continuous state matrix.
    #[serde(rename = "A")]
    pub a: Option<Rows>,
    /// Continuous input matrix.
    #[serde(rename = "B")]
    pub b: Option<Rows>,
    /// Output matrix.
    #[serde(rename = "C")]
    pub c: Option<Rows>,
    /// Feedthrough (default zero).
    #[serde(rename = "D")]
    pub d: Option<Rows>,
    /// State names.
    #[serde(default)]
    pub state_names: Vec<String>,
    /// Input names.
    #[serde(default)]
    pub input_names: Vec<String>,
    /// Output names.
    #[serde(default)]
    pub output_names: Vec<String>,
}

/// The `[design]` table (every method's keys; the method decides which apply).
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// `"static"`, `"static-integral"`, `"dynamic"` or `"dynamic-integral"`.
    pub method: Option<String>,
    /// Static methods: K in canonical coordinates, or `"auto"`.
    #[serde(rename = "K")]
    pub k: Option<MatrixOrAuto>,
    /// Static methods: the surface matrix F.
    #[serde(rename = "F")]
    pub f: Option<Rows>,
    /// Static methods: eigenvalues of G̃11.
    pub sliding_poles: Option<Vec<PoleSpec>>,
    /// `"computed"` (default) or `"as-given"`.
    pub coordinates: Option<String>,
    /// Relative tolerance of the `as-given` canonical-form check (default 1e-3).
    pub as_given_tolerance: Option<f64>,
    /// Integral methods: indices of the tracked outputs (default: all).
    pub tracked_outputs: Option<Vec<usize>>,
    /// Dynamic: poles of G11 − G12 Fc.
    pub fc_poles: Option<Vec<PoleSpec>>,
    /// Dynamic: Fc.
    #[serde(rename = "Fc")]
    pub fc: Option<Rows>,
    /// Dynamic: poles of G11 − Γ C1.
    pub gamma_poles: Option<Vec<PoleSpec>>,
    /// Dynamic: Γ.
    #[serde(rename = "Gamma")]
    pub gamma: Option<Rows>,
    /// Dynamic tracking: poles of G11 − Ω T G21.
    pub omega_poles: Option<Vec<PoleSpec>>,
    /// Dynamic tracking: Ω.
    #[serde(rename = "Omega")]
    pub omega: Option<Rows>,
    /// Dynamic tracking: K1.
    #[serde(rename = "K1")]
    pub k1: Option<Rows>,
    /// Dynamic tracking: Kr.
    #[serde(rename = "Kr")]
    pub kr: Option<Rows>,
    /// Dynamic tracking: S_r (m×m, or a number when m = 1).
    #[serde(rename = "Sr")]
    pub sr: Option<MatrixOrScalar>,
    /// Automatic designs: spectral radius bound of the sliding motion (pole region).
    pub pole_radius: Option<f64>,
    /// `auto = true`: optimise the free parameters for the robustness bound, starting from the
    /// given K / F / sliding poles (static) or gains (dynamic), or from automatic initial
    /// designs (LQR and placement) when none are given (`odsmc::auto`).
    pub auto: Option<bool>,
    /// Automatic designs: random seed.
    pub seed: Option<u64>,
}

/// The `[robustness]` table.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RobustnessSpec {
    /// `"original"` (default) or `"canonical"` (errata 4).
    pub normalisation: Option<String>,
    /// Bound on ‖ξ‖ for the ultimate-boundedness layer max‖S H ξ‖ (§5.4).
    pub xi_bound: Option<f64>,
    /// Skip the LMI (`false` to disable; default `true`).
    pub enabled: Option<bool>,
}

/// A whole spec file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Name of the plant/example.
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// The plant.
    pub plant: Option<PlantSpec>,
    /// The design request.
    pub design: Option<DesignSpec>,
    /// Robustness options.
    pub robustness: Option<RobustnessSpec>,
    /// Simulation scenarios (parsed by `odsmc_sim::scenario`).
    #[serde(default)]
    pub scenario: Vec<toml::Table>,
}

/// A loaded spec: the parsed file, its path and the validated discrete plant.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The path it came from (for messages).
    pub path: String,
    /// The parsed file.
    pub spec: Spec,
    /// The discrete-time plant (discretised by ZOH if the file gave A, B).
    pub plant: StateSpace,
    /// The continuous plant when the file gave A, B.
    pub continuous: Option<StateSpace>,
}

impl Loaded {
    /// The plant's name (`name` key, else the file stem).
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            Path::new(&self.path)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "plant".into())
        })
    }
    /// An error about a key of this file.
    pub fn invalid(&self, key: &str, problem: impl Into<String>) -> SpecError {
        SpecError::Invalid { path: self.path.clone(), key: key.into(), problem: problem.into() }
    }
}

/// Reads and validates a spec file.
///
/// # Errors
/// [`SpecError`] naming the key and the problem.
pub fn load(path: &Path) -> Result<Loaded, SpecError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| SpecError::Io { path: path.display().to_string(), source: e })?;
    parse(&text, &path.display().to_string())
}

fn matrix(path: &str, key: &str, rows: &Rows) -> Result<Mat<f64>, SpecError> {
    let ncols = rows.first().map_or(0, Vec::len);
    if rows.is_empty() || ncols == 0 {
        return Err(SpecError::Invalid {
            path: path.into(),
            key: key.into(),
            problem: "must be a non-empty list of non-empty rows".into(),
        });
    }
    from_rows_with_cols(key, rows, ncols).map_err(|e| SpecError::Invalid {
        path: path.into(),
        key: key.into(),
        problem: lti_problem(&e),
    })
}

fn lti_problem(e: &odsmc_lti::LtiError) -> String {
    match e {
        odsmc_lti::LtiError::DimensionMismatch { expected, found, .. } => {
            format!("wrong size: expected {expected}, found {found}")
        }
        odsmc_lti::LtiError::NonFinite { row, col, value, .. } => {
            format!("entry [{row}][{col}] is not a finite number ({value})")
        }
        other => other.to_string(),
    }
}

/// Parses spec text (`path` is used in messages only).
///
/// # Errors
/// [`SpecError`] naming the key and the problem.
pub fn parse(text: &str, path: &str) -> Result<Loaded, SpecError> {
    if is_flight_spec(text) {
        return flight_plant(text, path);
    }
    let spec: Spec = toml::from_str(text)
        .map_err(|e| SpecError::Parse { path: path.into(), message: e.to_string().trim_end().to_string() })?;
    let inv = |key: &str, problem: String| SpecError::Invalid { path: path.into(), key: key.into(), problem };
    let p = spec.plant.clone().ok_or_else(|| inv("plant", "missing: a spec needs a [plant] table".into()))?;
    let ts = p
        .sample_time
        .ok_or_else(|| inv("plant.sample_time", "missing: the sample time in seconds is required".into()))?;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(inv("plant.sample_time", format!("must be a finite positive number of seconds, got {ts}")));
    }
    let c = matrix(
        path,
        "plant.C",
        p.c.as_ref().ok_or_else(|| inv("plant.C", "missing: the output matrix C is required".into()))?,
    )?;
    let d = match &p.d {
        Some(d) => Some(matrix(path, "plant.D", d)?),
        None => None,
    };
    let (discrete, continuous) = match (&p.g, &p.h, &p.a, &p.b) {
        (Some(g), Some(h), None, None) => {
            let (g, h) = (matrix(path, "plant.G", g)?, matrix(path, "plant.H", h)?);
            let sys = StateSpace::new(g, h, c, d, odsmc_lti::Domain::Discrete { ts }).map_err(|e| sys_err(path, &e))?;
            (sys, None)
        }
        (None, None, Some(a), Some(b)) => {
            let (a, b) = (matrix(path, "plant.A", a)?, matrix(path, "plant.B", b)?);
            let sys = StateSpace::new(a, b, c, d, odsmc_lti::Domain::Continuous).map_err(|e| sys_err(path, &e))?;
            let dsys =
                sys.c2d(ts).map_err(|e| inv("plant.A", format!("zero-order-hold discretisation failed: {e}")))?;
            (dsys, Some(sys))
        }
        (Some(_), None, _, _) | (None, Some(_), None, None) => {
            return Err(inv("plant", "a discrete plant needs both G and H".into()));
        }
        (None, None, Some(_), None) | (None, None, None, Some(_)) => {
            return Err(inv("plant", "a continuous plant needs both A and B".into()));
        }
        (None, None, None, None) => {
            return Err(inv("plant", "missing plant matrices: give G, H, C (discrete) or A, B, C (continuous)".into()));
        }
        _ => return Err(inv("plant", "give either G, H (discrete) or A, B (continuous), not both".into())),
    };
    let discrete = discrete
        .with_names(p.state_names.clone(), p.input_names.clone(), p.output_names.clone())
        .map_err(|e| sys_err(path, &e))?;
    let continuous = match continuous {
        Some(c) => Some(
            c.with_names(p.state_names.clone(), p.input_names.clone(), p.output_names.clone())
                .map_err(|e| sys_err(path, &e))?,
        ),
        None => None,
    };
    Ok(Loaded { path: path.into(), spec, plant: discrete, continuous })
}

/// A flight spec (`odsmc fly`, [`crate::fly::spec`]) is recognised by its `[aircraft]` table.
fn is_flight_spec(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("aircraft"))
}

/// A flight spec as a plant spec: the F-16 (the public stand-in for the HIRM) trimmed at the
/// design condition, its reduced (α, q, θ) model with input δe and output θ (§7.3), discretised
/// by ZOH at the design's sample time, and the spec's dynamic tracking ODSMC (§6.3) as the
/// `[design]`. `odsmc analyze`, `design` and `export` then treat the fighter like any plant.
fn flight_plant(text: &str, path: &str) -> Result<Loaded, SpecError> {
    use crate::fly::spec::{FlightSpec, Pole};
    use odsmc_sim::models::f16::{F16Longitudinal, pitch_model};
    let f = FlightSpec::parse(text, path)?;
    let inv = |key: &str, problem: String| SpecError::Invalid { path: path.into(), key: key.into(), problem };
    let condition = f.design_condition();
    let trim = condition.trim().map_err(|e| inv("design.condition", format!("trim failed: {e}")))?;
    let model = F16Longitudinal::new(trim.condition.xcg)
        .and_then(|ac| pitch_model(&ac, &trim))
        .map_err(|e| inv("design.condition", format!("linearisation failed: {e}")))?;
    let ts = f.design.sample_time;
    let plant = model.c2d(ts).map_err(|e| inv("design.sample_time", format!("zero-order hold failed: {e}")))?;
    let poles = |v: &[Pole]| {
        v.iter()
            .map(|p| match *p {
                Pole::Real(x) => PoleSpec::Real(x),
                Pole::Complex(z) => PoleSpec::Complex(z),
            })
            .collect::<Vec<_>>()
    };
    let design = DesignSpec {
        method: Some("dynamic-integral".into()),
        omega_poles: Some(poles(&f.design.omega_poles)),
        sliding_poles: Some(poles(&f.design.sliding_poles)),
        sr: Some(MatrixOrScalar::Scalar(f.design.sr)),
        ..DesignSpec::default()
    };
    let spec = Spec {
        name: Some(f.name.clone()),
        description: Some(format!(
            "F-16 longitudinal model of Stevens & Lewis (stand-in for the HIRM) trimmed at {} and \
             linearised to (α, q, θ) → θ, τ = {ts} s: dynamic tracking ODSMC of §6.3 by the §7.3 method",
            condition.label()
        )),
        plant: None,
        design: Some(design),
        robustness: None,
        scenario: Vec::new(),
    };
    Ok(Loaded { path: path.into(), spec, plant, continuous: Some(model) })
}

fn sys_err(path: &str, e: &odsmc_lti::LtiError) -> SpecError {
    match e {
        odsmc_lti::LtiError::DimensionMismatch { matrix, expected, found } => SpecError::Invalid {
            path: path.into(),
            key: format!("plant.{matrix}"),
            problem: format!("wrong size: expected {expected}, found {found}"),
        },
        other => SpecError::Invalid { path: path.into(), key: "plant".into(), problem: other.to_string() },
    }
}

/// Converts a list of pole specs, checking finiteness.
///
/// # Errors
/// [`SpecError::Invalid`] for NaN/∞ entries.
pub fn poles(l: &Loaded, key: &str, v: &[PoleSpec]) -> Result<Vec<c64>, SpecError> {
    let out: Vec<c64> = v.iter().map(|p| p.to_c64()).collect();
    if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(l.invalid(key, "poles must be finite numbers or [re, im] pairs"));
    }
    Ok(out)
}

/// Converts a matrix of a spec key.
///
/// # Errors
/// [`SpecError::Invalid`] for ragged, empty or non-finite matrices.
pub fn spec_matrix(l: &Loaded, key: &str, rows: &Rows) -> Result<Mat<f64>, SpecError> {
    matrix(&l.path, key, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "motor"
[plant]
sample_time = 0.03
G = [[1.0, 0.0646, 0.0065], [0.0, 0.6282, 0.0791], [0.0, -0.3591, -0.043]]
H = [[0.0405], [1.106], [1.5651]]
C = [[1.0, 0.0, 0.0]]
"#;

    #[test]
    fn good_spec_loads() {
        let l = parse(GOOD, "x.toml").unwrap();
        assert_eq!(l.plant.nstates(), 3);
        assert_eq!(l.plant.ts(), Some(0.03));
        assert_eq!(l.name(), "motor");
    }

    #[test]
    fn each_bad_case_names_its_key() {
        let cases = [
            (GOOD.replace("sample_time = 0.03\n", ""), "plant.sample_time"),
            (GOOD.replace("[0.0, 0.6282, 0.0791]", "[0.0, 0.6282]"), "plant.G"),
            (GOOD.replace("[[0.0405], [1.106], [1.5651]]", "[[0.0405], [1.106]]"), "plant.H"),
            (GOOD.replace("C = [[1.0, 0.0, 0.0]]", "C = [[1.0, 0.0]]"), "plant.C"),
            (GOOD.replace("sample_time = 0.03", "sample_time = -1.0"), "plant.sample_time"),
            (GOOD.replace("1.106", "nan"), "plant.H"),
            (GOOD.replace("H = ", "Hx = "), "Hx"),
        ];
        for (text, key) in cases {
            let e = parse(&text, "x.toml").unwrap_err().to_string();
            assert!(e.contains(key), "{key}: {e}");
        }
    }
}
