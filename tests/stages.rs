//! Stages: several motors with their own ignition times, masses and drops (Radulescu 2016 §6).
//! Closed form first — the rocket equation across a staged burn with a drop — then the input
//! checks of a staged rocket.

use launchopt::problem::ProblemDoc;
use launchopt::sim::Simulator;

/// Two stages in sequence, in vacuum and without gravity: a booster of 30 kg propellant and
/// 20 kg structure burning 10 kN for 2 s (0.5 s of tail to zero at 2.1 s), dropped at 2.5 s;
/// then a sustainer of 40 kg igniting at 3 s, 5 kN for 4 s, to a 60 kg payload. The rigid
/// tower is 0.5 m long and the flight ends at 10 s.
fn two_stage(extra: &str) -> String {
    format!(
        r#"
name = "two stages"
[rocket]
mass_ignition_kg = 150.0
mass_burnout_kg = 60.0
inertia_transverse_ignition_kgm2 = 100.0
inertia_transverse_burnout_kgm2 = 40.0
inertia_axial_ignition_kgm2 = 1.0
inertia_axial_burnout_kgm2 = 0.5
cg_ignition_from_nose_m = 1.5
cg_burnout_from_nose_m = 1.2
thrust_point_from_nose_m = 3.5
length_m = 4.0
[rocket.aero]
reference_area_m2 = 0.02
reference_length_m = 0.16
normal_force_slope_per_rad = 10.0
pitch_damping_cmq = -100.0
cp_from_nose_m = 2.5
axial_force_coeff = 0.3
[[rocket.stages]]
name = "booster"
propellant_kg = 30.0
inert_kg = 20.0
drop_s = 2.5
[rocket.stages.thrust]
time_s = [0.0, 2.0, 2.1]
force_n = [10000.0, 10000.0, 0.0]
[[rocket.stages]]
name = "sustainer"
ignition_s = 3.0
propellant_kg = 40.0
[rocket.stages.thrust]
time_s = [0.0, 4.0, 4.05]
force_n = [5000.0, 5000.0, 0.0]
{extra}
[launcher]
kind = "pivot"
mass_kg = 1000.0
free_axes = []
inertia_kgm2 = 1000.0
frequency_hz = 10.0
damping_ratio = 0.1
pivot_to_cg_m = 1.5
[rail]
guidance_length_m = 0.5
detent_force_n = 0.0
[environment]
atmosphere = "constant"
density_kgm3 = 1e-12
temperature_k = 288.15
gravity = "flat"
g_mps2 = 0.0
[launch]
elevation_deg = 0.0
[end]
condition = "time"
time_s = 10.0
[integrator]
method = "dopri5"
rtol = 1e-11
atol = 1e-11
"#
    )
}

fn doc(text: &str) -> ProblemDoc {
    ProblemDoc::parse(text, std::path::Path::new("."), "two_stage.toml").unwrap()
}

/// Δv = Σ v_e ln(m_start/m_end) per burn (Tsiolkovsky), with v_e = I/m_p for each stage
/// (mass flow ∝ thrust) and the booster's 20 kg dropped between the burns: the drop, which
/// leaves at the vehicle's velocity, changes no velocity. The speed at 10 s agrees to 1e-7
/// relative (the integrator's tolerance 1e-11 over a 10 s flight).
#[test]
fn the_rocket_equation_holds_across_stages_and_a_drop_takes_no_momentum() {
    let p = doc(&two_stage("")).validate().unwrap();
    let rocket = p.scenario.rocket.clone();
    let s = Simulator::new(p.scenario).unwrap().nominal();
    let summary = s.run(false).unwrap().summary;
    let i1 = 10_000.0 * 2.0 + 0.5 * 10_000.0 * 0.1;
    let i2 = 5_000.0 * 4.0 + 0.5 * 5_000.0 * 0.05;
    let (ve1, ve2) = (i1 / 30.0, i2 / 40.0);
    let dv = ve1 * (150.0f64 / 120.0).ln() + ve2 * (100.0f64 / 60.0).ln();
    let got = summary.end.speed_mps;
    assert!(
        ((got - dv) / dv).abs() < 1e-7,
        "speed {got} m/s against the rocket equation's {dv} m/s"
    );
    // The mass steps by the booster's structure at its drop, and ends at the burnout mass.
    let before = rocket.mass_state(2.5 - 1e-9).mass;
    let after = rocket.mass_state(2.5).mass;
    assert!((before - 120.0).abs() < 1e-9 && (after - 100.0).abs() < 1e-9);
    // Just before the sustainer's end (4.04 s of its 4.05 s table): 40 kg × 20 120/20 125 burnt.
    let late = rocket.mass_state(3.0 + 4.04).mass;
    assert!(
        (late - (100.0 - 40.0 * 20_120.0 / 20_125.0)).abs() < 1e-9,
        "{late}"
    );
    assert_eq!(rocket.mass_state(20.0).mass, 60.0);
    // The summed thrust: both curves on one time base, with the drop as a restart time.
    assert!(rocket.thrust.breakpoints().contains(&2.5));
    assert_eq!(rocket.table_thrust(3.5), 5_000.0);
}

/// Bad stage input is an input error naming the field.
#[test]
fn bad_stage_input_names_the_field() {
    let base = two_stage("");
    let cases: Vec<(String, &str)> = vec![
        // Dropped while it still burns.
        (base.replace("drop_s = 2.5", "drop_s = 1.0"), "rocket.stages[0].drop_s"),
        // The upper stage leaves before the one below it.
        (
            base.replace("ignition_s = 3.0", "ignition_s = 3.0\ndrop_s = 8.0")
                .replace("drop_s = 2.5", "drop_s = 9.0"),
            "rocket.stages[1].drop_s",
        ),
        // Below it is a stage that never drops.
        (
            base.replace("drop_s = 2.5\n", "")
                .replace("ignition_s = 3.0", "ignition_s = 3.0\ndrop_s = 8.0"),
            "rocket.stages[1].drop_s",
        ),
        // More propellant than the mass balance allows.
        (
            base.replace("propellant_kg = 40.0", "propellant_kg = 400.0"),
            "rocket.mass_burnout_kg",
        ),
        (
            base.replace("propellant_kg = 30.0", "propellant_kg = -3.0"),
            "rocket.stages[0].propellant_kg",
        ),
        (
            base.replace("inert_kg = 20.0", "inert_kg = -1.0"),
            "rocket.stages[0].inert_kg",
        ),
        (
            base.replace("ignition_s = 3.0", "ignition_s = -3.0"),
            "rocket.stages[1].ignition_s",
        ),
        (
            two_stage("[rocket.thrust]\ntime_s = [0.0, 1.0]\nforce_n = [1.0, 1.0]"),
            "rocket.thrust",
        ),
        (
            base.replace(
                "force_n = [5000.0, 5000.0, 0.0]",
                "force_n = [5000.0, 5000.0, 0.0]\naltitude_m = [0.0, 1.0]",
            ),
            "rocket.stages[1].thrust.altitude_factor",
        ),
        (
            base.replace(
                "force_n = [5000.0, 5000.0, 0.0]",
                "force_n = [5000.0, 5000.0, 0.0]\naltitude_m = [0.0, 1.0]\naltitude_factor = [1.0, -1.0]",
            ),
            "rocket.stages[1].thrust.altitude_factor[1]",
        ),
    ];
    for (text, field) in cases {
        let err = doc(&text).validate().expect_err(field).to_string();
        assert!(err.contains(field), "expected {field} in: {err}");
    }
}

/// A stage's keys can be set by index, as a design variable or `--set` would.
#[test]
fn stage_keys_are_set_by_index() {
    let mut d = doc(&two_stage(""));
    d.set("rocket.stages[1].thrust.scale", 2.0).unwrap();
    let p = d.validate().unwrap();
    assert_eq!(p.scenario.rocket.table_thrust(3.5), 10_000.0);
    assert!(d.set("rocket.stages[7].thrust.scale", 2.0).is_err());
}
