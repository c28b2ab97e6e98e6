//! `odsmc trim`: straight (level or climbing) flight trim of the nonlinear F-16 longitudinal
//! model of Stevens & Lewis — the public stand-in for the thesis's HIRM (Ch. 7).
//!
//! Input in the textbook's units (ft/s, ft, degrees); the result is printed as a table, or as
//! one JSON object on stdout with `--json`. Exit codes: 0 trimmed, 1 no trim exists inside
//! the data and control ranges, 2 invalid or out-of-envelope request.

use std::process::ExitCode;

use odsmc_sim::ContinuousModel;
use odsmc_sim::models::f16::{F16Error, F16Longitudinal, TrimCondition, TrimResult, trim};
use serde_json::json;

use crate::exit::NoController;

/// Arguments of `odsmc trim`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// True airspeed V_t in ft/s (the model is subsonic: M ≤ 1).
    #[arg(long, value_name = "FT_PER_S", allow_negative_numbers = true)]
    pub vt: f64,
    /// Altitude in ft (0 to 50 000 ft, the range of the engine tables).
    #[arg(long, value_name = "FT", allow_negative_numbers = true)]
    pub alt: f64,
    /// c.g. position as a fraction of the mean aerodynamic chord.
    #[arg(long, value_name = "F", default_value_t = 0.35, allow_negative_numbers = true)]
    pub xcg: f64,
    /// Flight-path angle γ in degrees (0: straight and level, positive: climbing).
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Trims the F-16 at the requested condition and prints the result.
///
/// # Errors
/// [`NoController`] (exit code 1) if no trim exists; any other error (exit code 2) for invalid
/// or out-of-envelope requests.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let condition =
        TrimCondition::from_imperial(args.vt, args.alt).with_xcg(args.xcg).with_gamma(args.gamma.to_radians());
    let result = match trim(&condition) {
        Ok(r) => r,
        Err(e @ F16Error::NoTrim { .. }) => return Err(anyhow::Error::new(NoController(e.to_string()))),
        Err(e) => return Err(anyhow::Error::new(e)),
    };
    let model = F16Longitudinal::new(args.xcg)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&model, &result))?);
    } else {
        print!("{}", table(&model, &result));
    }
    Ok(ExitCode::SUCCESS)
}

fn to_json(model: &F16Longitudinal, r: &TrimResult) -> serde_json::Value {
    let c = &r.condition;
    let aux = model.auxiliary(&r.state);
    json!({
        "model": "Stevens & Lewis F-16, longitudinal (public stand-in for the thesis's HIRM)",
        "alpha_rad": r.alpha_rad,
        "theta_rad": r.theta_rad,
        "elevator_deg": r.elevator_deg,
        "throttle": r.throttle,
        "residual": r.residual,
        "alpha_deg": r.alpha_rad.to_degrees(),
        "theta_deg": r.theta_rad.to_degrees(),
        "power_percent": r.power_percent,
        "thrust_n": aux.thrust_n,
        "mach": aux.mach,
        "vt_ft_s": c.vt_ft_s(),
        "alt_ft": c.alt_ft(),
        "vt_m_s": c.vt_m_s,
        "alt_m": c.alt_m,
        "xcg": c.xcg,
        "gamma_deg": c.gamma_rad.to_degrees(),
        "state_names": model.state_names(),
        "state": r.state,
        "input_names": model.input_names(),
        "input": r.input,
        "other_alpha_rad": r.other_alpha_rad,
    })
}

fn table(model: &F16Longitudinal, r: &TrimResult) -> String {
    let c = &r.condition;
    let aux = model.auxiliary(&r.state);
    let mut s = String::new();
    s += "F-16 longitudinal trim (Stevens & Lewis; public stand-in for the thesis's HIRM)\n";
    s += &format!(
        "  condition  V_t = {:.2} ft/s ({:.3} m/s, M {:.4}), h = {:.0} ft ({:.1} m), x_cg = {}, gamma = {}°\n",
        c.vt_ft_s(),
        c.vt_m_s,
        aux.mach,
        c.alt_ft(),
        c.alt_m,
        c.xcg,
        c.gamma_rad.to_degrees()
    );
    s += &format!("  alpha      {:.6} rad  ({:.4}°)\n", r.alpha_rad, r.alpha_rad.to_degrees());
    s += &format!("  theta      {:.6} rad  ({:.4}°)\n", r.theta_rad, r.theta_rad.to_degrees());
    s += &format!("  elevator   {:.4}°\n", r.elevator_deg);
    s += &format!("  throttle   {:.4}  (power {:.3} %, thrust {:.0} N)\n", r.throttle, r.power_percent, aux.thrust_n);
    s += &format!("  residual   {:.2e}  (‖ẋ‖ without ḣ, SI units)\n", r.residual);
    if !r.other_alpha_rad.is_empty() {
        let others: Vec<String> = r.other_alpha_rad.iter().map(|a| format!("{:.4}°", a.to_degrees())).collect();
        s += &format!("  other trims at alpha = {}\n", others.join(", "));
    }
    s
}
