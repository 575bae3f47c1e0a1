//! Doubtful-but-legal input: what a problem file may say that the physics accepts but a designer
//! should look at twice. Each warning names the dotted field and the value; the CLI prints them
//! on stderr before the run.

use nalgebra::Vector3;

use super::check::num;
use crate::model::aero::Aerodynamics;
use crate::model::scenario::Scenario;

/// Integrator tolerances looser than this are warned about: the answer may move with them.
pub const LOOSE_TOLERANCE: f64 = 1e-3;

/// The warnings of a validated scenario, in a fixed order.
pub fn warnings(s: &Scenario) -> Vec<String> {
    let mut w = Vec::new();
    // An aft stop holds a rocket whose detent is weaker than its weight along the rail.
    let weight = s.rocket.mass_kg.ignition
        * s.env.gravity_at(&Vector3::zeros()).z
        * s.launch.elevation_rad.sin();
    if s.rail.detent_force_n < weight {
        w.push(format!(
            "rail.detent_force_n: {} N is below the rocket's weight along the rail ({weight:.1} N at launch.elevation_deg = {}): the rocket rests on the aft stop until its thrust exceeds its weight",
            num(s.rail.detent_force_n),
            num((s.launch.elevation_rad.to_degrees() * 1e6).round() / 1e6)
        ));
    }
    // Static stability: the centre of pressure behind the centre of mass at every Mach number,
    // at ignition and at burnout.
    let Aerodynamics::Tabulated(t) = &s.rocket.aero;
    let cp = t.cp_table();
    let cg = s
        .rocket
        .cg_from_nose_m
        .ignition
        .max(s.rocket.cg_from_nose_m.burnout);
    let ahead: Vec<usize> = (0..cp.xs().len()).filter(|&i| cp.ys()[i] < cg).collect();
    if !ahead.is_empty() {
        let machs: Vec<String> = ahead.iter().take(6).map(|&i| num(cp.xs()[i])).collect();
        w.push(format!(
            "rocket.aero.cp_from_nose_m: the centre of pressure is ahead of the centre of mass ({} m from the nose) at {} of {} Mach entries (Mach {}{}; CP {} … {} m): the rocket is statically unstable there",
            num(cg),
            ahead.len(),
            cp.xs().len(),
            machs.join(", "),
            if ahead.len() > 6 { ", …" } else { "" },
            num(ahead.iter().map(|&i| cp.ys()[i]).fold(f64::INFINITY, f64::min)),
            num(ahead.iter().map(|&i| cp.ys()[i]).fold(f64::NEG_INFINITY, f64::max)),
        ));
    }
    // A helical rail of lead L turns the rocket by 2π/L per metre of travel: its roll inertia
    // adds I_x (2π/L)² to the mass the thrust accelerates along the rail (energy balance of
    // the screw joint, Cochran 1980 §2.2).
    if let crate::model::rail::RailTwist::Lead { twist_m_per_rev } = s.rail.twist {
        let k = 2.0 * std::f64::consts::PI / twist_m_per_rev;
        let spin_mass = s.rocket.inertia_axial_kgm2.ignition * k * k;
        let m = s.rocket.mass_kg.ignition;
        if spin_mass > m {
            w.push(format!(
                "rail.twist_m_per_rev: {} m/rev is so tight that spinning the rocket up absorbs {} × as much of the thrust as moving it along the rail (roll inertia × (2π/lead)² = {} kg against its mass {} kg): it leaves slowly, if at all",
                num(twist_m_per_rev),
                num((spin_mass / m * 1e3).round() / 1e3),
                num((spin_mass * 1e3).round() / 1e3),
                num(m)
            ));
        }
    }
    let (tol, contact) = (&s.integrator.tolerances, &s.integrator.contact);
    for (key, v) in [
        ("integrator.rtol", tol.rtol),
        ("integrator.atol", tol.atol),
        ("integrator.contact_rtol", contact.rtol),
        ("integrator.contact_atol", contact.atol),
    ] {
        if v > LOOSE_TOLERANCE {
            w.push(format!(
                "{key}: {} is looser than {LOOSE_TOLERANCE:e}; the deviations may move with the tolerance (compare with a tighter run)",
                num(v)
            ));
        }
    }
    w
}

/// Keys the file itself gives that the chosen model ignores (inherited ones from a `base` are
/// the base's business): the other atmosphere model's keys.
pub fn ignored_keys(s: &Scenario, own: &[String]) -> Vec<String> {
    use crate::model::atmosphere::Atmosphere;
    let ignored: &[&str] = match s.env.atmosphere {
        Atmosphere::Constant { .. } => &["environment.site_altitude_m"],
        Atmosphere::Standard1976 { .. } => {
            &["environment.density_kgm3", "environment.temperature_k"]
        }
    };
    let mut w: Vec<String> = ignored
        .iter()
        .filter(|k| own.iter().any(|o| o == *k))
        .map(|k| {
            format!(
                "{k}: ignored by environment.atmosphere = \"{}\" (it applies to the other model)",
                match s.env.atmosphere {
                    Atmosphere::Constant { .. } => "constant",
                    Atmosphere::Standard1976 { .. } => "us1976",
                }
            )
        })
        .collect();
    if s.env.earth_rotation_radps.is_none() && own.iter().any(|o| o == "environment.latitude_deg") {
        w.push("environment.latitude_deg: ignored without environment.earth_rotation = true (the earth does not turn)".into());
    }
    w
}
