//! The planar 3-DOF mode (`model = "3dof"`, Radulescu 2016 §3) against the 6-DOF model: the
//! same rocket with zero out-of-plane inputs flies the same trajectory; inputs that would leave
//! the plane are refused by name.

use launchopt::model::flight_model::FlightModel;
use launchopt::problem::ProblemDoc;
use launchopt::sim::free_flight::{pack, FreeFlight};
use launchopt::sim::{Simulator, Summary};
use nalgebra::{Matrix3, Vector3};

const P88: &str = "problems/aerobee150a_88deg.toml";

fn doc(model: &str, edits: &[(&str, f64)]) -> ProblemDoc {
    let mut d = ProblemDoc::load(std::path::Path::new(P88)).unwrap();
    d.set_value("model", toml::Value::String(model.into()))
        .unwrap();
    for (k, v) in edits {
        d.set(k, *v).unwrap();
    }
    d
}

fn fly(model: &str, edits: &[(&str, f64)]) -> Summary {
    let p = doc(model, edits).validate().unwrap();
    Simulator::new(p.scenario)
        .unwrap()
        .run(false)
        .unwrap()
        .summary
}

/// A pitch-plane thrust misalignment and a head wind along the azimuth: everything stays in the
/// vertical plane of fire, where the 6-DOF equations reduce to the planar ones term by term.
/// At zero azimuth the out-of-plane terms are exact zeros and the flights agree to 1e-12
/// relative (the integrators take the same steps). At a 30° azimuth the plane's wind and
/// attitude carry round-off (1e-16) out of the plane, which only the 6-DOF model integrates:
/// apogee and range then agree to 3e-9 and the impact after the 470 s parachute descent to
/// 1.5e-8; the tolerance is 1e-7, ten times the integrator's rtol.
#[test]
fn a_planar_flight_is_the_6dof_flight_with_zero_out_of_plane_inputs() {
    for (azimuth_deg, tol) in [(0.0f64, 1e-12), (30.0, 1e-7)] {
        let mut d6 = doc("6dof", &[]);
        let mut d3 = doc("3dof", &[]);
        let az = azimuth_deg.to_radians();
        for d in [&mut d6, &mut d3] {
            d.set_value(
                "environment.wind_mps",
                toml::Value::Array(vec![
                    (-5.0 * az.cos()).into(),
                    (-5.0 * az.sin()).into(),
                    0.0.into(),
                ]),
            )
            .unwrap();
            d.set("imperfections.thrust_misalignment_y_rad", 0.002)
                .unwrap();
            d.set("launch.azimuth_deg", azimuth_deg).unwrap();
        }
        let run = |d: &ProblemDoc| {
            let p = d.validate().unwrap();
            Simulator::new(p.scenario)
                .unwrap()
                .run(false)
                .unwrap()
                .summary
        };
        let (s6, s3) = (run(&d6), run(&d3));
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= tol * a.abs().max(1.0),
                "{what} at {azimuth_deg}°: 6-DOF {a}, 3-DOF {b}"
            );
        };
        let (a6, a3) = (s6.flight.apogee.unwrap(), s3.flight.apogee.unwrap());
        close(a6.altitude_m, a3.altitude_m, "apogee");
        close(a6.t_s, a3.t_s, "apogee time");
        close(
            s6.ground_range_m.unwrap(),
            s3.ground_range_m.unwrap(),
            "range",
        );
        close(s6.end.t_s, s3.end.t_s, "impact time");
        // The misalignment and the wind do move the flight: the check is not of a trivial case.
        let plain = fly("6dof", &[("launch.azimuth_deg", azimuth_deg)]);
        assert!((plain.ground_range_m.unwrap() - s6.ground_range_m.unwrap()).abs() > 1_000.0);
    }
}

/// The planar equations keep the out-of-plane rates and acceleration at zero, whatever the
/// state holds: a yaw rate in the state is not integrated, and the translation stays in the
/// plane (here the x–z plane of a zero-azimuth attitude).
#[test]
fn the_planar_equations_have_no_out_of_plane_terms() {
    let p = doc("3dof", &[]).validate().unwrap();
    let (rocket, env) = (&p.scenario.rocket, &p.scenario.env);
    let pitch = 80f64.to_radians();
    let rot = Matrix3::new(
        pitch.cos(),
        0.0,
        pitch.sin(),
        0.0,
        1.0,
        0.0,
        -pitch.sin(),
        0.0,
        pitch.cos(),
    );
    let y = pack(
        &Vector3::new(100.0, 0.0, -2000.0),
        &Vector3::new(50.0, 10.0, -300.0),
        &rot,
        &Vector3::new(0.3, 0.02, 0.05),
    );
    let planar = FreeFlight::new(rocket, env).with_model(FlightModel::Planar);
    let six = FreeFlight::new(rocket, env);
    let (d3, d6) = (planar.derivative(10.0, &y), six.derivative(10.0, &y));
    assert_eq!(
        d3[4], 0.0,
        "no sideways acceleration (the side force projected out)"
    );
    assert_eq!(
        (d3[10], d3[11], d3[13]),
        (0.0, 0.0, 0.0),
        "roll, p and r held"
    );
    assert!(
        d6[13] != 0.0 && d6[4] != 0.0,
        "the 6-DOF model does move out of the plane here"
    );
}

/// Out-of-plane inputs are refused, every one named.
#[test]
fn out_of_plane_inputs_are_refused_by_name() {
    let mut d = doc(
        "3dof",
        &[
            ("imperfections.thrust_misalignment_z_rad", 0.01),
            ("imperfections.mass_offset_y_m", 0.001),
            ("rail.spin_at_eog_hz", 2.0),
            ("rail.roll_at_eog_rad", 1.0),
        ],
    );
    d.set_value("environment.earth_rotation", toml::Value::Boolean(true))
        .unwrap();
    d.set("environment.latitude_deg", 32.0).unwrap();
    let err = d.validate().unwrap_err().to_string();
    for key in [
        "imperfections.thrust_misalignment_z_rad",
        "imperfections.mass_offset_y_m",
        "rail.spin_at_eog_hz",
        "rail.roll_at_eog_rad",
        "environment.earth_rotation",
    ] {
        assert!(err.contains(key), "{key} not in: {err}");
    }
    let mut d = doc("3dof", &[]);
    d.set_value("model", toml::Value::String("2dof".into()))
        .unwrap();
    let err = d.validate().unwrap_err().to_string();
    assert!(err.contains("model") && err.contains("3dof"), "{err}");
}
