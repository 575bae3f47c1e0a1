//! Imperfections of one rocket (Cochran 1980 App. C, Figs. C.3 and C.4; Christensen &
//! Richardson 1977 Fig. 12), and the per-round draw of a salvo in the report's terms.

use serde::Serialize;

/// Imperfections of one rocket (Cochran 1980 App. C, Figs. C.3 and C.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Imperfection {
    /// Angular thrust misalignment α_y, α_z (rad): body thrust direction ∝ (1, α_z, −α_y)
    /// (Cochran 1980 eq. A-6).
    pub alpha_y: f64,
    pub alpha_z: f64,
    /// Linear offset of the thrust line from the axis at the thrust point, body y and z (m).
    pub offset_y: f64,
    pub offset_z: f64,
    /// Dynamic-imbalance angles μ₂, μ₃ (rad) tilting the principal axes from the geometric
    /// axes (Cochran 1980 Fig. C.4): principal x-axis ∝ (cos μ₃ cos μ₂, sin μ₃ cos μ₂, −sin μ₂).
    pub mu2: f64,
    pub mu3: f64,
    /// Lateral offset of the centre of mass from the geometric axis, body y and z (m): the
    /// mass offset r₁ of Christensen & Richardson 1977 (Fig. 12). On the launcher it spins with
    /// the rocket and loads the launcher with the centrifugal force m r₁ γ̇² (their App. A); in
    /// flight it is a thrust-line arm about the centre of mass.
    pub cg_offset_y: f64,
    pub cg_offset_z: f64,
}

impl Imperfection {
    /// Centre of mass relative to the geometric axis, body y and z, m.
    #[inline]
    pub fn cg_lateral(&self) -> (f64, f64) {
        (self.cg_offset_y, self.cg_offset_z)
    }

    pub fn is_zero(&self) -> bool {
        *self == Self::default()
    }
}

impl Imperfection {
    /// The sum of two imperfections (a base imperfection and a round's own draw). Small
    /// imperfections superpose: each component adds.
    pub fn plus(&self, o: &Imperfection) -> Imperfection {
        if self.is_zero() {
            return *o;
        }
        Imperfection {
            alpha_y: self.alpha_y + o.alpha_y,
            alpha_z: self.alpha_z + o.alpha_z,
            offset_y: self.offset_y + o.offset_y,
            offset_z: self.offset_z + o.offset_z,
            mu2: self.mu2 + o.mu2,
            mu3: self.mu3 + o.mu3,
            cg_offset_y: self.cg_offset_y + o.cg_offset_y,
            cg_offset_z: self.cg_offset_z + o.cg_offset_z,
        }
    }
}

/// The imperfection of one round in Christensen & Richardson's terms (1977, Fig. 12): mass
/// offset r₁ (signed) and thrust offset r₂ in one plane at roll angle γ₀ from the body y axis.
/// The thrust arm about the centre of mass is r₁ + r₂, i.e. an angular misalignment
/// (r₁ + r₂)/d (§VI).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RoundDraw {
    pub mass_offset_m: f64,
    pub thrust_offset_m: f64,
    pub plane_rad: f64,
}

impl RoundDraw {
    /// As the rocket model's imperfection: thrust line at +r₂ e, centre of mass at −r₁ e with
    /// e = (cos γ₀, sin γ₀) in the body y–z plane.
    pub fn to_imperfection(&self) -> Imperfection {
        let (s, c) = self.plane_rad.sin_cos();
        Imperfection {
            offset_y: self.thrust_offset_m * c,
            offset_z: self.thrust_offset_m * s,
            cg_offset_y: -self.mass_offset_m * c,
            cg_offset_z: -self.mass_offset_m * s,
            ..Imperfection::default()
        }
    }
}
