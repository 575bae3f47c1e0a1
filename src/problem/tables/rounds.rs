//! `[tubes]` and `[salvo]`: where the rounds sit on the launcher, and how they are fired — order,
//! interval, ripples, per-round imperfection draws, exhaust impingement and the relaxation-bias
//! strip. A problem without them fires one round from one tube.

use std::f64::consts::PI;

use nalgebra::Vector3;
use serde::Deserialize;

use crate::model::imperfection::RoundDraw;
use crate::model::rocket::Rocket;
use crate::model::rounds::{BiasStrip, Draws, Impingement, ImpingementLoad, Rounds, Tube};
use crate::problem::check::{check, closed, open_positive, table, Range};
use crate::problem::error::{ProblemError, R};

/// `[tubes]`: a rectangular pattern; tubes are numbered row by row from the top row, and
/// left to right (−y to +y) within a row. Positions in the frame that carries the rails (the
/// pod frame from the trunnion for a vehicle launcher, the launch-axis frame from the pivot for a
/// pivot launcher).
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawTubes {
    /// Height of each row above the reference axis, perpendicular to the tubes, m.
    pub row_heights_m: Vec<f64>,
    /// Lateral position of each column, m (+ right).
    pub column_offsets_m: Vec<f64>,
    /// Axial station of the breech (the rocket's aft end at rest), m.
    pub breech_axial_m: f64,
    /// Travel of the rocket's aft end when it passes the muzzle, m (none: an open rail).
    #[serde(default)]
    pub exit_travel_m: Option<f64>,
}

/// `salvo.order`: "report" or a list of tube numbers.
#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub enum RawOrder {
    Named(String),
    Tubes(Vec<i64>),
}

/// `salvo.strip_relaxation_bias`: true / "static", "linear", false / "none".
#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub enum RawStrip {
    Flag(bool),
    Mode(StripMode),
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum StripMode {
    Static,
    Linear,
    None,
}

/// `salvo.impingement.load`.
#[derive(Deserialize, Debug, Clone, Copy, Default)]
#[serde(rename_all = "snake_case")]
pub enum ImpingementLoadKind {
    #[default]
    Force,
    PodCouple,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawSalvo {
    /// Time between successive ignitions, s (required with more than one round).
    #[serde(default)]
    pub firing_interval_s: Option<f64>,
    #[serde(default)]
    pub order: Option<RawOrder>,
    #[serde(default = "one")]
    pub ripples: u64,
    #[serde(default)]
    pub strip_relaxation_bias: Option<RawStrip>,
    #[serde(default)]
    pub imperfections: Option<RawSalvoImperfections>,
    #[serde(default)]
    pub impingement: Option<RawImpingement>,
}

/// Per-round imperfections: the report's random generator, or explicit lists in firing order.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawSalvoImperfections {
    #[serde(default)]
    pub mass_offset_max_m: Option<f64>,
    #[serde(default)]
    pub thrust_offset_m: Option<f64>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub mass_offsets_m: Option<Vec<f64>>,
    #[serde(default)]
    pub thrust_offsets_m: Option<Vec<f64>>,
    #[serde(default)]
    pub planes_deg: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawImpingement {
    pub travel_m: Vec<f64>,
    pub force_n: Vec<f64>,
    /// Multiplies the force (profiles B–D of Fig. 11 as scaled copies).
    #[serde(default = "onef")]
    pub scale: f64,
    pub centroid_axial_m: f64,
    #[serde(default)]
    pub load: ImpingementLoadKind,
}

fn one() -> u64 {
    1
}
fn onef() -> f64 {
    1.0
}

/// The report's firing order (§VI): row by row from the top; within a row, outboard to
/// inboard, alternating sides starting on the left.
pub fn report_order(rows: usize, columns: &[f64]) -> Vec<usize> {
    let mut cols: Vec<usize> = (0..columns.len()).collect();
    // Outboard first; at equal distance the left one first.
    cols.sort_by(|&a, &b| {
        columns[b]
            .abs()
            .total_cmp(&columns[a].abs())
            .then(columns[a].total_cmp(&columns[b]))
    });
    let mut order = Vec::with_capacity(rows * columns.len());
    for r in 0..rows {
        order.extend(cols.iter().map(|&c| r * columns.len() + c));
    }
    order
}

/// The tubes of `[tubes]`, and the muzzle (exit travel) when given; `travel_at_eog_m` is the
/// rail travel at the last contact (the muzzle must be beyond it).
/// Rounds a problem may fire in all (ripples × rounds per ripple).
pub const MAX_ROUNDS_FIRED: u64 = 50_000;

/// Tubes a pod may have (the largest multiple launchers carry a few dozen).
pub const MAX_TUBES: usize = 1_000;

/// Breakpoints of the exhaust-impingement table (its load is looked up along every departed
/// rocket's travel, for every tube, at every step).
pub const MAX_IMPINGEMENT_BREAKPOINTS: usize = 1_000;

pub(crate) fn tubes(
    t: &RawTubes,
    rocket: &Rocket,
    travel_at_eog_m: f64,
) -> R<(Vec<Tube>, Option<f64>)> {
    for (key, n) in [
        ("tubes.row_heights_m", t.row_heights_m.len()),
        ("tubes.column_offsets_m", t.column_offsets_m.len()),
    ] {
        if n == 0 {
            return Err(ProblemError::field(
                key,
                "is empty: the tube pattern needs at least one row and one column",
            ));
        }
    }
    let count = t
        .row_heights_m
        .len()
        .saturating_mul(t.column_offsets_m.len());
    if count > MAX_TUBES {
        return Err(ProblemError::field(
            "tubes.column_offsets_m",
            format!(
                "{} rows × {} columns = {count} tubes (at most {MAX_TUBES})",
                t.row_heights_m.len(),
                t.column_offsets_m.len()
            ),
        ));
    }
    for (i, h) in t.row_heights_m.iter().enumerate() {
        check(
            &format!("tubes.row_heights_m[{i}]"),
            *h,
            closed(-100.0, 100.0),
        )?;
    }
    for (i, c) in t.column_offsets_m.iter().enumerate() {
        check(
            &format!("tubes.column_offsets_m[{i}]"),
            *c,
            closed(-100.0, 100.0),
        )?;
    }
    let breech = check(
        "tubes.breech_axial_m",
        t.breech_axial_m,
        closed(-100.0, 100.0),
    )?;
    let tubes: Vec<Vector3<f64>> = t
        .row_heights_m
        .iter()
        .flat_map(|&h| {
            t.column_offsets_m
                .iter()
                .map(move |&y| Vector3::new(breech, y, -h))
        })
        .collect();
    for i in 0..tubes.len() {
        for j in 0..i {
            if (tubes[i] - tubes[j]).norm() < 1e-9 {
                return Err(ProblemError::field(
                    "tubes.column_offsets_m",
                    format!("tubes {j} and {i} are at the same place (rows and columns must be distinct)"),
                ));
            }
        }
    }

    let exit = match t.exit_travel_m {
        Some(x) => Some(check(
            "tubes.exit_travel_m",
            x,
            Range {
                lo: travel_at_eog_m,
                hi: 1000.0,
                open_lo: true,
                open_hi: false,
            },
        )?),
        None => None,
    };
    Ok((
        tubes
            .iter()
            .map(|b| Tube::from_breech(*b, rocket.length_m))
            .collect(),
        exit,
    ))
}

/// The rounds: `tubes` (with the pattern's row and column counts for the report order) fired
/// as `[salvo]` says, or the first tube fired once without it.
pub(crate) fn rounds(
    tubes: Vec<Tube>,
    pattern: Option<(usize, &[f64])>,
    exit: Option<f64>,
    salvo: Option<&RawSalvo>,
) -> R<Rounds> {
    let default_order = |pattern: Option<(usize, &[f64])>| match pattern {
        Some((rows, columns)) => report_order(rows, columns),
        None => (0..tubes.len()).collect(),
    };
    let Some(sv) = salvo else {
        let order = default_order(pattern);
        if order.len() > 1 {
            return Err(ProblemError::field(
                "salvo.firing_interval_s",
                format!(
                    "missing: {} tubes are fired (give a [salvo] table with the firing interval)",
                    order.len()
                ),
            ));
        }
        return Ok(Rounds {
            tube_exit_travel_m: exit,
            ..Rounds::single(tubes[0])
        });
    };
    let order: Vec<usize> = match &sv.order {
        None => default_order(pattern),
        Some(RawOrder::Named(s)) if s == "report" => default_order(pattern),
        Some(RawOrder::Tubes(a)) => {
            let mut v = Vec::with_capacity(a.len());
            for (i, x) in a.iter().enumerate() {
                let k = Some(*x)
                    .filter(|&k| k >= 0 && (k as usize) < tubes.len())
                    .ok_or_else(|| {
                        ProblemError::field(
                            &format!("salvo.order[{i}]"),
                            format!(
                                "{x} is not a tube number (allowed: integers 0 to {})",
                                tubes.len() - 1
                            ),
                        )
                    })? as usize;
                if v.contains(&k) {
                    return Err(ProblemError::field(
                        &format!("salvo.order[{i}]"),
                        format!("tube {k} is fired twice (each tube holds one rocket)"),
                    ));
                }
                v.push(k);
            }
            v
        }
        Some(RawOrder::Named(other)) => {
            return Err(ProblemError::field(
                "salvo.order",
                format!(
                    "\"{other}\" is not allowed (allowed: \"report\" or a list of tube numbers)"
                ),
            ))
        }
    };
    if order.is_empty() {
        return Err(ProblemError::field(
            "salvo.order",
            "is empty: at least one tube must be fired",
        ));
    }
    if sv.ripples == 0 || sv.ripples > 10_000 {
        return Err(ProblemError::field(
            "salvo.ripples",
            format!(
                "value {} is outside the allowed range [1, 10000]",
                sv.ripples
            ),
        ));
    }
    let interval = match sv.firing_interval_s {
        Some(v) => check("salvo.firing_interval_s", v, open_positive(3600.0))?,
        None if order.len() > 1 => {
            return Err(ProblemError::field(
                "salvo.firing_interval_s",
                format!("missing: {} rounds are fired", order.len()),
            ))
        }
        None => 0.0,
    };
    // One round has no interval (the value is checked, then has no effect).
    let interval = if order.len() == 1 { 0.0 } else { interval };
    // Every round of every ripple is a flight: 50,000 flights take about ten seconds.
    let fired = sv.ripples.saturating_mul(order.len() as u64);
    if fired > MAX_ROUNDS_FIRED {
        return Err(ProblemError::field(
            "salvo.ripples",
            format!(
                "{} ripples of {} rounds fire {fired} rounds (at most {MAX_ROUNDS_FIRED}: allowed ripples ≤ {})",
                sv.ripples,
                order.len(),
                MAX_ROUNDS_FIRED / order.len() as u64
            ),
        ));
    }
    let strip = match sv.strip_relaxation_bias {
        None | Some(RawStrip::Flag(true)) | Some(RawStrip::Mode(StripMode::Static)) => {
            BiasStrip::Static
        }
        Some(RawStrip::Flag(false)) | Some(RawStrip::Mode(StripMode::None)) => BiasStrip::None,
        Some(RawStrip::Mode(StripMode::Linear)) => BiasStrip::Linear,
    };
    let draws = match &sv.imperfections {
        None => Draws::None,
        Some(im) => draws(im, order.len())?,
    };
    let impingement = match &sv.impingement {
        None => None,
        Some(ip) => Some(impingement(ip)?),
    };
    Ok(Rounds {
        tubes,
        order,
        interval_s: interval,
        ripples: sv.ripples as usize,
        draws,
        rockets: Vec::new(),
        strip_relaxation_bias: strip,
        impingement,
        tube_exit_travel_m: exit,
    })
}

fn draws(im: &RawSalvoImperfections, n: usize) -> R<Draws> {
    Ok(
        match (&im.mass_offsets_m, &im.thrust_offsets_m, &im.planes_deg) {
            (None, None, None) => {
                let (Some(r1), Some(r2), Some(seed)) =
                    (im.mass_offset_max_m, im.thrust_offset_m, im.seed)
                else {
                    return Err(ProblemError::field(
                    "salvo.imperfections",
                    "give mass_offset_max_m, thrust_offset_m and seed (the report's generator), or the lists mass_offsets_m, thrust_offsets_m and planes_deg",
                ));
                };
                Draws::Random {
                    mass_offset_max_m: check(
                        "salvo.imperfections.mass_offset_max_m",
                        r1,
                        closed(0.0, 1.0),
                    )?,
                    thrust_offset_m: check(
                        "salvo.imperfections.thrust_offset_m",
                        r2,
                        closed(-1.0, 1.0),
                    )?,
                    seed,
                }
            }
            (Some(m), Some(tr), Some(pl)) => {
                if im.mass_offset_max_m.is_some()
                    || im.thrust_offset_m.is_some()
                    || im.seed.is_some()
                {
                    return Err(ProblemError::field(
                        "salvo.imperfections",
                        "give either the generator keys or the explicit lists, not both",
                    ));
                }
                for (key, len) in [
                    ("salvo.imperfections.mass_offsets_m", m.len()),
                    ("salvo.imperfections.thrust_offsets_m", tr.len()),
                    ("salvo.imperfections.planes_deg", pl.len()),
                ] {
                    if len != n {
                        return Err(ProblemError::field(
                            key,
                            format!(
                                "has {len} entries; one per fired rocket ({}) is required",
                                n
                            ),
                        ));
                    }
                }
                let mut v = Vec::with_capacity(n);
                for i in 0..n {
                    v.push(RoundDraw {
                        mass_offset_m: check(
                            &format!("salvo.imperfections.mass_offsets_m[{i}]"),
                            m[i],
                            closed(-1.0, 1.0),
                        )?,
                        thrust_offset_m: check(
                            &format!("salvo.imperfections.thrust_offsets_m[{i}]"),
                            tr[i],
                            closed(-1.0, 1.0),
                        )?,
                        plane_rad: check(
                            &format!("salvo.imperfections.planes_deg[{i}]"),
                            pl[i],
                            closed(-720.0, 720.0),
                        )? * PI
                            / 180.0,
                    });
                }
                Draws::Explicit(v)
            }
            _ => return Err(ProblemError::field(
                "salvo.imperfections",
                "the explicit lists mass_offsets_m, thrust_offsets_m and planes_deg go together",
            )),
        },
    )
}

fn impingement(ip: &RawImpingement) -> R<Impingement> {
    if ip.travel_m.len() > MAX_IMPINGEMENT_BREAKPOINTS {
        return Err(ProblemError::field(
            "salvo.impingement.travel_m",
            format!(
                "has {} entries (at most {MAX_IMPINGEMENT_BREAKPOINTS})",
                ip.travel_m.len()
            ),
        ));
    }
    let tab = table(
        "salvo.impingement.travel_m",
        ip.travel_m.clone(),
        "salvo.impingement.force_n",
        ip.force_n.clone(),
    )?;
    if tab.xs()[0] < 0.0 {
        return Err(ProblemError::field(
            "salvo.impingement.travel_m",
            format!("value {} is outside the allowed range [0, ∞)", tab.xs()[0]),
        ));
    }
    for (i, f) in tab.ys().iter().enumerate() {
        check(
            &format!("salvo.impingement.force_n[{i}]"),
            *f,
            closed(0.0, 1e8),
        )?;
    }
    let scale = check("salvo.impingement.scale", ip.scale, closed(0.0, 1e3))?;
    let load = match ip.load {
        ImpingementLoadKind::Force => ImpingementLoad::Force,
        ImpingementLoadKind::PodCouple => ImpingementLoad::PodCouple,
    };
    Ok(Impingement {
        load,
        force_vs_travel: tab.scaled(scale),
        centroid_axial_m: check(
            "salvo.impingement.centroid_axial_m",
            ip.centroid_axial_m,
            closed(-100.0, 100.0),
        )?,
    })
}
