//! Control laws evaluated at the sample instants: the LTI controller of every ODSMC design and the
//! nonlinear sliding-mode laws of Chapter 2 and §5.5.1, behind one trait, [`ControlLaw`], which
//! users can implement for their own laws.
//!
//! **State feedback.** The laws [`UnitVectorSmc`], [`ReachingLaw`], [`MinMaxLaw`] and the switched
//! term of [`SwitchedLti`] need the plant state `x` (they say so through
//! [`ControlLaw::plant_state_dim`]). They cannot be implemented from the measured outputs alone —
//! the thesis uses them as benchmarks (§2.2–2.3) and, for (5.5.7), explicitly says that `Sx(k)`
//! "cannot be calculated based on output measurements alone". The engine hands them the true plant
//! state in the plant's own (physical) coordinates.
//!
//! **sign.** `sign(0) = 0` (the mathematical signum); with floating-point states an exact zero
//! only occurs at an exact equilibrium.

use crate::error::{Result, SimError, check_finite_slice, check_len};
use faer::{Mat, MatRef};
use odsmc_lti::Controller;
use odsmc_lti::linalg::{check_shape, inverse, max_abs_diff, min_eig_sym, solve};

/// A discrete-time control law `u(k) = κ(t, y(k), r(k), x(k), x_c(k))` with internal state `x_c`.
///
/// The engine calls [`ControlLaw::compute`] once per sample, in order; `compute` writes `u(k)` and
/// advances the internal state to `x_c(k+1)`. Implementations must not allocate in `compute`.
pub trait ControlLaw {
    /// A short description for reports and plot legends.
    fn name(&self) -> String;
    /// Number of plant inputs it drives.
    fn nu(&self) -> usize;
    /// Number of measured plant outputs it reads, or `None` if it reads none.
    fn ny(&self) -> Option<usize>;
    /// Number of reference channels.
    fn nr(&self) -> usize;
    /// Dimension of the plant state it reads, or `None` for a pure output-feedback law.
    fn plant_state_dim(&self) -> Option<usize> {
        None
    }
    /// Number of internal states.
    fn nstates(&self) -> usize {
        0
    }
    /// The internal state `x_c(k)` (length [`ControlLaw::nstates`]).
    fn state(&self) -> &[f64] {
        &[]
    }
    /// Sets the initial internal state `x_c(0)` (used by every later [`ControlLaw::reset`]).
    ///
    /// # Errors
    /// Wrong length or non-finite entries.
    fn set_initial_state(&mut self, xc0: &[f64]) -> Result<()> {
        check_len("initial controller state", xc0.len(), self.nstates())
    }
    /// Restores the initial internal state.
    fn reset(&mut self) {}
    /// Computes `u(k)` from the measured output `y` (length `ny` or empty), the reference `r`,
    /// the plant state `x` (physical coordinates; only meaningful to state-feedback laws) at time
    /// `t = kτ`, and advances the internal state.
    fn compute(&mut self, t: f64, y: &[f64], r: &[f64], x: &[f64], u: &mut [f64]);
}

/// Which state vector a matrix (a Lyapunov matrix P, a surface S) refers to, built from the plant
/// state `x_p` (physical coordinates) and the controller state `x_c` (integrator and compensator
/// states, in the controller's own order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StateLayout {
    /// `x = x_p`.
    #[default]
    Plant,
    /// `x = col(x_c, x_p)` — e.g. `col(x_r, x_p)` of the integral-action designs (5.2.4).
    ControllerPlant,
    /// `x = col(x_p, x_c)` — the ordering of [`Controller::closed_loop`].
    PlantController,
}

impl StateLayout {
    /// Length of the assembled state.
    pub fn dim(self, nx: usize, nxc: usize) -> usize {
        match self {
            StateLayout::Plant => nx,
            _ => nx + nxc,
        }
    }

    /// Writes the assembled state into `out` (length [`StateLayout::dim`]).
    pub fn assemble(self, xp: &[f64], xc: &[f64], out: &mut [f64]) {
        match self {
            StateLayout::Plant => out.copy_from_slice(xp),
            StateLayout::ControllerPlant => {
                out[..xc.len()].copy_from_slice(xc);
                out[xc.len()..].copy_from_slice(xp);
            }
            StateLayout::PlantController => {
                out[..xp.len()].copy_from_slice(xp);
                out[xp.len()..].copy_from_slice(xc);
            }
        }
    }

    /// Name used in reports: `"x_p"`, `"col(x_c, x_p)"`, `"col(x_p, x_c)"`.
    pub fn describe(self) -> &'static str {
        match self {
            StateLayout::Plant => "x_p",
            StateLayout::ControllerPlant => "col(x_c, x_p)",
            StateLayout::PlantController => "col(x_p, x_c)",
        }
    }
}

fn matvec_add(m: MatRef<'_, f64>, x: &[f64], out: &mut [f64], scale: f64) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (j, v) in x.iter().enumerate() {
            s += m[(i, j)] * v;
        }
        *o += scale * s;
    }
}

fn signum0(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The LTI controller `x_c(k+1) = A x_c + B_y y + B_r r`, `u = C x_c + D_y y + D_r r`
/// ([`Controller`], the output of every design method).
#[derive(Debug, Clone)]
pub struct LtiLaw {
    /// The controller.
    pub controller: Controller,
    xc: Vec<f64>,
    xc0: Vec<f64>,
    scratch: Vec<f64>,
}

impl LtiLaw {
    /// Wraps a controller with zero initial state.
    pub fn new(controller: Controller) -> Self {
        let q = controller.order();
        Self { controller, xc: vec![0.0; q], xc0: vec![0.0; q], scratch: vec![0.0; q] }
    }
}

impl ControlLaw for LtiLaw {
    fn name(&self) -> String {
        format!("LTI controller (order {})", self.controller.order())
    }
    fn nu(&self) -> usize {
        self.controller.nu()
    }
    fn ny(&self) -> Option<usize> {
        Some(self.controller.ny())
    }
    fn nr(&self) -> usize {
        self.controller.nr()
    }
    fn nstates(&self) -> usize {
        self.controller.order()
    }
    fn state(&self) -> &[f64] {
        &self.xc
    }
    fn set_initial_state(&mut self, xc0: &[f64]) -> Result<()> {
        check_len("initial controller state", xc0.len(), self.nstates())?;
        check_finite_slice("initial controller state", xc0)?;
        self.xc0.copy_from_slice(xc0);
        self.xc.copy_from_slice(xc0);
        Ok(())
    }
    fn reset(&mut self) {
        self.xc.copy_from_slice(&self.xc0);
    }
    fn compute(&mut self, _t: f64, y: &[f64], r: &[f64], _x: &[f64], u: &mut [f64]) {
        self.controller.step(&mut self.xc, y, r, u, &mut self.scratch);
    }
}

/// `HᵀPH` (m×m) for a Lyapunov matrix P and input matrix H given **in the same coordinates**
/// (errata 8: (5.5.7) as printed mixes the canonical H̄ with the original-coordinate P).
///
/// # Errors
/// Shape mismatch.
pub fn hph(h: MatRef<'_, f64>, p: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = h.nrows();
    check_shape("P", p, n, n, "n×n, the state P refers to")?;
    Ok(h.transpose() * p * h)
}

/// The discontinuous discrete law (5.5.7): the LTI controller plus a switched term,
/// `u(k) = u_lin(k) − η (HᵀPH)⁻¹ sign(S x(k))`, with `x` assembled by `layout` from the
/// controller state `x_c(k)` and the plant state (for §5.5.1 `x = col(x_r, x_p)`,
/// [`StateLayout::ControllerPlant`]). Needs the plant state: not implementable from outputs alone.
#[derive(Debug, Clone)]
pub struct SwitchedLti {
    lin: LtiLaw,
    s: Mat<f64>,
    w: Mat<f64>,
    /// Switching gain η ≥ 0.
    pub eta: f64,
    layout: StateLayout,
    nx: usize,
    z: Vec<f64>,
    sz: Vec<f64>,
}

impl SwitchedLti {
    /// Builds the law from the linear part, the surface `S` (m × dim(x)), `HᵀPH` (m×m, see
    /// [`hph`]), `η` and the layout of x; `nx` is the plant's state dimension.
    ///
    /// # Errors
    /// Shape mismatch, η negative or not finite, HᵀPH singular.
    pub fn new(
        controller: Controller,
        s: Mat<f64>,
        hph: MatRef<'_, f64>,
        eta: f64,
        layout: StateLayout,
        nx: usize,
    ) -> Result<Self> {
        let m = controller.nu();
        let q = controller.order();
        let nz = layout.dim(nx, q);
        check_shape("S", s.as_ref(), m, nz, &format!("m × dim({})", layout.describe()))?;
        check_shape("HᵀPH", hph, m, m, "m×m")?;
        if !(eta.is_finite() && eta >= 0.0) {
            return Err(SimError::InvalidArgument {
                name: "eta".into(),
                reason: format!("the switching gain η of (5.5.7) must be finite and ≥ 0, got {eta}"),
            });
        }
        let w = inverse("HᵀPH", hph, "the switched term of (5.5.7) uses (HᵀPH)⁻¹")?;
        Ok(Self { lin: LtiLaw::new(controller), s, w, eta, layout, nx, z: vec![0.0; nz], sz: vec![0.0; m] })
    }

    /// The surface S.
    pub fn surface(&self) -> MatRef<'_, f64> {
        self.s.as_ref()
    }
}

impl ControlLaw for SwitchedLti {
    fn name(&self) -> String {
        format!("LTI controller + switched term (5.5.7), η = {}", self.eta)
    }
    fn nu(&self) -> usize {
        self.lin.nu()
    }
    fn ny(&self) -> Option<usize> {
        self.lin.ny()
    }
    fn nr(&self) -> usize {
        self.lin.nr()
    }
    fn plant_state_dim(&self) -> Option<usize> {
        Some(self.nx)
    }
    fn nstates(&self) -> usize {
        self.lin.nstates()
    }
    fn state(&self) -> &[f64] {
        self.lin.state()
    }
    fn set_initial_state(&mut self, xc0: &[f64]) -> Result<()> {
        self.lin.set_initial_state(xc0)
    }
    fn reset(&mut self) {
        self.lin.reset();
    }
    fn compute(&mut self, t: f64, y: &[f64], r: &[f64], x: &[f64], u: &mut [f64]) {
        // S x(k) uses x_c(k), before the linear part advances it.
        self.layout.assemble(x, &self.lin.xc, &mut self.z);
        self.sz.fill(0.0);
        matvec_add(self.s.as_ref(), &self.z, &mut self.sz, 1.0);
        for v in self.sz.iter_mut() {
            *v = signum0(*v);
        }
        self.lin.compute(t, y, r, x, u);
        matvec_add(self.w.as_ref(), &self.sz, u, -self.eta);
    }
}

/// Solves the Lyapunov equation `P Φ + Φᵀ P = −I` (2.2.21) for symmetric P by the Kronecker
/// form `(I ⊗ Φᵀ + Φᵀ ⊗ I) vec(P) = −vec(I)` (small m only), and checks `P ≻ 0`.
///
/// # Errors
/// Φ not Hurwitz (P not positive definite) or the equation singular.
pub fn lyapunov_continuous(phi: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let m = phi.nrows();
    check_shape("Φ", phi, m, m, "m×m")?;
    let mm = m * m;
    // vec index: P[(i, j)] ↦ i + j m (column-major). (PΦ)ᵢⱼ = Σₖ Pᵢₖ Φₖⱼ, (ΦᵀP)ᵢⱼ = Σₖ Φₖᵢ Pₖⱼ.
    let mut k = Mat::<f64>::zeros(mm, mm);
    for i in 0..m {
        for j in 0..m {
            let row = i + j * m;
            for l in 0..m {
                k[(row, i + l * m)] += phi[(l, j)];
                k[(row, l + j * m)] += phi[(l, i)];
            }
        }
    }
    let rhs = Mat::from_fn(mm, 1, |r, _| if r % (m + 1) == 0 { -1.0 } else { 0.0 });
    let v = solve("I⊗Φᵀ + Φᵀ⊗I", k.as_ref(), rhs.as_ref(), "(2.2.21) needs Φ without eigenvalue pairs λᵢ + λⱼ = 0")?;
    let p = Mat::from_fn(m, m, |i, j| 0.5 * (v[(i + j * m, 0)] + v[(j + i * m, 0)]));
    if min_eig_sym(p.as_ref())? <= 0.0 {
        return Err(SimError::InvalidArgument {
            name: "Phi".into(),
            reason: "Φ must be Hurwitz (stable) so that P₂ of (2.2.21) is positive definite".into(),
        });
    }
    Ok(p)
}

/// A sliding surface for the continuous plant (A, B) by the regular form of §2.2.1: an orthogonal
/// T with `T B = [0; B₂]` (from the SVD of B: the last m rows of T span range B), the partition
/// `T A Tᵀ = [A₁₁ A₁₂; A₂₁ A₂₂]`, and `S = [K I] T` with `K = A₁₂⁻¹ (A₁₁ − diag(poles))`, so that
/// the sliding motion (2.2.15) `ẋ₁ = (A₁₁ − A₁₂K) x₁` has the given real poles.
///
/// This explicit solution needs A₁₂ square and invertible (n − m = m, e.g. the DH-Beaver of
/// §2.2.3); other shapes need a pole-placement design of K for the pair (A₁₁, A₁₂).
///
/// Returns `(S, T)`.
///
/// # Errors
/// Shapes (n ≠ 2m or `poles.len() ≠ m`), B not of full column rank, A₁₂ singular.
pub fn regular_form_surface(a: MatRef<'_, f64>, b: MatRef<'_, f64>, poles: &[f64]) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    check_shape("A", a, n, n, "n×n")?;
    let m = b.ncols();
    check_shape("B", b, n, m, "n×m")?;
    if n != 2 * m || poles.len() != m {
        return Err(SimError::InvalidArgument {
            name: "regular_form_surface".into(),
            reason: format!(
                "the explicit K = A₁₂⁻¹(A₁₁ − diag(poles)) needs n = 2m and m poles; got n = {n}, m = {m}, {} poles",
                poles.len()
            ),
        });
    }
    let (u, sv, _) = odsmc_lti::linalg::svd_full(b)?;
    if sv.last().copied().unwrap_or(0.0) <= n as f64 * f64::EPSILON * sv[0] {
        return Err(SimError::InvalidArgument {
            name: "B".into(),
            reason: "must have full column rank for the regular form (2.2.5)".into(),
        });
    }
    // T = [U₂ᵀ; U₁ᵀ], U₁ = the first m left singular vectors (range of B).
    let t = Mat::from_fn(n, n, |i, j| if i < n - m { u[(j, i + m)] } else { u[(j, i - (n - m))] });
    let ah = &t * a * t.transpose();
    let a11 = ah.as_ref().submatrix(0, 0, n - m, n - m).to_owned();
    let a12 = ah.as_ref().submatrix(0, n - m, n - m, m).to_owned();
    let target = Mat::from_fn(m, m, |i, j| if i == j { poles[i] } else { 0.0 });
    let k = solve("A₁₂", a12.as_ref(), (&a11 - &target).as_ref(), "K = A₁₂⁻¹(A₁₁ − diag(poles)) needs A₁₂ invertible")?;
    let ki = Mat::from_fn(m, n, |i, j| {
        if j < n - m {
            k[(i, j)]
        } else if j - (n - m) == i {
            1.0
        } else {
            0.0
        }
    });
    Ok((&ki * &t, t))
}

/// The continuous-time unit-vector sliding mode controller of §2.2.2, (2.2.25)–(2.2.27) with the
/// smoothing (2.2.38):
///
/// `u = −(SB)⁻¹(SA − ΦS) x − ρ (SB)⁻¹ P₂ s / (‖P₂ s‖ + δ)`, `s = S x`,
///
/// with `P₂Φ + ΦᵀP₂ = −I` (2.2.21). `δ = 0` is the discontinuous law (the unit vector is taken
/// as 0 at s = 0). In the engine it is evaluated at the sample instants and held (the
/// sample-and-hold implementation of §2.3); a small sample time approximates continuous
/// operation (Figs 2.2.1–2.2.4). State feedback: not implementable from outputs alone unless C = I.
#[derive(Debug, Clone)]
pub struct UnitVectorSmc {
    s: Mat<f64>,
    lin: Mat<f64>,
    nmat: Mat<f64>,
    p2: Mat<f64>,
    /// Gain ρ of the unit-vector term (input units).
    pub rho: f64,
    /// Smoothing δ ≥ 0 of (2.2.38).
    pub delta: f64,
    sv: Vec<f64>,
    ps: Vec<f64>,
}

impl UnitVectorSmc {
    /// Builds the law from the continuous plant (A, B), the surface S (m×n), Φ (m×m, Hurwitz),
    /// ρ ≥ 0 and δ ≥ 0; P₂ is computed from (2.2.21).
    ///
    /// # Errors
    /// Shape mismatch, SB singular, Φ not Hurwitz, ρ or δ negative.
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        s: MatRef<'_, f64>,
        phi: MatRef<'_, f64>,
        rho: f64,
        delta: f64,
    ) -> Result<Self> {
        let p2 = lyapunov_continuous(phi)?;
        Self::with_p2(a, b, s, phi, p2.as_ref(), rho, delta)
    }

    /// As [`UnitVectorSmc::new`] with P₂ given (s.p.d., m×m).
    ///
    /// # Errors
    /// As [`UnitVectorSmc::new`], and P₂ not positive definite.
    pub fn with_p2(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        s: MatRef<'_, f64>,
        phi: MatRef<'_, f64>,
        p2: MatRef<'_, f64>,
        rho: f64,
        delta: f64,
    ) -> Result<Self> {
        let n = a.nrows();
        check_shape("A", a, n, n, "n×n")?;
        let m = b.ncols();
        check_shape("B", b, n, m, "n×m")?;
        check_shape("S", s, m, n, "m×n")?;
        check_shape("Φ", phi, m, m, "m×m")?;
        check_shape("P₂", p2, m, m, "m×m")?;
        for (name, v) in [("rho", rho), ("delta", delta)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::InvalidArgument { name: name.into(), reason: format!("must be ≥ 0, got {v}") });
            }
        }
        if max_abs_diff(p2, p2.transpose()) > 1e-12 * odsmc_lti::linalg::max_abs(p2).max(1.0) || min_eig_sym(p2)? <= 0.0
        {
            return Err(SimError::InvalidArgument {
                name: "P2".into(),
                reason: "P₂ must be symmetric positive definite (2.2.21)".into(),
            });
        }
        let sb = s * b;
        let nmat = inverse("SB", sb.as_ref(), "the equivalent control (2.2.26) needs SB nonsingular")?;
        let lin = &nmat * (s * a - phi * s);
        Ok(Self { s: s.to_owned(), lin, nmat, p2: p2.to_owned(), rho, delta, sv: vec![0.0; m], ps: vec![0.0; m] })
    }

    /// P₂ of (2.2.21).
    pub fn p2(&self) -> MatRef<'_, f64> {
        self.p2.as_ref()
    }
    /// The surface S.
    pub fn surface(&self) -> MatRef<'_, f64> {
        self.s.as_ref()
    }
}

impl ControlLaw for UnitVectorSmc {
    fn name(&self) -> String {
        format!("unit-vector SMC (2.2.25)-(2.2.27), ρ = {}, δ = {}", self.rho, self.delta)
    }
    fn nu(&self) -> usize {
        self.nmat.nrows()
    }
    fn ny(&self) -> Option<usize> {
        None
    }
    fn nr(&self) -> usize {
        0
    }
    fn plant_state_dim(&self) -> Option<usize> {
        Some(self.s.ncols())
    }
    fn compute(&mut self, _t: f64, _y: &[f64], _r: &[f64], x: &[f64], u: &mut [f64]) {
        u.fill(0.0);
        matvec_add(self.lin.as_ref(), x, u, -1.0);
        self.sv.fill(0.0);
        matvec_add(self.s.as_ref(), x, &mut self.sv, 1.0);
        self.ps.fill(0.0);
        matvec_add(self.p2.as_ref(), &self.sv, &mut self.ps, 1.0);
        let nrm = self.ps.iter().map(|v| v * v).sum::<f64>().sqrt();
        let den = nrm + self.delta;
        if den > 0.0 && nrm > 0.0 {
            for v in self.ps.iter_mut() {
                *v /= den;
            }
            matvec_add(self.nmat.as_ref(), &self.ps, u, -self.rho);
        }
    }
}

/// Reaching laws for the discrete plant `x(k+1) = G x + H u` with surface `s = S x`:
///
/// * Gao et al. (1995), (2.3.11): `s(k+1) = Φ s(k) − K_s sign(s(k))`, Φ diagonal with
///   `0 ≤ Φᵢᵢ < 1`, `K_s,ᵢ > 0`; (2.3.10) is the single-input case `Φ = 1 − qτ`, `K_s = ετ`;
/// * the linear reaching law (2.3.14) of Hui & Żak (1999): `s(k+1) = Φ s(k)` (K_s = 0).
///
/// Solving `S(Gx + Hu) = ΦSx − K_s sign(Sx)` for u gives
/// `u = (SH)⁻¹ [(ΦS − SG) x − K_s sign(S x)]`. State feedback.
#[derive(Debug, Clone)]
pub struct ReachingLaw {
    s: Mat<f64>,
    lin: Mat<f64>,
    shinv: Mat<f64>,
    ks: Vec<f64>,
    sv: Vec<f64>,
    gao: bool,
}

impl ReachingLaw {
    fn build(g: MatRef<'_, f64>, h: MatRef<'_, f64>, s: MatRef<'_, f64>, phi: &[f64], ks: Vec<f64>) -> Result<Self> {
        let n = g.nrows();
        check_shape("G", g, n, n, "n×n")?;
        let m = h.ncols();
        check_shape("H", h, n, m, "n×m")?;
        check_shape("S", s, m, n, "m×n")?;
        check_len("Phi (diagonal)", phi.len(), m)?;
        check_len("K_s", ks.len(), m)?;
        for (i, p) in phi.iter().enumerate() {
            if !(0.0..1.0).contains(p) {
                return Err(SimError::InvalidArgument {
                    name: format!("Phi[{i}]"),
                    reason: format!("(2.3.11)/(2.3.14) need 0 ≤ Φᵢᵢ < 1, got {p}"),
                });
            }
        }
        let sh = s * h;
        let shinv = inverse("SH", sh.as_ref(), "the reaching laws (2.3.11)/(2.3.14) need SH nonsingular")?;
        let phim = Mat::from_fn(m, m, |i, j| if i == j { phi[i] } else { 0.0 });
        let lin = &shinv * (&phim * s - s * g);
        let gao = ks.iter().any(|&k| k != 0.0);
        Ok(Self { s: s.to_owned(), lin, shinv, ks, sv: vec![0.0; m], gao })
    }

    /// Gao's multi-input reaching law (2.3.11) with diagonal Φ (`phi`) and gains `ks > 0`.
    ///
    /// # Errors
    /// Shapes, Φᵢᵢ outside [0, 1), K_s,ᵢ ≤ 0, SH singular.
    pub fn gao(g: MatRef<'_, f64>, h: MatRef<'_, f64>, s: MatRef<'_, f64>, phi: &[f64], ks: &[f64]) -> Result<Self> {
        if let Some((i, k)) = ks.iter().enumerate().find(|(_, k)| !(k.is_finite() && **k > 0.0)) {
            return Err(SimError::InvalidArgument {
                name: format!("K_s[{i}]"),
                reason: format!("Gao's law (2.3.11) needs K_s,ᵢ > 0, got {k}"),
            });
        }
        Self::build(g, h, s, phi, ks.to_vec())
    }

    /// The single-input Gao law (2.3.10): `s(k+1) − s(k) = −qτ s(k) − ετ sign(s(k))`.
    ///
    /// # Errors
    /// `q, ε ≤ 0`, `1 − qτ ≤ 0`, or as [`ReachingLaw::gao`].
    pub fn gao_single_input(
        g: MatRef<'_, f64>,
        h: MatRef<'_, f64>,
        s: MatRef<'_, f64>,
        q: f64,
        eps: f64,
        tau: f64,
    ) -> Result<Self> {
        if !(q > 0.0 && eps > 0.0 && tau > 0.0 && 1.0 - q * tau > 0.0) {
            return Err(SimError::InvalidArgument {
                name: "q, epsilon".into(),
                reason: format!("(2.3.10) needs q > 0, ε > 0 and 1 − qτ > 0; got q = {q}, ε = {eps}, τ = {tau}"),
            });
        }
        Self::gao(g, h, s, &[1.0 - q * tau], &[eps * tau])
    }

    /// The linear reaching law (2.3.14) with diagonal Φ.
    ///
    /// # Errors
    /// Shapes, Φᵢᵢ outside [0, 1), SH singular.
    pub fn linear(g: MatRef<'_, f64>, h: MatRef<'_, f64>, s: MatRef<'_, f64>, phi: &[f64]) -> Result<Self> {
        Self::build(g, h, s, phi, vec![0.0; h.ncols()])
    }

    /// The surface S.
    pub fn surface(&self) -> MatRef<'_, f64> {
        self.s.as_ref()
    }
}

impl ControlLaw for ReachingLaw {
    fn name(&self) -> String {
        if self.gao { "Gao reaching law (2.3.11)".into() } else { "linear reaching law (2.3.14)".into() }
    }
    fn nu(&self) -> usize {
        self.shinv.nrows()
    }
    fn ny(&self) -> Option<usize> {
        None
    }
    fn nr(&self) -> usize {
        0
    }
    fn plant_state_dim(&self) -> Option<usize> {
        Some(self.s.ncols())
    }
    fn compute(&mut self, _t: f64, _y: &[f64], _r: &[f64], x: &[f64], u: &mut [f64]) {
        u.fill(0.0);
        matvec_add(self.lin.as_ref(), x, u, 1.0);
        if self.gao {
            self.sv.fill(0.0);
            matvec_add(self.s.as_ref(), x, &mut self.sv, 1.0);
            for (v, k) in self.sv.iter_mut().zip(&self.ks) {
                *v = k * signum0(*v);
            }
            matvec_add(self.shinv.as_ref(), &self.sv, u, -1.0);
        }
    }
}

/// The discrete state-feedback min-max law (2.3.19), `u = −(HᵀPH)⁻¹ HᵀPG x`, with the surface
/// `S = HᵀP` (Prop. 2.3.1). State feedback.
#[derive(Debug, Clone)]
pub struct MinMaxLaw {
    k: Mat<f64>,
    s: Mat<f64>,
}

impl MinMaxLaw {
    /// Builds the law from (G, H) and a symmetric positive definite P.
    ///
    /// # Errors
    /// Shapes, P not s.p.d., HᵀPH singular.
    pub fn new(g: MatRef<'_, f64>, h: MatRef<'_, f64>, p: MatRef<'_, f64>) -> Result<Self> {
        let n = g.nrows();
        check_shape("G", g, n, n, "n×n")?;
        check_shape("H", h, n, h.ncols(), "n×m")?;
        check_shape("P", p, n, n, "n×n")?;
        if max_abs_diff(p, p.transpose()) > 1e-9 * odsmc_lti::linalg::max_abs(p).max(1.0) || min_eig_sym(p)? <= 0.0 {
            return Err(SimError::InvalidArgument {
                name: "P".into(),
                reason: "the min-max law (2.3.19) needs a symmetric positive definite P".into(),
            });
        }
        let s = h.transpose() * p;
        let m = hph(h, p)?;
        let sg = &s * g;
        let k = solve("HᵀPH", m.as_ref(), sg.as_ref(), "(2.3.19) needs HᵀPH nonsingular")?;
        Ok(Self { k, s })
    }

    /// The gain K of `u = −K x`.
    pub fn gain(&self) -> MatRef<'_, f64> {
        self.k.as_ref()
    }
    /// The surface S = HᵀP.
    pub fn surface(&self) -> MatRef<'_, f64> {
        self.s.as_ref()
    }
}

impl ControlLaw for MinMaxLaw {
    fn name(&self) -> String {
        "state-feedback min-max law (2.3.19)".into()
    }
    fn nu(&self) -> usize {
        self.k.nrows()
    }
    fn ny(&self) -> Option<usize> {
        None
    }
    fn nr(&self) -> usize {
        0
    }
    fn plant_state_dim(&self) -> Option<usize> {
        Some(self.k.ncols())
    }
    fn compute(&mut self, _t: f64, _y: &[f64], _r: &[f64], x: &[f64], u: &mut [f64]) {
        u.fill(0.0);
        matvec_add(self.k.as_ref(), x, u, -1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn lyapunov_of_the_beaver_phi() {
        // Φ = −8 I ⇒ P₂ = I/16 = 0.0625 I, as printed in (2.2.37).
        let p = lyapunov_continuous(m(&[&[-8.0, 0.0], &[0.0, -8.0]]).as_ref()).unwrap();
        assert!(max_abs_diff(p.as_ref(), m(&[&[0.0625, 0.0], &[0.0, 0.0625]]).as_ref()) < 1e-15);
        // Non-diagonal Φ: residual of P Φ + Φᵀ P + I.
        let phi = m(&[&[-1.0, 2.0], &[-3.0, -4.0]]);
        let p = lyapunov_continuous(phi.as_ref()).unwrap();
        let r = &p * &phi + phi.transpose() * &p + Mat::<f64>::identity(2, 2);
        assert!(odsmc_lti::linalg::max_abs(r.as_ref()) < 1e-13);
        assert!(lyapunov_continuous(m(&[&[1.0, 0.0], &[0.0, -1.0]]).as_ref()).is_err());
    }

    #[test]
    fn reaching_laws_produce_their_surface_dynamics() {
        // One step of the nominal plant must give s(k+1) = Φ s(k) − K_s sign(s(k)) exactly.
        let g = m(&[&[1.0, 0.1], &[-0.2, 0.9]]);
        let h = m(&[&[0.0], &[0.1]]);
        let s = m(&[&[2.0, 1.0]]);
        let x = [0.3, -0.1];
        let sx = 2.0 * 0.3 - 0.1;
        for (law, want) in [
            (ReachingLaw::linear(g.as_ref(), h.as_ref(), s.as_ref(), &[0.5]).unwrap(), 0.5 * sx),
            (ReachingLaw::gao(g.as_ref(), h.as_ref(), s.as_ref(), &[0.5], &[0.01]).unwrap(), 0.5 * sx - 0.01),
        ] {
            let mut law = law;
            let mut u = [0.0];
            law.compute(0.0, &[], &[], &x, &mut u);
            let x1 = [x[0] + 0.1 * x[1], -0.2 * x[0] + 0.9 * x[1] + 0.1 * u[0]];
            let s1 = 2.0 * x1[0] + x1[1];
            assert!((s1 - want).abs() < 1e-14, "{s1} vs {want}");
        }
        assert!(ReachingLaw::linear(g.as_ref(), h.as_ref(), s.as_ref(), &[1.0]).is_err());
        assert!(ReachingLaw::gao(g.as_ref(), h.as_ref(), s.as_ref(), &[0.5], &[0.0]).is_err());
    }

    #[test]
    fn min_max_law_reaches_the_surface_in_one_step() {
        // Prop. 2.3.1 a): with ξ = 0, S x(k+1) = 0 after one step, for any x(k).
        let g = m(&[&[0.0, 1.0], &[0.24, 0.2]]);
        let h = m(&[&[0.0], &[1.0]]);
        let p = m(&[&[1.0, 0.0], &[0.0, 2.0]]);
        let mut law = MinMaxLaw::new(g.as_ref(), h.as_ref(), p.as_ref()).unwrap();
        let x = [0.7, -0.4];
        let mut u = [0.0];
        law.compute(0.0, &[], &[], &x, &mut u);
        let x1 = [x[1], 0.24 * x[0] + 0.2 * x[1] + u[0]];
        let s1 = 2.0 * x1[1];
        assert!(s1.abs() < 1e-15);
    }

    #[test]
    fn switched_law_subtracts_the_sign_term() {
        // Static gain u = −y, S = [1], HᵀPH = [2], η = 0.5 ⇒ u = −y − 0.25 sign(x).
        let k = Controller::static_gain(0.1, m(&[&[-1.0]])).unwrap();
        let mut law = SwitchedLti::new(k, m(&[&[1.0]]), m(&[&[2.0]]).as_ref(), 0.5, StateLayout::Plant, 1).unwrap();
        let mut u = [0.0];
        law.compute(0.0, &[0.4], &[], &[-3.0], &mut u);
        assert!((u[0] - (-0.4 + 0.25)).abs() < 1e-15);
        assert!(
            SwitchedLti::new(
                Controller::static_gain(0.1, m(&[&[-1.0]])).unwrap(),
                m(&[&[1.0]]),
                m(&[&[2.0]]).as_ref(),
                -1.0,
                StateLayout::Plant,
                1
            )
            .unwrap_err()
            .to_string()
            .contains("eta")
        );
    }

    #[test]
    fn state_layout_assembles_in_order() {
        let mut out = [0.0; 3];
        StateLayout::ControllerPlant.assemble(&[1.0, 2.0], &[9.0], &mut out);
        assert_eq!(out, [9.0, 1.0, 2.0]);
        StateLayout::PlantController.assemble(&[1.0, 2.0], &[9.0], &mut out);
        assert_eq!(out, [1.0, 2.0, 9.0]);
    }
}
