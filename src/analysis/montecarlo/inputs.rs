//! The drawn inputs of a Monte Carlo run as one vector u (docs/design.md §1.6.1): what the
//! linear map of the end point is a map of.
//!
//! A magnitude with a uniform direction (thrust misalignment, thrust-line offset, dynamic
//! imbalance, centre-of-mass offset, a wind from a uniform direction) enters as its two
//! components, and a round's imperfection pairs as the rocket *flies* them: the problem's own
//! imperfection plus the draw, turned by the drawn roll at ignition ([`Imperfection::rolled`]
//! turns every pair (α_y, α_z), (μ₂, μ₃), (y, z) by the same rotation). The flight depends on
//! those components, not on the roll or the direction apart, and to first order linearly. The
//! other inputs are the draws as drawn: aim errors, scale deviations (scale − 1), wind
//! components, generic keys (value − nominal).
//!
//! Every input's mean and the inputs' covariance Σ are exact, from the distributions'
//! moments ([`Distribution::mean`], [`Distribution::variance`]): a pair's components are
//! uncorrelated with variance E\[m²\]/2 each; with a uniform roll the pairs of one round are
//! turned together, so E[R A Rᵀ] = (tr A / 2) I + ((A₂₁ − A₁₂)/2) [[0, −1], [1, 0]] for
//! A = o_i o_jᵀ + δ_ij (E\[m_i²\]/2) I (o the problem's own pairs) couples them.

use serde::{Deserialize, Serialize};

use super::draw::SampleDraw;
use crate::model::dispersion::{DispersionSpec, LaunchVariation, RoundVariation, WindTolerance};
use crate::model::imperfection::Imperfection;
use crate::numerics::distribution::Distribution;

/// The four imperfection pairs of a round.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pair {
    ThrustMisalignment,
    ThrustOffset,
    DynamicImbalance,
    CgOffset,
}

/// A round's relative scale deviations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    Impulse,
    BurnTime,
    Drag,
    NormalForce,
}

/// What one input is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum InputKind {
    /// Component `axis` (0: y-like, 1: z-like) of a round's flown imperfection pair.
    Pair {
        pair: Pair,
        round: usize,
        axis: usize,
    },
    Scale {
        scale: Scale,
        round: usize,
    },
    ElevationError,
    AzimuthError,
    LauncherFrequency,
    LauncherDamping,
    /// Earth-frame wind component (0 x, 1 y, 2 z).
    Wind {
        axis: usize,
    },
    /// Generic key `index` of `[dispersion]`.
    Key {
        index: usize,
    },
}

/// One input: what it is, the dispersion source it belongs to, its exact mean and standard
/// deviation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Input {
    pub name: String,
    /// The `[dispersion]` item (a row of the error budget).
    pub source: String,
    #[serde(flatten)]
    pub kind: InputKind,
    pub mean: f64,
    pub std: f64,
}

/// The inputs of a problem's `[dispersion]` with their exact mean and covariance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputSpace {
    pub inputs: Vec<Input>,
    /// Σ, row-major p × p.
    pub covariance: Vec<f64>,
    /// The problem's own imperfection (every round's rocket before its draws).
    pub own: Imperfection,
    /// The generic keys' nominal values.
    pub key_nominals: Vec<f64>,
    pub rounds: usize,
}

fn pair_source(p: Pair) -> &'static str {
    match p {
        Pair::ThrustMisalignment => "thrust_misalignment_rad",
        Pair::ThrustOffset => "thrust_offset_m",
        Pair::DynamicImbalance => "dynamic_imbalance_rad",
        Pair::CgOffset => "cg_offset_m",
    }
}

const PAIRS: [Pair; 4] = [
    Pair::ThrustMisalignment,
    Pair::ThrustOffset,
    Pair::DynamicImbalance,
    Pair::CgOffset,
];
const SCALES: [Scale; 4] = [
    Scale::Impulse,
    Scale::BurnTime,
    Scale::Drag,
    Scale::NormalForce,
];

fn pair_dist(spec: &DispersionSpec, p: Pair) -> Option<&Distribution> {
    match p {
        Pair::ThrustMisalignment => spec.thrust_misalignment_rad.as_ref(),
        Pair::ThrustOffset => spec.thrust_offset_m.as_ref(),
        Pair::DynamicImbalance => spec.dynamic_imbalance_rad.as_ref(),
        Pair::CgOffset => spec.cg_offset_m.as_ref(),
    }
}

fn scale_dist(spec: &DispersionSpec, s: Scale) -> (Option<&Distribution>, &'static str) {
    match s {
        Scale::Impulse => (spec.impulse_scale.as_ref(), "impulse_scale"),
        Scale::BurnTime => (spec.burn_time_scale.as_ref(), "burn_time_scale"),
        Scale::Drag => (spec.drag_scale.as_ref(), "drag_scale"),
        Scale::NormalForce => (spec.normal_force_scale.as_ref(), "normal_force_scale"),
    }
}

/// A pair's components in `im`.
fn pair_of(im: &Imperfection, p: Pair) -> [f64; 2] {
    match p {
        Pair::ThrustMisalignment => [im.alpha_y, im.alpha_z],
        Pair::ThrustOffset => [im.offset_y, im.offset_z],
        Pair::DynamicImbalance => [im.mu2, im.mu3],
        Pair::CgOffset => [im.cg_offset_y, im.cg_offset_z],
    }
}

fn pair_names(p: Pair) -> [&'static str; 2] {
    match p {
        Pair::ThrustMisalignment => ["thrust misalignment α_y", "thrust misalignment α_z"],
        Pair::ThrustOffset => ["thrust-line offset y", "thrust-line offset z"],
        Pair::DynamicImbalance => ["dynamic imbalance μ₂", "dynamic imbalance μ₃"],
        Pair::CgOffset => ["CG offset y", "CG offset z"],
    }
}

fn set_pair_draw(v: &mut RoundVariation, p: Pair, m: f64, dir: f64) {
    let (a, b) = match p {
        Pair::ThrustMisalignment => (&mut v.misalignment_rad, &mut v.misalignment_dir_rad),
        Pair::ThrustOffset => (&mut v.thrust_offset_m, &mut v.thrust_offset_dir_rad),
        Pair::DynamicImbalance => (&mut v.imbalance_rad, &mut v.imbalance_dir_rad),
        Pair::CgOffset => (&mut v.cg_offset_m, &mut v.cg_offset_dir_rad),
    };
    *a = m;
    *b = dir;
}

fn scale_of(v: &RoundVariation, s: Scale) -> f64 {
    match s {
        Scale::Impulse => v.impulse_scale,
        Scale::BurnTime => v.burn_time_scale,
        Scale::Drag => v.drag_scale,
        Scale::NormalForce => v.normal_force_scale,
    }
}

fn scale_mut(v: &mut RoundVariation, s: Scale) -> &mut f64 {
    match s {
        Scale::Impulse => &mut v.impulse_scale,
        Scale::BurnTime => &mut v.burn_time_scale,
        Scale::Drag => &mut v.drag_scale,
        Scale::NormalForce => &mut v.normal_force_scale,
    }
}

/// A scalar input drawn from `d`.
fn scalar(name: &str, source: &str, kind: InputKind, d: &Distribution) -> (Input, f64) {
    (
        Input {
            name: name.to_string(),
            source: source.to_string(),
            kind,
            mean: d.mean(),
            std: d.variance().sqrt(),
        },
        d.variance(),
    )
}

/// A piece of the block-diagonal input covariance: its inputs and their q × q block.
struct Block {
    inputs: Vec<Input>,
    cov: Vec<f64>,
}

impl Block {
    fn scalar((input, var): (Input, f64)) -> Block {
        Block {
            inputs: vec![input],
            cov: vec![var],
        }
    }
}

/// The launch-level inputs: aim errors, launcher tolerances, wind, generic keys (each its own
/// block: they are drawn independently).
fn launch_blocks(spec: &DispersionSpec) -> Vec<Block> {
    let mut out = Vec::new();
    let items = [
        (
            &spec.elevation_error_rad,
            "elevation error",
            "elevation_error_rad",
            InputKind::ElevationError,
        ),
        (
            &spec.azimuth_error_rad,
            "azimuth error",
            "azimuth_error_rad",
            InputKind::AzimuthError,
        ),
        (
            &spec.launcher_frequency_scale,
            "launcher frequency scale − 1",
            "launcher_frequency_scale",
            InputKind::LauncherFrequency,
        ),
        (
            &spec.launcher_damping_scale,
            "launcher damping scale − 1",
            "launcher_damping_scale",
            InputKind::LauncherDamping,
        ),
    ];
    for (d, name, source, kind) in items {
        if let Some(d) = d {
            out.push(Block::scalar(scalar(name, source, kind, d)));
        }
    }
    match &spec.wind {
        None => {}
        Some(WindTolerance::PerAxis {
            x_mps,
            y_mps,
            z_mps,
        }) => {
            for (axis, d) in [x_mps, y_mps, z_mps].into_iter().enumerate() {
                if let Some(d) = d {
                    let name = ["wind x", "wind y", "wind z"][axis];
                    out.push(Block::scalar(scalar(
                        name,
                        "wind",
                        InputKind::Wind { axis },
                        d,
                    )));
                }
            }
        }
        Some(WindTolerance::UniformDirection { speed_mps }) => {
            // (v cos φ, v sin φ), φ uniform: uncorrelated components of variance E[v²]/2.
            let v = 0.5 * speed_mps.second_moment();
            for axis in 0..2 {
                let input = Input {
                    name: ["wind x", "wind y"][axis].to_string(),
                    source: "wind".into(),
                    kind: InputKind::Wind { axis },
                    mean: 0.0,
                    std: v.sqrt(),
                };
                out.push(Block::scalar((input, v)));
            }
        }
    }
    for (i, k) in spec.keys.iter().enumerate() {
        let name = format!("{} − nominal", k.key);
        let source = format!("key {}", k.key);
        let kind = InputKind::Key { index: i };
        out.push(Block::scalar(scalar(&name, &source, kind, &k.distribution)));
    }
    out
}

/// The covariance of pairs `pa`, `pb` of one round (entry [r][c] between component r of pa and
/// c of pb): with a uniform roll E_φ[R A Rᵀ] = (tr A / 2) I + ((A₂₁ − A₁₂)/2) J for A = o_a o_bᵀ
/// + δ_ab (E\[m²\]/2) I; without, δ_ab (E\[m²\]/2) I.
fn pair_cov(spec: &DispersionSpec, own: &Imperfection, pa: Pair, pb: Pair) -> [[f64; 2]; 2] {
    let half_m2 = |p: Pair| pair_dist(spec, p).map_or(0.0, |d| 0.5 * d.second_moment());
    let same = pa == pb;
    if spec.roll_at_ignition_uniform {
        let (oa, ob) = (pair_of(own, pa), pair_of(own, pb));
        let mut aa = [
            [oa[0] * ob[0], oa[0] * ob[1]],
            [oa[1] * ob[0], oa[1] * ob[1]],
        ];
        if same {
            aa[0][0] += half_m2(pa);
            aa[1][1] += half_m2(pa);
        }
        let tr = 0.5 * (aa[0][0] + aa[1][1]);
        let sk = 0.5 * (aa[1][0] - aa[0][1]);
        [[tr, -sk], [sk, tr]]
    } else if same {
        [[half_m2(pa), 0.0], [0.0, half_m2(pa)]]
    } else {
        [[0.0; 2]; 2]
    }
}

/// Round j's imperfection pairs as one block (one roll turns them together): a pair is an
/// input when it is drawn, or when a uniform roll turns the problem's own pair.
fn pair_block(spec: &DispersionSpec, own: &Imperfection, j: usize, suffix: &str) -> Block {
    let roll = spec.roll_at_ignition_uniform;
    let present: Vec<Pair> = PAIRS
        .into_iter()
        .filter(|&p| pair_dist(spec, p).is_some() || (roll && pair_of(own, p) != [0.0; 2]))
        .collect();
    let q = 2 * present.len();
    let mut cov = vec![0.0; q * q];
    for (a, &pa) in present.iter().enumerate() {
        for (b, &pb) in present.iter().enumerate() {
            let m = pair_cov(spec, own, pa, pb);
            for r in 0..2 {
                for c in 0..2 {
                    cov[(2 * a + r) * q + 2 * b + c] = m[r][c];
                }
            }
        }
    }
    let mut inputs = Vec::with_capacity(q);
    for (a, &p) in present.iter().enumerate() {
        let own_p = pair_of(own, p);
        for axis in 0..2 {
            let v = cov[(2 * a + axis) * q + 2 * a + axis];
            inputs.push(Input {
                name: format!("{}{suffix}", pair_names(p)[axis]),
                source: pair_source(p).into(),
                kind: InputKind::Pair {
                    pair: p,
                    round: j,
                    axis,
                },
                mean: if roll { 0.0 } else { own_p[axis] },
                std: v.sqrt(),
            });
        }
    }
    Block { inputs, cov }
}

/// Round j's scale deviations (each its own block).
fn scale_blocks(spec: &DispersionSpec, j: usize, suffix: &str) -> Vec<Block> {
    SCALES
        .into_iter()
        .filter_map(|s| {
            let (d, source) = scale_dist(spec, s);
            let name = format!("{source} − 1{suffix}");
            d.map(|d| {
                Block::scalar(scalar(
                    &name,
                    source,
                    InputKind::Scale { scale: s, round: j },
                    d,
                ))
            })
        })
        .collect()
}

impl InputSpace {
    /// The inputs of `spec` for a rocket whose own imperfection is `own`, fired `rounds` rounds
    /// a sample: the launch-level inputs, then each round's pairs and scales.
    pub fn new(spec: &DispersionSpec, own: &Imperfection, rounds: usize) -> InputSpace {
        let mut blocks = launch_blocks(spec);
        for j in 0..rounds {
            let suffix = if rounds > 1 {
                format!(", round {}", j + 1)
            } else {
                String::new()
            };
            let pairs = pair_block(spec, own, j, &suffix);
            if !pairs.inputs.is_empty() {
                blocks.push(pairs);
            }
            blocks.extend(scale_blocks(spec, j, &suffix));
        }
        let p: usize = blocks.iter().map(|b| b.inputs.len()).sum();
        let mut covariance = vec![0.0; p * p];
        let mut inputs = Vec::with_capacity(p);
        for b in blocks {
            let (first, q) = (inputs.len(), b.inputs.len());
            for r in 0..q {
                for c in 0..q {
                    covariance[(first + r) * p + first + c] = b.cov[r * q + c];
                }
            }
            inputs.extend(b.inputs);
        }
        InputSpace {
            inputs,
            covariance,
            own: *own,
            key_nominals: spec.keys.iter().map(|k| k.nominal).collect(),
            rounds,
        }
    }

    /// Number of inputs p.
    pub fn len(&self) -> usize {
        self.inputs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }

    /// Σ_ab.
    pub fn cov(&self, a: usize, b: usize) -> f64 {
        self.covariance[a * self.len() + b]
    }

    /// The means, E[u].
    pub fn means(&self) -> Vec<f64> {
        self.inputs.iter().map(|i| i.mean).collect()
    }

    /// u of a draw (what the flight of that draw flies).
    pub fn values(&self, d: &SampleDraw) -> Vec<f64> {
        let flown: Vec<Imperfection> = d
            .rounds
            .iter()
            .map(|v| self.own.plus(&v.imperfection()).rolled(v.roll_rad))
            .collect();
        self.inputs
            .iter()
            .map(|i| match i.kind {
                InputKind::Pair { pair, round, axis } => {
                    flown.get(round).map_or(0.0, |im| pair_of(im, pair)[axis])
                }
                InputKind::Scale { scale, round } => d
                    .rounds
                    .get(round)
                    .map_or(0.0, |v| scale_of(v, scale) - 1.0),
                InputKind::ElevationError => d.launch.elevation_error_rad,
                InputKind::AzimuthError => d.launch.azimuth_error_rad,
                InputKind::LauncherFrequency => d.launch.frequency_scale - 1.0,
                InputKind::LauncherDamping => d.launch.damping_scale - 1.0,
                InputKind::Wind { axis } => d.launch.wind_mps[axis],
                InputKind::Key { index } => {
                    d.keys.get(index).copied().unwrap_or(0.0)
                        - self.key_nominals.get(index).copied().unwrap_or(0.0)
                }
            })
            .collect()
    }

    /// A draw that flies the inputs `u` (roll zero, each pair's draw the difference between
    /// `u` and the problem's own pair): `values(draw_at(u)) = u`.
    pub fn draw_at(&self, u: &[f64]) -> SampleDraw {
        let mut launch = LaunchVariation::default();
        let mut rounds = vec![RoundVariation::default(); self.rounds];
        let mut keys = self.key_nominals.clone();
        let own_pairs = PAIRS.map(|p| pair_of(&self.own, p));
        let mut pairs = vec![own_pairs; self.rounds];
        for (i, &x) in self.inputs.iter().zip(u) {
            match i.kind {
                InputKind::Pair { pair, round, axis } => {
                    let k = PAIRS.iter().position(|&q| q == pair).unwrap_or(0);
                    pairs[round][k][axis] = x;
                }
                InputKind::Scale { scale, round } => {
                    *scale_mut(&mut rounds[round], scale) = 1.0 + x
                }
                InputKind::ElevationError => launch.elevation_error_rad = x,
                InputKind::AzimuthError => launch.azimuth_error_rad = x,
                InputKind::LauncherFrequency => launch.frequency_scale = 1.0 + x,
                InputKind::LauncherDamping => launch.damping_scale = 1.0 + x,
                InputKind::Wind { axis } => launch.wind_mps[axis] = x,
                InputKind::Key { index } => {
                    if let Some(k) = keys.get_mut(index) {
                        *k += x;
                    }
                }
            }
        }
        for (j, r) in rounds.iter_mut().enumerate() {
            for (k, p) in PAIRS.into_iter().enumerate() {
                let own = pair_of(&self.own, p);
                let (dy, dz) = (pairs[j][k][0] - own[0], pairs[j][k][1] - own[1]);
                let m = dy.hypot(dz);
                let dir = if m > 0.0 { dz.atan2(dy) } else { 0.0 };
                set_pair_draw(r, p, m, dir);
            }
        }
        SampleDraw {
            launch,
            rounds,
            keys,
        }
    }

    /// The dispersion sources in first-appearance order (the rows of the budget).
    pub fn sources(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for i in &self.inputs {
            if !v.contains(&i.source) {
                v.push(i.source.clone());
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::montecarlo::draw::sample_draw;
    use crate::model::dispersion::Sampling;

    fn spec(roll: bool) -> DispersionSpec {
        DispersionSpec {
            thrust_misalignment_rad: Some(Distribution::Rayleigh { sigma: 1e-3 }),
            dynamic_imbalance_rad: Some(Distribution::HalfNormal { sigma: 2e-3 }),
            impulse_scale: Some(Distribution::TruncatedNormal {
                sigma: 0.01,
                low: -0.02,
                high: 0.04,
            }),
            elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            wind: Some(WindTolerance::UniformDirection {
                speed_mps: Distribution::Rayleigh { sigma: 2.0 },
            }),
            roll_at_ignition_uniform: roll,
            ..DispersionSpec::empty()
        }
    }

    fn own() -> Imperfection {
        Imperfection {
            alpha_y: 3e-3,
            mu3: -1e-3,
            ..Imperfection::default()
        }
    }

    /// draw_at inverts values, and the exact mean and covariance match 200,000 draws (within
    /// 5 standard errors of each moment).
    #[test]
    fn inputs_round_trip_and_have_their_exact_moments() {
        for roll in [false, true] {
            let s = DispersionSpec {
                sampling: Sampling::Random,
                ..spec(roll)
            };
            let space = InputSpace::new(&s, &own(), 2);
            let p = space.len();
            let d = sample_draw(&s, 3, 2);
            let u = space.values(&d);
            let back = space.values(&space.draw_at(&u));
            for (a, b) in u.iter().zip(&back) {
                assert!((a - b).abs() <= 1e-15 + 1e-12 * a.abs(), "{u:?} {back:?}");
            }
            let n = 200_000;
            let mut sum = vec![0.0; p];
            let mut sq = vec![0.0; p * p];
            for i in 0..n {
                let u = space.values(&sample_draw(&s, i, 2));
                for a in 0..p {
                    sum[a] += u[a];
                    for b in 0..p {
                        sq[a * p + b] += u[a] * u[b];
                    }
                }
            }
            for a in 0..p {
                let m = sum[a] / n as f64;
                let sd = space.inputs[a].std;
                assert!(
                    (m - space.inputs[a].mean).abs() < 5.0 * sd / (n as f64).sqrt(),
                    "roll {roll} {}: mean {m}",
                    space.inputs[a].name
                );
                for b in 0..p {
                    let mb = sum[b] / n as f64;
                    let c = sq[a * p + b] / n as f64 - m * mb;
                    let scale = sd * space.inputs[b].std;
                    assert!(
                        (c - space.cov(a, b)).abs() < 0.03 * scale,
                        "roll {roll} {} × {}: {c} vs {}",
                        space.inputs[a].name,
                        space.inputs[b].name,
                        space.cov(a, b)
                    );
                }
            }
        }
    }
}
