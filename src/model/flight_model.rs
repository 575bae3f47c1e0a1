//! The free-flight model a problem chooses (`model = "6dof" | "3dof"`).

/// Which equations carry the rocket after end of guidance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FlightModel {
    /// Six degrees of freedom (Duncan; Cochran 1980 App. A/D): `sim::free_flight`.
    #[default]
    SixDof,
    /// The planar three degrees of freedom of Radulescu 2016 §3 — position in the vertical
    /// plane of fire and the pitch angle θ with its rate: m v̇ = T + A + m g in the plane,
    /// J_yy θ̈ = M_y — with the same thrust, aerodynamics, atmosphere, earth, stages and
    /// parachute as the 6-DOF model. It needs inputs that stay in the plane (checked at load).
    Planar,
}
