//! Atmosphere models: a constant-property atmosphere (Cochran 1980 App. C: "a constant density
//! and temperature atmosphere which may be in steady motion") and the U.S. Standard Atmosphere
//! 1976 (hydrostatic layers with linear temperature in geopotential altitude, 0–86 km) with its
//! upper atmosphere to 500 km (beyond, the scale height of 400–500 km): the standard's kinetic temperature (isothermal to 91 km, the
//! elliptical segment to 110 km, 12 K/km to 120 km, then T∞ − (T∞ − T₁₂₀) e^(−λξ)) and its
//! tabulated total density, interpolated log-linearly in geometric altitude (the standard
//! integrates the diffusion of each species above 86 km; its tables are the reference here).

/// Air properties at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Air {
    pub density_kgm3: f64,
    pub temperature_k: f64,
    pub speed_of_sound_mps: f64,
}

impl Air {
    /// Static pressure p = ρ R T (US-1976 eq. 42, dry air; above 86 km, where the molecular
    /// weight falls, it understates the standard's pressure, which is then below 0.4 Pa).
    #[inline]
    pub fn pressure_pa(&self) -> f64 {
        self.density_kgm3 * R_AIR * self.temperature_k
    }
}

/// Ratio of specific heats and specific gas constant of dry air (US-1976).
const GAMMA: f64 = 1.4;
const R_AIR: f64 = 287.052_87;
const G0: f64 = 9.806_65;
/// Effective earth radius of US-1976 for geopotential altitude, m.
const R_EARTH_US76: f64 = 6_356_766.0;

#[derive(Clone, Debug, PartialEq)]
pub enum Atmosphere {
    Constant {
        density_kgm3: f64,
        temperature_k: f64,
    },
    /// US-1976 with sea-level conditions offset by the launch-site altitude.
    Standard1976 { site_altitude_m: f64 },
}

/// US-1976 layer bases: geopotential altitude (m), lapse rate (K/m).
const LAYERS: [(f64, f64); 7] = [
    (0.0, -0.0065),
    (11_000.0, 0.0),
    (20_000.0, 0.001),
    (32_000.0, 0.0028),
    (47_000.0, 0.0),
    (51_000.0, -0.0028),
    (71_000.0, -0.002),
];

fn speed_of_sound(t: f64) -> f64 {
    (GAMMA * R_AIR * t).sqrt()
}

impl Atmosphere {
    /// The launch site's altitude above sea level, m (0 for the constant atmosphere).
    pub fn site_altitude_m(&self) -> f64 {
        match self {
            Atmosphere::Constant { .. } => 0.0,
            Atmosphere::Standard1976 { site_altitude_m } => *site_altitude_m,
        }
    }

    /// Properties at geometric altitude `h_m` above the launch site.
    #[inline]
    pub fn at(&self, h_m: f64) -> Air {
        match *self {
            Atmosphere::Constant {
                density_kgm3,
                temperature_k,
            } => Air {
                density_kgm3,
                temperature_k,
                speed_of_sound_mps: speed_of_sound(temperature_k),
            },
            Atmosphere::Standard1976 { site_altitude_m } => us1976(h_m + site_altitude_m),
        }
    }
}

/// Geometric altitude where the lower atmosphere ends, m (US-1976: 86 km = 84 852 m
/// geopotential).
const Z_86_M: f64 = 86_000.0;

/// US-1976 total density above 86 km, geometric altitude (km) and kg/m³ (NOAA-S/T 76-1562,
/// Table I, to four figures). Log-linear interpolation between entries; beyond 1000 km, the
/// scale height of the last interval.
const UPPER_DENSITY: [(f64, f64); 16] = [
    (86.0, 6.958e-6),
    (90.0, 3.416e-6),
    (95.0, 1.393e-6),
    (100.0, 5.604e-7),
    (110.0, 9.708e-8),
    (120.0, 2.222e-8),
    (130.0, 8.152e-9),
    (140.0, 3.831e-9),
    (150.0, 2.076e-9),
    (160.0, 1.233e-9),
    (180.0, 5.194e-10),
    (200.0, 2.541e-10),
    (250.0, 6.073e-11),
    (300.0, 1.916e-11),
    (400.0, 2.803e-12),
    (500.0, 5.215e-13),
];

/// US-1976 kinetic temperature above 86 km, geometric altitude `z_km` (NOAA-S/T 76-1562,
/// eqs. 25–31: isothermal 86–91 km; the elliptical segment 91–110 km with T_c = 263.1905 K,
/// A = −76.3232 K, a = −19.9429 km; +12 K/km 110–120 km from 240 K; above 120 km
/// T = T∞ − (T∞ − T₁₂₀) exp(−λ ξ), T∞ = 1000 K, T₁₂₀ = 360 K, λ = 0.01875 /km,
/// ξ = (z − 120)(r₀ + 120)/(r₀ + z), r₀ = 6356.766 km).
fn upper_temperature(z_km: f64) -> f64 {
    const T7: f64 = 186.8673;
    if z_km <= 91.0 {
        T7
    } else if z_km <= 110.0 {
        let (tc, a_k, a_km) = (263.1905, -76.3232, -19.9429);
        tc + a_k * (1.0 - ((z_km - 91.0) / a_km).powi(2)).max(0.0).sqrt()
    } else if z_km <= 120.0 {
        240.0 + 12.0 * (z_km - 110.0)
    } else {
        let r0 = R_EARTH_US76 / 1000.0;
        let xi = (z_km - 120.0) * (r0 + 120.0) / (r0 + z_km);
        1000.0 - (1000.0 - 360.0) * (-0.01875 * xi).exp()
    }
}

/// US-1976 total density above 86 km (log-linear in [`UPPER_DENSITY`]).
fn upper_density(z_km: f64) -> f64 {
    let t = &UPPER_DENSITY;
    let i = t
        .windows(2)
        .position(|w| z_km <= w[1].0)
        .unwrap_or(t.len() - 2);
    let ((z0, r0), (z1, r1)) = (t[i], t[i + 1]);
    let f = (z_km - z0) / (z1 - z0);
    (r0.ln() + f * (r1.ln() - r0.ln())).exp()
}

/// US Standard Atmosphere 1976 (NOAA-S/T 76-1562): eqs. 18, 23, 33a/b, 42 below 86 km (from
/// the layers' tables, [`layer_tables`]); above, the upper atmosphere of [`upper_temperature`]
/// and [`upper_density`].
#[inline]
fn us1976(z_m: f64) -> Air {
    if z_m > Z_86_M {
        let z_km = z_m / 1000.0;
        let t = upper_temperature(z_km);
        return Air {
            density_kgm3: upper_density(z_km),
            temperature_k: t,
            // The speed of sound of the lower atmosphere's air at this temperature (above
            // 86 km the molecular weight falls; the standard defines no sound speed there).
            speed_of_sound_mps: speed_of_sound(t),
        };
    }
    let z = z_m.max(-5_000.0);
    let tables = layer_tables();
    let mut i = 0;
    while i + 1 < tables.len() && z > tables[i + 1].z0 {
        i += 1;
    }
    tables[i].at(z)
}

/// The exact lower-atmosphere properties at geometric altitude `z` in layer `i` (US-1976 eq. 18
/// for the geopotential altitude h = r₀ z / (r₀ + z), eq. 23 for the temperature, eqs. 33a/b for
/// the pressure, eq. 42 for the density) and their derivatives along z: dh/dz = (r₀/(r₀ + z))²,
/// dT/dz = L dh/dz, dρ/dz = −ρ (g₀/R + L) / T · dh/dz (the hydrostatic equation, eq. 31, with
/// ρ = p/(RT)), da/dz = γ R (dT/dz) / (2a).
fn layer_exact(i: usize, z: f64) -> [(f64, f64); 3] {
    let (hb, lapse) = LAYERS[i];
    let (t_b, p_b) = layer_bases()[i];
    let h = R_EARTH_US76 * z / (R_EARTH_US76 + z);
    let dh_dz = (R_EARTH_US76 / (R_EARTH_US76 + z)).powi(2);
    let (t, p) = layer(t_b, p_b, lapse, h - hb);
    let rho = p / (R_AIR * t);
    let a = speed_of_sound(t);
    let dt = lapse * dh_dz;
    [
        (rho, -rho * (G0 / R_AIR + lapse) / t * dh_dz),
        (t, dt),
        (a, GAMMA * R_AIR * dt / (2.0 * a)),
    ]
}

/// Node spacing of the layer tables, geometric m (at most; each layer divides its height
/// into equal cells).
const TABLE_STEP_M: f64 = 25.0;
/// The lowest geometric altitude tabulated (the model holds −5 km below it).
const TABLE_BOTTOM_M: f64 = -5_000.0;

/// One layer's density, temperature and speed of sound against geometric altitude at equal
/// steps, each with its derivative at every node, from the exact layer formulas
/// ([`layer_exact`]), interpolated by cubic Hermite. Within a layer each is smooth (the kinks
/// of the temperature profile are at the layer bases, which are nodes), the density with a
/// scale height H ≥ 5.9 km: the interpolation error is below (Δ/H)⁴/384 ≈ 1e-12 relative
/// (`tests::layer_tables_match_the_layer_formulas` measures it). It replaces, on every
/// right-hand side, a `powf` and then the divisions and the square root of the formulas
/// (the atmosphere was the largest single cost of a flight's right-hand side:
/// reports/performance.md).
struct LayerTable {
    /// The layer's base (the table's first node), geometric m.
    z0: f64,
    /// 1 / node spacing, 1/m.
    inv_step: f64,
    /// Per node: (ρ, T, a) and their derivatives times the node spacing (the Hermite basis'
    /// tangents).
    values: Vec<[f64; 3]>,
    tangents: Vec<[f64; 3]>,
}

impl LayerTable {
    #[inline]
    fn at(&self, z: f64) -> Air {
        let x = ((z - self.z0) * self.inv_step).max(0.0);
        let k = (x as usize).min(self.values.len() - 2);
        let u = x - k as f64;
        let u2 = u * u;
        let u3 = u2 * u;
        let (h00, h10) = (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u);
        let (h01, h11) = (-2.0 * u3 + 3.0 * u2, u3 - u2);
        let (v0, v1) = (&self.values[k], &self.values[k + 1]);
        let (m0, m1) = (&self.tangents[k], &self.tangents[k + 1]);
        let f = |j: usize| h00 * v0[j] + h10 * m0[j] + h01 * v1[j] + h11 * m1[j];
        Air {
            density_kgm3: f(0),
            temperature_k: f(1),
            speed_of_sound_mps: f(2),
        }
    }
}

/// The geometric altitude of geopotential altitude `h` (US-1976 eq. 18 inverted).
fn geometric(h: f64) -> f64 {
    R_EARTH_US76 * h / (R_EARTH_US76 - h)
}

/// The table of every layer (built once).
fn layer_tables() -> &'static [LayerTable; 7] {
    static TABLES: std::sync::OnceLock<[LayerTable; 7]> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        std::array::from_fn(|i| {
            let lo = if i == 0 {
                TABLE_BOTTOM_M
            } else {
                geometric(LAYERS[i].0)
            };
            let hi = if i + 1 < LAYERS.len() {
                geometric(LAYERS[i + 1].0)
            } else {
                Z_86_M
            };
            let cells = ((hi - lo) / TABLE_STEP_M).ceil().max(1.0) as usize;
            let step = (hi - lo) / cells as f64;
            let (values, tangents) = (0..=cells)
                .map(|k| {
                    let e = layer_exact(i, lo + step * k as f64);
                    (e.map(|(v, _)| v), e.map(|(_, d)| d * step))
                })
                .unzip();
            LayerTable {
                z0: lo,
                inv_step: 1.0 / step,
                values,
                tangents,
            }
        })
    })
}

/// Base temperature and pressure of every layer, from the sea-level values up through the
/// layers below (computed once: the same operations, in the same order, as walking up on every
/// call).
fn layer_bases() -> &'static [(f64, f64); 7] {
    static BASES: std::sync::OnceLock<[(f64, f64); 7]> = std::sync::OnceLock::new();
    BASES.get_or_init(|| {
        let mut b = [(288.15, 101_325.0); 7];
        for i in 1..LAYERS.len() {
            let (hb, lapse) = LAYERS[i - 1];
            let dh = LAYERS[i].0 - hb;
            b[i] = layer(b[i - 1].0, b[i - 1].1, lapse, dh);
        }
        b
    })
}

/// Temperature and pressure `dh` above a layer base (hydrostatic equation, US-1976 eqs. 33a/b).
fn layer(t_b: f64, p_b: f64, lapse: f64, dh: f64) -> (f64, f64) {
    if lapse == 0.0 {
        (t_b, p_b * (-G0 * dh / (R_AIR * t_b)).exp())
    } else {
        let t = t_b + lapse * dh;
        (t, p_b * (t_b / t).powf(G0 / (R_AIR * lapse)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn us1976_reference_points() {
        // Tabulated US-1976 values (density kg/m³, temperature K).
        for (z, rho, t) in [
            (0.0, 1.2250, 288.15),
            (5_000.0, 0.73643, 255.68),
            (11_000.0, 0.36480, 216.78),
            (20_000.0, 0.088910, 216.65),
            (30_000.0, 0.018410, 226.51),
            (40_000.0, 0.0039957, 250.35),
        ] {
            let a = us1976(z);
            assert!((a.density_kgm3 / rho - 1.0).abs() < 2e-3, "z={z}: {a:?}");
            assert!((a.temperature_k - t).abs() < 0.1, "z={z}: {a:?}");
        }
        assert!((us1976(0.0).speed_of_sound_mps - 340.294).abs() < 0.01);
    }

    /// Above 86 km: the temperature formulas at their segment ends (isothermal 186.87 K to
    /// 91 km, 240 K at 110 km, 360 K at 120 km, towards T∞ = 1000 K) and the tabulated density
    /// at its nodes; the lower atmosphere's own 86 km density meets the table's first entry.
    #[test]
    fn us1976_upper_atmosphere() {
        let lower = {
            // 84 852 m geopotential: the top of the last layer.
            let h = (R_EARTH_US76 * Z_86_M / (R_EARTH_US76 + Z_86_M)).min(84_852.0);
            let i = LAYERS.len() - 1;
            let (t_b, p_b) = layer_bases()[i];
            let (t, p) = layer(t_b, p_b, LAYERS[i].1, h - LAYERS[i].0);
            (p / (R_AIR * t), t)
        };
        assert!((lower.0 / 6.958e-6 - 1.0).abs() < 2e-3, "{lower:?}");
        // Below 86 km the temperature is the molecular-scale one, T_M = 186.946 K at 86 km;
        // the kinetic temperature there is T_M · M/M₀ = 186.8673 K (US-1976 eq. 22, M/M₀ =
        // 0.999579): a 0.08 K step.
        assert!((lower.1 - 186.946).abs() < 0.01, "{lower:?}");
        for (z, t) in [
            (86.0, 186.8673),
            (91.0, 186.8673),
            (100.0, 195.08),
            (110.0, 240.0),
            (120.0, 360.0),
            (150.0, 634.39),
            (200.0, 854.56),
            (300.0, 976.01),
            (400.0, 995.83),
        ] {
            let a = us1976(z * 1000.0 + 1e-6);
            assert!((a.temperature_k - t).abs() < 0.05, "z={z} km: {a:?}");
        }
        // The table's 86–90 km entries against the hydrostatic law of the isothermal layer
        // (186.8673 K): ρ₉₀/ρ₈₆ = exp(−Δz g/(R T)), g at 88 km from the standard's inverse
        // square (r₀ = 6356.766 km): 0.49093 against the table's 3.416/6.958 = 0.49095 (the
        // molecular weight is still M₀ there; four printed figures are 1.5e-4).
        let g88 = G0 * (R_EARTH_US76 / (R_EARTH_US76 + 88_000.0)).powi(2);
        let hydro = (-4000.0 * g88 / (R_AIR * 186.8673)).exp();
        assert!((upper_density(90.0) / upper_density(86.0) / hydro - 1.0).abs() < 1e-3);
        // Monotone and continuous across 86 km.
        let below = us1976(Z_86_M);
        let above = us1976(Z_86_M + 1e-3);
        assert!((above.density_kgm3 / below.density_kgm3 - 1.0).abs() < 3e-3);
        let mut last = f64::INFINITY;
        for k in 0..=200 {
            let r = us1976(86_000.0 + 2_000.0 * k as f64).density_kgm3;
            assert!(r < last && r > 0.0);
            last = r;
        }
    }

    /// The tabulated density, temperature and speed of sound against the layer formulas they
    /// replace, every 7.3 m from −5 km to 86 km geometric: relative errors below 1e-11
    /// (measured: see the message), and equal to them at the layer bases.
    #[test]
    fn layer_tables_match_the_layer_formulas() {
        let mut worst = [0.0f64; 3];
        let mut z = TABLE_BOTTOM_M;
        while z < Z_86_M {
            let tables = layer_tables();
            let mut i = 0;
            while i + 1 < tables.len() && z > tables[i + 1].z0 {
                i += 1;
            }
            let exact = layer_exact(i, z);
            let a = us1976(z);
            for (j, v) in [a.density_kgm3, a.temperature_k, a.speed_of_sound_mps]
                .iter()
                .enumerate()
            {
                worst[j] = worst[j].max((v / exact[j].0 - 1.0).abs());
            }
            z += 7.3;
        }
        assert!(
            worst.iter().all(|&w| w < 1e-11),
            "largest relative errors (ρ, T, a) {worst:?}"
        );
        eprintln!(
            "largest relative errors of the tables (density, temperature, sound speed): {worst:?}"
        );
        for (i, &(hb, _)) in LAYERS.iter().enumerate().skip(1) {
            let z = geometric(hb);
            let exact = layer_exact(i, z);
            assert!(
                (us1976(z).density_kgm3 / exact[0].0 - 1.0).abs() < 1e-14,
                "layer {i}"
            );
        }
    }

    #[test]
    fn constant_is_constant() {
        let a = Atmosphere::Constant {
            density_kgm3: 1.0,
            temperature_k: 288.15,
        };
        assert_eq!(a.at(0.0), a.at(3000.0));
    }
}
