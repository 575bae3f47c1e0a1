//! The draws of one Monte Carlo sample: a pure function of (seed, sample index), so any thread
//! count and any split into shards gives the same samples.
//!
//! The launch-level draws (aim errors, launcher tolerances, wind, generic keys) come from the
//! sample's stream `random::stream(seed, i)`; round j's draws from its own sub-stream
//! `random::substream(seed, i, j)`, so a salvo's rounds are independent of one another and a
//! problem with more rounds does not shift the draws of the first. Within a stream the items
//! are drawn in a fixed order, and an item not in `[dispersion]` draws nothing.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::model::dispersion::{
    DispersionSpec, LaunchVariation, RoundVariation, Sampling, WindTolerance,
};
use crate::numerics::distribution::Distribution;
use crate::numerics::random::{self, Stream};
use crate::numerics::sampling::{owen_block_seed, owen_shuffle, owen_sobol_shuffled};

/// Every draw of one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleDraw {
    pub launch: LaunchVariation,
    /// One per round, in firing order.
    pub rounds: Vec<RoundVariation>,
    /// The drawn values of the generic keys, in `[dispersion]` order (absolute values).
    pub keys: Vec<f64>,
}

/// Where a sample's uniforms come from: its pseudo-random stream, or its point of an
/// Owen-scrambled Sobol' sequence (one coordinate per draw, in the fixed draw order).
enum Source {
    Random(Stream),
    Sobol {
        seed: u64,
        point: u64,
        dim: u32,
        /// The scramble seed of the current block of 256 dimensions.
        block: u32,
        /// The point's shuffled index in that block ([`owen_shuffle`], once per block).
        shuffled: u32,
    },
}

/// Separates the Sobol' scrambles' seeds from every other stream of the run.
const SOBOL_SALT: u64 = 0x50B0_1F00_D5EE_D001;

impl Source {
    /// Sample `index` of a run of `scrambles` scrambles: point index / scrambles of scramble
    /// index mod scrambles, whose seed is a pure function of (seed, scramble).
    fn sobol(seed: u64, index: u64, scrambles: usize) -> Source {
        let k = scrambles.max(1) as u64;
        let mut rng = random::stream(seed ^ SOBOL_SALT, index % k);
        let seed = rand_core::Rng::next_u64(&mut rng);
        let point = index / k;
        let block = owen_block_seed(seed, point, 0);
        Source::Sobol {
            seed,
            point,
            dim: 0,
            block,
            shuffled: owen_shuffle(block, point),
        }
    }

    fn uniform(&mut self) -> f64 {
        match self {
            Source::Random(r) => random::uniform(r),
            Source::Sobol {
                seed,
                point,
                dim,
                block,
                shuffled,
            } => {
                if *dim > 0 && dim.is_multiple_of(sobol_burley::NUM_DIMENSIONS) {
                    *block = owen_block_seed(*seed, *point, *dim);
                    *shuffled = owen_shuffle(*block, *point);
                }
                let u = owen_sobol_shuffled(*block, *shuffled, *dim);
                *dim += 1;
                u
            }
        }
    }

    fn draw(&mut self, d: &Distribution) -> f64 {
        match self {
            Source::Random(r) => d.sample(r),
            Source::Sobol { .. } => d.quantile(self.uniform()),
        }
    }
}

fn opt(d: &Option<Distribution>, src: &mut Source) -> f64 {
    d.as_ref().map_or(0.0, |d| src.draw(d))
}

/// A magnitude with its uniform direction (the direction is drawn only with the magnitude).
fn vector(d: &Option<Distribution>, src: &mut Source) -> (f64, f64) {
    match d {
        None => (0.0, 0.0),
        Some(d) => {
            let m = src.draw(d);
            (m, 2.0 * PI * src.uniform())
        }
    }
}

/// One round's draws from `src`.
fn round_from(spec: &DispersionSpec, src: &mut Source) -> RoundVariation {
    let (misalignment_rad, misalignment_dir_rad) = vector(&spec.thrust_misalignment_rad, src);
    let (thrust_offset_m, thrust_offset_dir_rad) = vector(&spec.thrust_offset_m, src);
    let (imbalance_rad, imbalance_dir_rad) = vector(&spec.dynamic_imbalance_rad, src);
    let (cg_offset_m, cg_offset_dir_rad) = vector(&spec.cg_offset_m, src);
    let roll_rad = if spec.roll_at_ignition_uniform {
        2.0 * PI * src.uniform()
    } else {
        0.0
    };
    RoundVariation {
        misalignment_rad,
        misalignment_dir_rad,
        thrust_offset_m,
        thrust_offset_dir_rad,
        imbalance_rad,
        imbalance_dir_rad,
        cg_offset_m,
        cg_offset_dir_rad,
        roll_rad,
        impulse_scale: 1.0 + opt(&spec.impulse_scale, src),
        burn_time_scale: 1.0 + opt(&spec.burn_time_scale, src),
        drag_scale: 1.0 + opt(&spec.drag_scale, src),
        normal_force_scale: 1.0 + opt(&spec.normal_force_scale, src),
    }
}

/// Every draw of sample `index` for a scenario firing `rounds` rounds. Random sampling: the
/// launch-level items from `stream(seed, index)`, round j's from `substream(seed, index, j)`.
/// Sobol' sampling: one point whose coordinates are taken in the same order, the launch-level
/// items first, then each round's.
pub fn sample_draw(spec: &DispersionSpec, index: u64, rounds: usize) -> SampleDraw {
    let mut src = match spec.sampling {
        Sampling::Random => Source::Random(random::stream(spec.seed, index)),
        Sampling::Sobol { scrambles } => Source::sobol(spec.seed, index, scrambles),
    };
    let elevation_error_rad = opt(&spec.elevation_error_rad, &mut src);
    let azimuth_error_rad = opt(&spec.azimuth_error_rad, &mut src);
    let frequency_scale = 1.0 + opt(&spec.launcher_frequency_scale, &mut src);
    let damping_scale = 1.0 + opt(&spec.launcher_damping_scale, &mut src);
    let wind_mps = match &spec.wind {
        None => [0.0; 3],
        Some(WindTolerance::PerAxis {
            x_mps,
            y_mps,
            z_mps,
        }) => [
            opt(x_mps, &mut src),
            opt(y_mps, &mut src),
            opt(z_mps, &mut src),
        ],
        Some(WindTolerance::UniformDirection { speed_mps }) => {
            let v = src.draw(speed_mps);
            let (s, c) = (2.0 * PI * src.uniform()).sin_cos();
            [v * c, v * s, 0.0]
        }
    };
    let keys = spec
        .keys
        .iter()
        .map(|k| k.nominal + src.draw(&k.distribution))
        .collect();
    let rounds = (0..rounds as u64)
        .map(|j| match src {
            Source::Random(_) => round_from(
                spec,
                &mut Source::Random(random::substream(spec.seed, index, j)),
            ),
            Source::Sobol { .. } => round_from(spec, &mut src),
        })
        .collect();
    SampleDraw {
        launch: LaunchVariation {
            elevation_error_rad,
            azimuth_error_rad,
            frequency_scale,
            damping_scale,
            wind_mps,
        },
        rounds,
        keys,
    }
}

/// Names of the launch-level draw columns, then the generic keys' (for `samples.csv`).
pub fn launch_columns(spec: &DispersionSpec) -> Vec<String> {
    let mut v: Vec<String> = [
        "elevation_error_rad",
        "azimuth_error_rad",
        "launcher_frequency_scale",
        "launcher_damping_scale",
        "wind_x_mps",
        "wind_y_mps",
        "wind_z_mps",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend(spec.keys.iter().map(|k| k.key.clone()));
    v
}

/// The launch-level draw values in [`launch_columns`] order.
pub fn launch_values(d: &SampleDraw) -> Vec<f64> {
    let l = &d.launch;
    let mut v = vec![
        l.elevation_error_rad,
        l.azimuth_error_rad,
        l.frequency_scale,
        l.damping_scale,
        l.wind_mps[0],
        l.wind_mps[1],
        l.wind_mps[2],
    ];
    v.extend_from_slice(&d.keys);
    v
}

/// Names of one round's draw columns.
pub const ROUND_COLUMNS: [&str; 13] = [
    "misalignment_rad",
    "misalignment_dir_rad",
    "thrust_offset_m",
    "thrust_offset_dir_rad",
    "imbalance_rad",
    "imbalance_dir_rad",
    "cg_offset_m",
    "cg_offset_dir_rad",
    "roll_rad",
    "impulse_scale",
    "burn_time_scale",
    "drag_scale",
    "normal_force_scale",
];

/// One round's draw values in [`ROUND_COLUMNS`] order.
pub fn round_values(r: &RoundVariation) -> [f64; 13] {
    [
        r.misalignment_rad,
        r.misalignment_dir_rad,
        r.thrust_offset_m,
        r.thrust_offset_dir_rad,
        r.imbalance_rad,
        r.imbalance_dir_rad,
        r.cg_offset_m,
        r.cg_offset_dir_rad,
        r.roll_rad,
        r.impulse_scale,
        r.burn_time_scale,
        r.drag_scale,
        r.normal_force_scale,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> DispersionSpec {
        DispersionSpec {
            seed: 11,
            samples: 10,
            max_failure_fraction: 0.0,
            thrust_misalignment_rad: Some(Distribution::Rayleigh { sigma: 1e-3 }),
            thrust_offset_m: None,
            dynamic_imbalance_rad: None,
            cg_offset_m: None,
            roll_at_ignition_uniform: true,
            impulse_scale: Some(Distribution::Uniform {
                low: -0.01,
                high: 0.01,
            }),
            burn_time_scale: None,
            drag_scale: None,
            normal_force_scale: None,
            elevation_error_rad: Some(Distribution::Normal { sigma: 1e-3 }),
            azimuth_error_rad: None,
            launcher_frequency_scale: None,
            launcher_damping_scale: None,
            wind: Some(WindTolerance::UniformDirection {
                speed_mps: Distribution::Rayleigh { sigma: 2.0 },
            }),
            keys: Vec::new(),
            ..DispersionSpec::empty()
        }
    }

    #[test]
    fn draws_are_pure_functions_of_seed_and_index() {
        let s = spec();
        assert_eq!(sample_draw(&s, 5, 3), sample_draw(&s, 5, 3));
        assert_ne!(sample_draw(&s, 5, 3), sample_draw(&s, 6, 3));
        // More rounds do not change the first rounds' draws.
        assert_eq!(
            sample_draw(&s, 5, 3).rounds[..3],
            sample_draw(&s, 5, 7).rounds[..3]
        );
        // Rounds differ from one another.
        let d = sample_draw(&s, 5, 3);
        assert_ne!(d.rounds[0], d.rounds[1]);
        assert_eq!(d.launch.wind_mps[2], 0.0);
    }

    /// Sobol' draws are pure functions of (seed, index) as well, keep the first rounds' draws
    /// when a problem has more rounds, and stratify every coordinate within a scramble: the
    /// first 64 points of scramble 0 put one elevation error in each 1/64 of its CDF.
    #[test]
    fn sobol_draws_are_pure_and_stratified() {
        let s = DispersionSpec {
            sampling: Sampling::Sobol { scrambles: 4 },
            ..spec()
        };
        assert_eq!(sample_draw(&s, 5, 3), sample_draw(&s, 5, 3));
        assert_eq!(
            sample_draw(&s, 5, 3).rounds[..2],
            sample_draw(&s, 5, 2).rounds[..2]
        );
        let mut cells: Vec<usize> = (0..64u64)
            .map(|k| {
                let e = sample_draw(&s, 4 * k, 1).launch.elevation_error_rad;
                (crate::numerics::distribution::normal_cdf(e / 1e-3) * 64.0) as usize
            })
            .collect();
        cells.sort();
        assert_eq!(cells, (0..64).collect::<Vec<_>>());
    }
}
