//! State-space systems in continuous or discrete time.
//!
//! Continuous time: `ẋ = A x + B u`, `y = C x + D u`.
//! Discrete time (sample time τ): `x(k+1) = G x(k) + H u(k)`, `y(k) = C x(k) + D u(k)`;
//! the thesis writes (G, H) for the discrete pair, and [`StateSpace::a`]/[`StateSpace::b`] return
//! it for a discrete system.

use crate::error::{LtiError, Result};
use crate::linalg::{check_finite, check_shape, eigenvalues};
use faer::{Mat, MatRef, c64};

/// Continuous or discrete time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// Continuous time (derivatives).
    Continuous,
    /// Discrete time with sample time `ts` seconds.
    Discrete {
        /// Sample time τ in seconds (finite, > 0).
        ts: f64,
    },
}

/// A linear time-invariant state-space system, validated on construction.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    domain: Domain,
    /// Optional state names (empty, or one per state).
    pub state_names: Vec<String>,
    /// Optional input names (empty, or one per input).
    pub input_names: Vec<String>,
    /// Optional output names (empty, or one per output).
    pub output_names: Vec<String>,
}

impl StateSpace {
    /// Builds and validates a system. `d = None` means `D = 0`.
    ///
    /// # Errors
    /// [`LtiError::DimensionMismatch`] for inconsistent sizes (A n×n, B n×m, C p×n, D p×m),
    /// [`LtiError::NonFinite`] for NaN/∞ entries, [`LtiError::InvalidArgument`] for a sample time
    /// that is not finite and positive.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Option<Mat<f64>>, domain: Domain) -> Result<Self> {
        let (an, bn) = match domain {
            Domain::Continuous => ("A", "B"),
            Domain::Discrete { .. } => ("G", "H"),
        };
        let n = a.nrows();
        check_shape(an, a.as_ref(), n, n, "square, n×n")?;
        if b.nrows() != n {
            return Err(LtiError::DimensionMismatch {
                matrix: bn.into(),
                expected: format!("{n} rows (n, the number of states)"),
                found: format!("{}×{}", b.nrows(), b.ncols()),
            });
        }
        let m = b.ncols();
        if c.ncols() != n {
            return Err(LtiError::DimensionMismatch {
                matrix: "C".into(),
                expected: format!("{n} columns (n, the number of states)"),
                found: format!("{}×{}", c.nrows(), c.ncols()),
            });
        }
        let p = c.nrows();
        let d = match d {
            Some(d) => {
                check_shape("D", d.as_ref(), p, m, "p×m")?;
                d
            }
            None => Mat::zeros(p, m),
        };
        check_finite(an, a.as_ref())?;
        check_finite(bn, b.as_ref())?;
        check_finite("C", c.as_ref())?;
        check_finite("D", d.as_ref())?;
        if let Domain::Discrete { ts } = domain {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(LtiError::InvalidArgument {
                    name: "sample_time".into(),
                    reason: format!("must be a finite positive number of seconds, got {ts}"),
                });
            }
        }
        Ok(Self { a, b, c, d, domain, state_names: Vec::new(), input_names: Vec::new(), output_names: Vec::new() })
    }

    /// Continuous-time system `ẋ = Ax + Bu`, `y = Cx` (D = 0).
    pub fn continuous(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>) -> Result<Self> {
        Self::new(a, b, c, None, Domain::Continuous)
    }

    /// Discrete-time system `x(k+1) = Gx + Hu`, `y = Cx` (D = 0) with sample time `ts`.
    pub fn discrete(g: Mat<f64>, h: Mat<f64>, c: Mat<f64>, ts: f64) -> Result<Self> {
        Self::new(g, h, c, None, Domain::Discrete { ts })
    }

    /// Sets the signal names (each list empty or of the right length).
    ///
    /// # Errors
    /// [`LtiError::DimensionMismatch`] if a non-empty list has the wrong length.
    pub fn with_names(mut self, states: Vec<String>, inputs: Vec<String>, outputs: Vec<String>) -> Result<Self> {
        for (what, v, n) in [
            ("state_names", &states, self.nstates()),
            ("input_names", &inputs, self.ninputs()),
            ("output_names", &outputs, self.noutputs()),
        ] {
            if !v.is_empty() && v.len() != n {
                return Err(LtiError::DimensionMismatch {
                    matrix: what.into(),
                    expected: format!("{n} names"),
                    found: format!("{} names", v.len()),
                });
            }
        }
        self.state_names = states;
        self.input_names = inputs;
        self.output_names = outputs;
        Ok(self)
    }

    /// State matrix (A, or G in discrete time).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// Input matrix (B, or H in discrete time).
    pub fn b(&self) -> MatRef<'_, f64> {
        self.b.as_ref()
    }
    /// Output matrix C.
    pub fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    /// Feedthrough matrix D.
    pub fn d(&self) -> MatRef<'_, f64> {
        self.d.as_ref()
    }
    /// Continuous or discrete.
    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Sample time, `None` in continuous time.
    pub fn ts(&self) -> Option<f64> {
        match self.domain {
            Domain::Continuous => None,
            Domain::Discrete { ts } => Some(ts),
        }
    }
    /// `true` for a discrete-time system.
    pub fn is_discrete(&self) -> bool {
        matches!(self.domain, Domain::Discrete { .. })
    }
    /// Number of states n.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }

    /// Poles: the eigenvalues of A (or G), sorted by decreasing modulus.
    pub fn poles(&self) -> Result<Vec<c64>> {
        eigenvalues(self.a.as_ref())
    }

    /// Zero-order-hold discretisation at sample time `ts` (exact for inputs held constant over
    /// each interval); C and D are unchanged. Names are kept.
    ///
    /// # Errors
    /// [`LtiError::InvalidArgument`] if the system is already discrete or `ts` is not positive.
    pub fn c2d(&self, ts: f64) -> Result<Self> {
        if self.is_discrete() {
            return Err(LtiError::InvalidArgument {
                name: "system".into(),
                reason: "c2d needs a continuous-time system; this one is already discrete".into(),
            });
        }
        let (g, h) = crate::expm::zoh(self.a.as_ref(), self.b.as_ref(), ts)?;
        let mut out = Self::new(g, h, self.c.clone(), Some(self.d.clone()), Domain::Discrete { ts })?;
        out.state_names = self.state_names.clone();
        out.input_names = self.input_names.clone();
        out.output_names = self.output_names.clone();
        Ok(out)
    }

    /// Stability: all poles strictly inside the unit disk (discrete) or the open left half plane
    /// (continuous).
    pub fn is_stable(&self) -> Result<bool> {
        let p = self.poles()?;
        Ok(match self.domain {
            Domain::Continuous => p.iter().all(|z| z.re < 0.0),
            Domain::Discrete { .. } => p.iter().all(|z| z.norm() < 1.0),
        })
    }
}
