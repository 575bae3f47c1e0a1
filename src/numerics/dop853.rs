//! Adaptive Dormand–Prince 8(5,3) (Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.5 and §II.10; Hairer's code DOP853): 12 stages of order 8, the
//! last one's end value reused as the next step's first (FSAL, 12 evaluations a step), the
//! error estimated from the 5th- and 3rd-order embedded pairs combined as in DOP853
//! (err = |h| e₅² / √(n (e₅² + 0.01 e₃²))), step-size control with safety 0.9 and the step
//! ratio limited to [1/6, 3] (DOP853's defaults, β = 0), and the 7th-order continuous
//! extension (CONTD8, three more stages) built only for a step in which an event crosses.
//!
//! Coefficients: Hairer's DOP853 (Prince & Dormand 1981, *J. Comp. Appl. Math.* 7, with
//! Hairer's dense output), as published in HNW I and its code.

// The coefficients as published, to 30 digits; the compiler rounds each to the nearest double.
#![allow(clippy::excessive_precision)]

use nalgebra::SVector;

use super::dopri5::initial_step;
use super::events::{Event, Interpolant};
use super::ode::{end_of_step, eval_rhs, next_step, OdeSystem, Outcome};
use super::settings::Tolerances;
use super::NumericsError as IntegrationError;

// Nodes c_i (stage i at t + c_i h). Stage 12 is f(t + h, y_new) (FSAL); 13–15 are the dense
// output's extra stages.
const C: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// The stage coefficients a_ij, row i as (j, a_ij) for the nonzero entries.
const A1: [(usize, f64); 1] = [(0, 5.26001519587677318785587544488e-2)];
const A2: [(usize, f64); 2] = [
    (0, 1.97250569845378994544595329183e-2),
    (1, 5.91751709536136983633785987549e-2),
];
const A3: [(usize, f64); 2] = [
    (0, 2.95875854768068491816892993775e-2),
    (2, 8.87627564304205475450678981324e-2),
];
const A4: [(usize, f64); 3] = [
    (0, 2.41365134159266685502369798665e-1),
    (2, -8.84549479328286085344864962717e-1),
    (3, 9.24834003261792003115737966543e-1),
];
const A5: [(usize, f64); 3] = [
    (0, 3.7037037037037037037037037037e-2),
    (3, 1.70828608729473871279604482173e-1),
    (4, 1.25467687566822425016691814123e-1),
];
const A6: [(usize, f64); 4] = [
    (0, 3.7109375e-2),
    (3, 1.70252211019544039314978060272e-1),
    (4, 6.02165389804559606850219397283e-2),
    (5, -1.7578125e-2),
];
const A7: [(usize, f64); 5] = [
    (0, 3.70920001185047927108779319836e-2),
    (3, 1.70383925712239993810214054705e-1),
    (4, 1.07262030446373284651809199168e-1),
    (5, -1.53194377486244017527936158236e-2),
    (6, 8.27378916381402288758473766002e-3),
];
const A8: [(usize, f64); 6] = [
    (0, 6.24110958716075717114429577812e-1),
    (3, -3.36089262944694129406857109825),
    (4, -8.68219346841726006818189891453e-1),
    (5, 2.75920996994467083049415600797e1),
    (6, 2.01540675504778934086186788979e1),
    (7, -4.34898841810699588477366255144e1),
];
const A9: [(usize, f64); 7] = [
    (0, 4.77662536438264365890433908527e-1),
    (3, -2.48811461997166764192642586468),
    (4, -5.90290826836842996371446475743e-1),
    (5, 2.12300514481811942347288949897e1),
    (6, 1.52792336328824235832596922938e1),
    (7, -3.32882109689848629194453265587e1),
    (8, -2.03312017085086261358222928593e-2),
];
const A10: [(usize, f64); 8] = [
    (0, -9.3714243008598732571704021658e-1),
    (3, 5.18637242884406370830023853209),
    (4, 1.09143734899672957818500254654),
    (5, -8.14978701074692612513997267357),
    (6, -1.85200656599969598641566180701e1),
    (7, 2.27394870993505042818970056734e1),
    (8, 2.49360555267965238987089396762),
    (9, -3.0467644718982195003823669022),
];
const A11: [(usize, f64); 9] = [
    (0, 2.27331014751653820792359768449),
    (3, -1.05344954667372501984066689879e1),
    (4, -2.00087205822486249909675718444),
    (5, -1.79589318631187989172765950534e1),
    (6, 2.79488845294199600508499808837e1),
    (7, -2.85899827713502369474065508674),
    (8, -8.87285693353062954433549289258),
    (9, 1.23605671757943030647266201528e1),
    (10, 6.43392746015763530355970484046e-1),
];
/// Stages 1–11's rows.
const ROWS: [&[(usize, f64)]; 11] = [&A1, &A2, &A3, &A4, &A5, &A6, &A7, &A8, &A9, &A10, &A11];
/// The 8th-order weights b_j (the row a_12,j: y_new is stage 12's argument).
const B: [(usize, f64); 8] = [
    (0, 5.42937341165687622380535766363e-2),
    (5, 4.45031289275240888144113950566),
    (6, 1.89151789931450038304281599044),
    (7, -5.8012039600105847814672114227),
    (8, 3.1116436695781989440891606237e-1),
    (9, -1.52160949662516078556178806805e-1),
    (10, 2.01365400804030348374776537501e-1),
    (11, 4.47106157277725905176885569043e-2),
];
/// The dense output's extra stages 13–15.
const A13: [(usize, f64); 8] = [
    (0, 5.61675022830479523392909219681e-2),
    (6, 2.53500210216624811088794765333e-1),
    (7, -2.46239037470802489917441475441e-1),
    (8, -1.24191423263816360469010140626e-1),
    (9, 1.5329179827876569731206322685e-1),
    (10, 8.20105229563468988491666602057e-3),
    (11, 7.56789766054569976138603589584e-3),
    (12, -8.298e-3),
];
const A14: [(usize, f64); 8] = [
    (0, 3.18346481635021405060768473261e-2),
    (5, 2.83009096723667755288322961402e-2),
    (6, 5.35419883074385676223797384372e-2),
    (7, -5.49237485713909884646569340306e-2),
    (10, -1.08347328697249322858509316994e-4),
    (11, 3.82571090835658412954920192323e-4),
    (12, -3.40465008687404560802977114492e-4),
    (13, 1.41312443674632500278074618366e-1),
];
const A15: [(usize, f64); 8] = [
    (0, -4.28896301583791923408573538692e-1),
    (5, -4.69762141536116384314449447206),
    (6, 7.68342119606259904184240953878),
    (7, 4.06898981839711007970213554331),
    (8, 3.56727187455281109270669543021e-1),
    (12, -1.39902416515901462129418009734e-3),
    (13, 2.9475147891527723389556272149),
    (14, -9.15095847217987001081870187138),
];

/// The 5th-order error estimate's weights (b − b̂₅), DOP853's er1 … er12.
const E5: [(usize, f64); 8] = [
    (0, 0.1312004499419488073250102996e-1),
    (5, -0.1225156446376204440720569753e1),
    (6, -0.4957589496572501915214079952),
    (7, 0.1664377182454986536961530415e1),
    (8, -0.3503288487499736816886487290),
    (9, 0.3341791187130174790297318841),
    (10, 0.8192320648511571246570742613e-1),
    (11, -0.2235530786388629525884427845e-1),
];
/// The 3rd-order estimate b − b̂₃: DOP853's bhh1, bhh2, bhh3 taken from b on stages 0, 8, 11.
const BHH: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];

/// The continuous extension's coefficients d_4 … d_7 (DOP853's d41 … d716) on the 16 stages.
const D: [[(usize, f64); 12]; 4] = [
    [
        (0, -0.84289382761090128651353491142e1),
        (5, 0.56671495351937776962531783590),
        (6, -0.30689499459498916912797304727e1),
        (7, 0.23846676565120698287728149680e1),
        (8, 0.21170345824450282767155149946e1),
        (9, -0.87139158377797299206789907490),
        (10, 0.22404374302607882758541771650e1),
        (11, 0.63157877876946881815570249290),
        (12, -0.88990336451333310820698117400e-1),
        (13, 0.18148505520854727256656404962e2),
        (14, -0.91946323924783554000451984436e1),
        (15, -0.44360363875948939664310572000e1),
    ],
    [
        (0, 0.10427508642579134603413151009e2),
        (5, 0.24228349177525818288430175319e3),
        (6, 0.16520045171727028198505394887e3),
        (7, -0.37454675472269020279518312152e3),
        (8, -0.22113666853125306036270938578e2),
        (9, 0.77334326684722638389603898808e1),
        (10, -0.30674084731089398182061213626e2),
        (11, -0.93321305264302278729567221706e1),
        (12, 0.15697238121770843886131091075e2),
        (13, -0.31139403219565177677282850411e2),
        (14, -0.93529243588444783865713862664e1),
        (15, 0.35816841486394083752465898540e2),
    ],
    [
        (0, 0.19985053242002433820987653617e2),
        (5, -0.38703730874935176555105901742e3),
        (6, -0.18917813819516756882830838328e3),
        (7, 0.52780815920542364900561016686e3),
        (8, -0.11573902539959630126141871134e2),
        (9, 0.68812326946963000169666922661e1),
        (10, -0.10006050966910838403183860980e1),
        (11, 0.77771377980534432092869265740),
        (12, -0.27782057523535084065932004339e1),
        (13, -0.60196695231264120758267380846e2),
        (14, 0.84320405506677161018159903784e2),
        (15, 0.11992291136182789328035130030e2),
    ],
    [
        (0, -0.25693933462703749003312586129e2),
        (5, -0.15418974869023643374053993627e3),
        (6, -0.23152937917604549567536039109e3),
        (7, 0.35763911791061412378285349910e3),
        (8, 0.93405324183624310003907691704e2),
        (9, -0.37458323136451633156875139351e2),
        (10, 0.10409964950896230045147246184e3),
        (11, 0.29840293426660503123344363579e2),
        (12, -0.43533456590011143754432175058e2),
        (13, 0.96324553959188282948394950600e2),
        (14, -0.39177261675615439165231486172e2),
        (15, -0.14972683625798562581422125276e3),
    ],
];

// Step-size controller (DOP853's defaults).
const SAFETY: f64 = 0.9;
/// err^(1/8): the controller's exponent for the order-8 method (β = 0, no PI term).
const EXPO: f64 = 1.0 / 8.0;
/// Step ratio limits: h_new/h in [1/6, 3] (DOP853's fac1 = 0.333, fac2 = 6).
const FAC_GROW_INV: f64 = 1.0 / 6.0;
const FAC_SHRINK: f64 = 1.0 / 0.333;

/// Σ_j w_j k_j over the listed stages.
#[inline(always)]
fn combine<const N: usize>(k: &[SVector<f64, N>], terms: &[(usize, f64)]) -> SVector<f64, N> {
    let mut s = SVector::<f64, N>::zeros();
    for i in 0..N {
        let mut acc = 0.0;
        for &(j, w) in terms {
            acc += w * k[j][i];
        }
        s[i] = acc;
    }
    s
}

/// y + h Σ_j a_j k_j: the argument of a stage.
#[inline(always)]
fn stage_point<const N: usize>(
    y: &SVector<f64, N>,
    h: f64,
    k: &[SVector<f64, N>],
    terms: &[(usize, f64)],
) -> SVector<f64, N> {
    let mut s = *y;
    for i in 0..N {
        let mut acc = 0.0;
        for &(j, w) in terms {
            acc += w * k[j][i];
        }
        s[i] += h * acc;
    }
    s
}

/// DOP853's continuous extension (order 7) over one step (HNW I §II.6, CONTD8):
/// y(t + θh) = y + θ(F₀ + (1−θ)(F₁ + θ(F₂ + (1−θ)(F₃ + θ(F₄ + (1−θ)(F₅ + θF₆)))))).
struct Dense853<const N: usize> {
    t: f64,
    h: f64,
    y: SVector<f64, N>,
    f: [SVector<f64, N>; 7],
}

impl<const N: usize> Dense853<N> {
    /// From the step's 13 stages (`k[12]` = f(t + h, y_new)): three more evaluations.
    fn new<S: OdeSystem<N>>(
        sys: &S,
        t: f64,
        h: f64,
        y: &SVector<f64, N>,
        y_new: &SVector<f64, N>,
        k13: &[SVector<f64, N>; 13],
        evals: &mut usize,
    ) -> Result<Self, IntegrationError> {
        let mut k = [SVector::<f64, N>::zeros(); 16];
        k[..13].copy_from_slice(k13);
        for (i, row) in [(13, &A13[..]), (14, &A14[..]), (15, &A15[..])] {
            k[i] = eval_rhs(sys, t + C[i] * h, &stage_point(y, h, &k, row), evals)?;
        }
        let dy = y_new - y;
        let f0 = k[0] * h - dy;
        let f2 = dy * 2.0 - (k[12] + k[0]) * h;
        let d = |r: usize| combine(&k, &D[r]) * h;
        Ok(Dense853 {
            t,
            h,
            y: *y,
            f: [dy, f0, f2, d(0), d(1), d(2), d(3)],
        })
    }
}

impl<const N: usize> Interpolant<N> for Dense853<N> {
    #[inline]
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t) / self.h;
        let s1 = 1.0 - s;
        let f = &self.f;
        let inner = f[4] + (f[5] + f[6] * s) * s1;
        let inner = f[2] + (f[3] + inner * s) * s1;
        self.y + (f[0] + (f[1] + inner * s) * s1) * s
    }
}

/// The error of a step in DOP853's norm: |h| e₅² / √(n (e₅² + 0.01 e₃²)), each eᵢ² the sum
/// of squares of the estimate scaled by sk = atol + rtol·max(|y|, |y_new|).
#[inline(always)]
fn error_norm<const N: usize>(
    k: &[SVector<f64, N>],
    y: &SVector<f64, N>,
    y_new: &SVector<f64, N>,
    h: f64,
    tol: &Tolerances,
) -> f64 {
    if N == 0 {
        return 0.0;
    }
    let (mut e5, mut e3) = (0.0, 0.0);
    for i in 0..N {
        let sk = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
        let mut r5 = 0.0;
        for &(j, w) in &E5 {
            r5 += w * k[j][i];
        }
        let mut r3 = 0.0;
        for &(j, w) in &B {
            r3 += w * k[j][i];
        }
        for &(j, w) in &BHH {
            r3 -= w * k[j][i];
        }
        e5 += (r5 / sk) * (r5 / sk);
        e3 += (r3 / sk) * (r3 / sk);
    }
    let deno = e5 + 0.01 * e3;
    let deno = if deno > 0.0 { deno } else { 1.0 };
    h.abs() * e5 / (N as f64 * deno).sqrt()
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn dop853<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    tol: &Tolerances,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    events: &[Event<'_, N>],
    g_prev: &mut [f64],
    observer: &mut dyn FnMut(f64, &SVector<f64, N>),
) -> Result<Outcome<N>, IntegrationError> {
    let mut evals = 0usize;
    let mut t = t0;
    let mut y = y0;
    let mut k = [SVector::<f64, N>::zeros(); 13];
    k[0] = eval_rhs(sys, t, &y, &mut evals)?;
    let mut h = if tol.h_initial > 0.0 {
        tol.h_initial
    } else {
        initial_step(sys, t0, &y0, &k[0], t_end - t0, tol, 8, &mut evals)?
    };
    h = h.max(tol.h_min).min(tol.h_max);

    let (mut steps, mut rejected) = (0usize, 0usize);
    let (mut reject_prev, mut first_step) = (false, true);

    loop {
        let (hh, t_new, last) = next_step(t, h, t_end, steps + rejected, tol)?;

        for (i, row) in ROWS.iter().enumerate() {
            let s = i + 1;
            let ts = if s == 11 { t_new } else { t + C[s] * hh };
            k[s] = eval_rhs(sys, ts, &stage_point(&y, hh, &k, row), &mut evals)?;
        }
        let y_new = stage_point(&y, hh, &k, &B);
        k[12] = eval_rhs(sys, t_new, &y_new, &mut evals)?;
        let err = error_norm(&k, &y, &y_new, hh, tol);

        if err <= 1.0 {
            // Accepted.
            steps += 1;
            let fac11 = err.powf(EXPO);
            let fac = (fac11 / SAFETY).clamp(FAC_GROW_INV, FAC_SHRINK);
            let mut h_new = hh / fac;
            if reject_prev {
                h_new = h_new.min(hh);
            }
            reject_prev = false;

            let stop = end_of_step(
                events,
                g_prev,
                (t, t_new),
                &y_new,
                first_step,
                last,
                || Dense853::new(sys, t, hh, &y, &y_new, &k, &mut evals),
                observer,
            )?;
            if let Some(stop) = stop {
                return Ok(Outcome::at_stop(stop, (steps, rejected, evals), h_new, h));
            }
            first_step = false;
            t = t_new;
            y = y_new;
            k[0] = k[12];
            h = h_new;
        } else {
            // Rejected (NaN error also lands here and shrinks maximally).
            rejected += 1;
            reject_prev = true;
            let shrink = if err.is_finite() {
                (err.powf(EXPO) / SAFETY).min(FAC_SHRINK)
            } else {
                FAC_SHRINK
            };
            h = hh / shrink;
        }
    }
}
