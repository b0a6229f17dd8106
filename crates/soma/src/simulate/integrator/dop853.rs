//! The Dormand-Prince 8(5,3) method "DOP853" for ẋ = F(t, x): an explicit Runge-Kutta method
//! of order 8 with 12 stages, an error estimate that combines embedded formulas of orders 5 and
//! 3, and a dense output of order 7 from 3 more stages (Hairer, Nørsett & Wanner, Solving
//! Ordinary Differential Equations I, 2nd ed., Springer 1993, Section II.10 "Dormand and
//! Prince, method of order 8", with the step-size control of Section II.4, eq. (4.12)-(4.13);
//! Prince & Dormand, J. Comp. Appl. Math. 7 (1981) 67-75).
//!
//! One step of size h from (t, x), stages k_i = F(t + c_i h, x + h Σ_j a_ij k_j), i = 1..12:
//!
//! - the solution x₁ = x + h Σ b_i k_i (order 8);
//! - the error: with e₅ = h Σ ê_i k_i (b minus the 5th-order weights) and e₃ = h Σ (b_i - b̂̂_i)
//!   k_i (b minus the 3rd-order weights, which use k₁, k₉, k₁₂ only), each measured in the
//!   root-mean-square norm scaled by sc_i = atol + rtol max(|x_i|, |x₁_i|),
//!   err = ‖e₅‖² / √(‖e₅‖² + 0.01 ‖e₃‖²) (HNW II.10, eq. (10.16)), which behaves as O(h⁸);
//! - the step: h_new = h min(6, max(1/3, 0.9 err^(-1/8))) (Hairer's dop853: safety 0.9, the
//!   factor bounded by 1/3 and 6, exponent 1/q with q = 8; β = 0, no step-size stabilization);
//! - on acceptance (err ≤ 1), k₁₃ = F(t + h, x₁) is k₁ of the next step (first same as last);
//! - the dense output: three more stages k₁₄..k₁₆ at c = 0.1, 0.2, 7/9 give a polynomial of
//!   degree 7 in θ = (τ - t)/h that interpolates x, x₁, F at both ends (Hairer's CONTD8 form).
//!
//! The coefficients are those of the published method as tabulated in Hairer's Fortran code
//! dop853.f (version of 2004, <http://www.unige.ch/~hairer/software.html>; the same tables as
//! in SciPy's `dop853_coefficients.py`); they are constants of the method, checked against the
//! order conditions in the tests below. Indices here are 0-based: k[0] is Hairer's k₁.

// The coefficients are written with the 30 digits they are published with.
#![allow(clippy::excessive_precision)]
// Index loops over several arrays at once read closer to the formulas than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::{Attempt, EmbeddedPair, Tolerances, STAGE_SLOTS};

/// Stages of one step (k₁..k₁₂); k₁₃ = F(t + h, x₁) comes after it, and k₁₄..k₁₆ for the
/// dense output.
const STAGES: usize = 12;
/// All the stages: the step's 12, F at the end, and the dense output's 3.
const EXTENDED: usize = 16;

/// Nodes c_i, i = 1..16.
const C: [f64; EXTENDED] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25e+00,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6e+00,
    0.857142857142857142857142857142e+00,
    1.0,
    1.0,
    0.1e+00,
    0.2e+00,
    0.777777777777777777777777777778e+00,
];

/// The non-zero a_ij of row i as (j, a_ij), 0-based. Row 12 (stage 13, at c = 1) holds the
/// weights b of the 8th-order solution; rows 13-15 are the dense output's stages.
const A: [&[(usize, f64)]; EXTENDED] = [
    &[],
    &[(0, 5.26001519587677318785587544488e-2)],
    &[
        (0, 1.97250569845378994544595329183e-2),
        (1, 5.91751709536136983633785987549e-2),
    ],
    &[
        (0, 2.95875854768068491816892993775e-2),
        (2, 8.87627564304205475450678981324e-2),
    ],
    &[
        (0, 2.41365134159266685502369798665e-1),
        (2, -8.84549479328286085344864962717e-1),
        (3, 9.24834003261792003115737966543e-1),
    ],
    &[
        (0, 3.7037037037037037037037037037e-2),
        (3, 1.70828608729473871279604482173e-1),
        (4, 1.25467687566822425016691814123e-1),
    ],
    &[
        (0, 3.7109375e-2),
        (3, 1.70252211019544039314978060272e-1),
        (4, 6.02165389804559606850219397283e-2),
        (5, -1.7578125e-2),
    ],
    &[
        (0, 3.70920001185047927108779319836e-2),
        (3, 1.70383925712239993810214054705e-1),
        (4, 1.07262030446373284651809199168e-1),
        (5, -1.53194377486244017527936158236e-2),
        (6, 8.27378916381402288758473766002e-3),
    ],
    &[
        (0, 6.24110958716075717114429577812e-1),
        (3, -3.36089262944694129406857109825e0),
        (4, -8.68219346841726006818189891453e-1),
        (5, 2.75920996994467083049415600797e1),
        (6, 2.01540675504778934086186788979e1),
        (7, -4.34898841810699588477366255144e1),
    ],
    &[
        (0, 4.77662536438264365890433908527e-1),
        (3, -2.48811461997166764192642586468e0),
        (4, -5.90290826836842996371446475743e-1),
        (5, 2.12300514481811942347288949897e1),
        (6, 1.52792336328824235832596922938e1),
        (7, -3.32882109689848629194453265587e1),
        (8, -2.03312017085086261358222928593e-2),
    ],
    &[
        (0, -9.3714243008598732571704021658e-1),
        (3, 5.18637242884406370830023853209e0),
        (4, 1.09143734899672957818500254654e0),
        (5, -8.14978701074692612513997267357e0),
        (6, -1.85200656599969598641566180701e1),
        (7, 2.27394870993505042818970056734e1),
        (8, 2.49360555267965238987089396762e0),
        (9, -3.0467644718982195003823669022e0),
    ],
    &[
        (0, 2.27331014751653820792359768449e0),
        (3, -1.05344954667372501984066689879e1),
        (4, -2.00087205822486249909675718444e0),
        (5, -1.79589318631187989172765950534e1),
        (6, 2.79488845294199600508499808837e1),
        (7, -2.85899827713502369474065508674e0),
        (8, -8.87285693353062954433549289258e0),
        (9, 1.23605671757943030647266201528e1),
        (10, 6.43392746015763530355970484046e-1),
    ],
    B,
    &[
        (0, 5.61675022830479523392909219681e-2),
        (6, 2.53500210216624811088794765333e-1),
        (7, -2.46239037470802489917441475441e-1),
        (8, -1.24191423263816360469010140626e-1),
        (9, 1.5329179827876569731206322685e-1),
        (10, 8.20105229563468988491666602057e-3),
        (11, 7.56789766054569976138603589584e-3),
        (12, -8.298e-3),
    ],
    &[
        (0, 3.18346481635021405060768473261e-2),
        (5, 2.83009096723667755288322961402e-2),
        (6, 5.35419883074385676223797384372e-2),
        (7, -5.49237485713909884646569340306e-2),
        (10, -1.08347328697249322858509316994e-4),
        (11, 3.82571090835658412954920192323e-4),
        (12, -3.40465008687404560802977114492e-4),
        (13, 1.41312443674632500278074618366e-1),
    ],
    &[
        (0, -4.28896301583791923408573538692e-1),
        (5, -4.69762141536116384314449447206e0),
        (6, 7.68342119606259904184240953878e0),
        (7, 4.06898981839711007970213554331e0),
        (8, 3.56727187455281109270669543021e-1),
        (12, -1.39902416515901462129418009734e-3),
        (13, 2.9475147891527723389556272149e0),
        (14, -9.15095847217987001081870187138e0),
    ],
];

/// Weights b_i of the 8th-order solution (Hairer's b1, b6..b12).
const B: &[(usize, f64)] = &[
    (0, 5.42937341165687622380535766363e-2),
    (5, 4.45031289275240888144113950566e0),
    (6, 1.89151789931450038304281599044e0),
    (7, -5.8012039600105847814672114227e0),
    (8, 3.1116436695781989440891606237e-1),
    (9, -1.52160949662516078556178806805e-1),
    (10, 2.01365400804030348374776537501e-1),
    (11, 4.47106157277725905176885569043e-2),
];

/// The 3rd-order weights b̂̂ (Hairer's bhh1, bhh2, bhh3, on k₁, k₉, k₁₂).
const BHH: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512e+00),
    (8, 0.733846688281611857341361741547e+00),
    (11, 0.220588235294117647058823529412e-01),
];

/// b minus the 5th-order weights (Hairer's er1, er6..er12).
const E5: &[(usize, f64)] = &[
    (0, 0.1312004499419488073250102996e-01),
    (5, -0.1225156446376204440720569753e+01),
    (6, -0.4957589496572501915214079952e+00),
    (7, 0.1664377182454986536961530415e+01),
    (8, -0.3503288487499736816886487290e+00),
    (9, 0.3341791187130174790297318841e+00),
    (10, 0.8192320648511571246570742613e-01),
    (11, -0.2235530786388629525884427845e-01),
];

/// Dense output: the coefficients of the 4 highest terms of the interpolant (Hairer's d4j,
/// d5j, d6j, d7j), on k₁, k₆..k₁₆.
const D: [&[(usize, f64)]; 4] = [
    &[
        (0, -0.84289382761090128651353491142e+01),
        (5, 0.56671495351937776962531783590e+00),
        (6, -0.30689499459498916912797304727e+01),
        (7, 0.23846676565120698287728149680e+01),
        (8, 0.21170345824450282767155149946e+01),
        (9, -0.87139158377797299206789907490e+00),
        (10, 0.22404374302607882758541771650e+01),
        (11, 0.63157877876946881815570249290e+00),
        (12, -0.88990336451333310820698117400e-01),
        (13, 0.18148505520854727256656404962e+02),
        (14, -0.91946323924783554000451984436e+01),
        (15, -0.44360363875948939664310572000e+01),
    ],
    &[
        (0, 0.10427508642579134603413151009e+02),
        (5, 0.24228349177525818288430175319e+03),
        (6, 0.16520045171727028198505394887e+03),
        (7, -0.37454675472269020279518312152e+03),
        (8, -0.22113666853125306036270938578e+02),
        (9, 0.77334326684722638389603898808e+01),
        (10, -0.30674084731089398182061213626e+02),
        (11, -0.93321305264302278729567221706e+01),
        (12, 0.15697238121770843886131091075e+02),
        (13, -0.31139403219565177677282850411e+02),
        (14, -0.93529243588444783865713862664e+01),
        (15, 0.35816841486394083752465898540e+02),
    ],
    &[
        (0, 0.19985053242002433820987653617e+02),
        (5, -0.38703730874935176555105901742e+03),
        (6, -0.18917813819516756882830838328e+03),
        (7, 0.52780815920542364900561016686e+03),
        (8, -0.11573902539959630126141871134e+02),
        (9, 0.68812326946963000169666922661e+01),
        (10, -0.10006050966910838403183860980e+01),
        (11, 0.77771377980534432092869265740e+00),
        (12, -0.27782057523535084065932004339e+01),
        (13, -0.60196695231264120758267380846e+02),
        (14, 0.84320405506677161018159903784e+02),
        (15, 0.11992291136182789328035130030e+02),
    ],
    &[
        (0, -0.25693933462703749003312586129e+02),
        (5, -0.15418974869023643374053993627e+03),
        (6, -0.23152937917604549567536039109e+03),
        (7, 0.35763911791061412378285349910e+03),
        (8, 0.93405324183624310003907691704e+02),
        (9, -0.37458323136451633156875139351e+02),
        (10, 0.10409964950896230045147246184e+03),
        (11, 0.29840293426660503123344363579e+02),
        (12, -0.43533456590011143754432175058e+02),
        (13, 0.96324553959188282948394950600e+02),
        (14, -0.39177261675615439165231486172e+02),
        (15, -0.14972683625798562581422125276e+03),
    ],
];

/// Step-size control (Hairer's dop853 defaults): safety factor, the bounds of h_new / h, and the
/// exponent 1/8.
const SAFETY: f64 = 0.9;
const SHRINK_MOST: f64 = 1.0 / 3.0;
const GROW_MOST: f64 = 6.0;
const EXPONENT: f64 = 1.0 / 8.0;

/// Scratch space of DOP853, made once per state length.
pub(crate) struct Dop853 {
    /// k₁..k₁₆ (0-based).
    k: [Vec<f64>; EXTENDED],
    tmp: Vec<f64>,
    /// The state at the end of the last attempted step.
    x_new: Vec<f64>,
    /// The 8 coefficient vectors of the dense output of the last accepted step.
    rcont: [Vec<f64>; 8],
}

impl Dop853 {
    /// x + h Σ_j a_ij k_j for row i into `tmp`.
    fn stage_input(&mut self, x: &[f64], h: f64, row: &[(usize, f64)]) {
        for l in 0..x.len() {
            let mut acc = 0.0;
            for &(j, a) in row {
                acc += a * self.k[j][l];
            }
            self.tmp[l] = x[l] + h * acc;
        }
    }

    /// Evaluate stage `i` (k_i = F(t + c_i h, x + h Σ a_ij k_j)).
    fn stage<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
        i: usize,
    ) -> Result<(), E> {
        self.stage_input(x, h, A[i]);
        let (tmp, k) = (&self.tmp, &mut self.k[i]);
        f(t + C[i] * h, tmp, k)
    }
}

impl EmbeddedPair for Dop853 {
    const END_STAGE: usize = STAGES;

    fn new(n: usize) -> Dop853 {
        Dop853 {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            x_new: vec![0.0; n],
            rcont: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    fn k0_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    fn x_new(&self) -> &[f64] {
        &self.x_new
    }

    /// The new state is in `x_new`. On acceptance (error ≤ 1) F(t + h, x₁) is evaluated too
    /// (12 evaluations in all, 11 for a rejected step); [`EmbeddedPair::fsal`] starts the next
    /// step from it, and [`EmbeddedPair::prepare_dense`] comes before [`EmbeddedPair::dense`].
    fn attempt<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> Result<Attempt, E> {
        let s = self;
        let n = x.len();
        for i in 1..STAGES {
            s.stage(f, t, x, h, i)?;
        }
        // x₁ = x + h Σ b_i k_i, and the two error estimates (HNW II.10, eq. (10.16)).
        let (mut err5, mut err3) = (0.0, 0.0);
        for l in 0..n {
            let mut incr = 0.0;
            for &(j, b) in B {
                incr += b * s.k[j][l];
            }
            let mut e5 = 0.0;
            for &(j, e) in E5 {
                e5 += e * s.k[j][l];
            }
            let mut e3 = incr;
            for &(j, bhh) in &BHH {
                e3 -= bhh * s.k[j][l];
            }
            s.x_new[l] = x[l] + h * incr;
            let sc = tol.atol + tol.rtol * x[l].abs().max(s.x_new[l].abs());
            err5 += (e5 / sc) * (e5 / sc);
            err3 += (e3 / sc) * (e3 / sc);
        }
        let deno = err5 + 0.01 * err3;
        let deno = if deno > 0.0 { deno } else { 1.0 };
        let err = h.abs() * err5 * (1.0 / (n as f64 * deno)).sqrt();
        // h_new = h / fac with fac = err^(1/8) / safety within [1/6, 3] (Hairer's fac2, fac1).
        let fac = (err.powf(EXPONENT) / SAFETY).clamp(1.0 / GROW_MOST, 1.0 / SHRINK_MOST);
        if err <= 1.0 {
            let (x_new, k) = (&s.x_new, &mut s.k[STAGES]);
            f(t + h, x_new, k)?;
        }
        Ok(Attempt {
            error: err,
            next_h: (h / fac).min(tol.max_step),
        })
    }

    /// The three more stages of the dense output (3 evaluations) and its coefficients.
    fn prepare_dense<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), E> {
        let s = self;
        for i in STAGES + 1..EXTENDED {
            s.stage(f, t, x, h, i)?;
        }
        for l in 0..x.len() {
            let y0 = x[l];
            let dy = s.x_new[l] - y0;
            let bspl = h * s.k[0][l] - dy;
            s.rcont[0][l] = y0;
            s.rcont[1][l] = dy;
            s.rcont[2][l] = bspl;
            s.rcont[3][l] = dy - h * s.k[STAGES][l] - bspl;
            for (m, row) in D.iter().enumerate() {
                let mut d = 0.0;
                for &(j, c) in *row {
                    d += c * s.k[j][l];
                }
                s.rcont[4 + m][l] = h * d;
            }
        }
        Ok(())
    }

    /// Hairer's CONTD8: nested in θ and 1 - θ.
    fn dense(&self, theta: f64, out: &mut [f64]) {
        let t1 = 1.0 - theta;
        let r = &self.rcont;
        for (l, o) in out.iter_mut().enumerate() {
            let high = r[4][l] + theta * (r[5][l] + t1 * (r[6][l] + theta * r[7][l]));
            *o = r[0][l] + theta * (r[1][l] + t1 * (r[2][l] + theta * (r[3][l] + t1 * high)));
        }
    }

    fn fsal(&mut self) {
        let (first, rest) = self.k.split_at_mut(STAGES);
        first[0].copy_from_slice(&rest[0]);
    }

    fn quadrature(&self, p: &[f64; STAGE_SLOTS]) -> f64 {
        B.iter().map(|&(j, b)| b * p[j]).sum()
    }
}

#[cfg(test)]
mod tests;
