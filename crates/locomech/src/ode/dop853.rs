//! The Dormand–Prince 8(5,3) stepper with its 7th-order continuous extension (Hairer, Nørsett
//! & Wanner, *Solving ODEs I*, §II.10), on fixed-size states.
//!
//! The three extra stages of the dense output are computed only for steps where an observer
//! asks for an interpolated state.

// Indexing cannot panic here: stage and dense-output arrays are indexed by loop counters below their fixed sizes.
#![allow(clippy::indexing_slicing)]
// The coefficients are quoted with the digits Hairer publishes.
#![allow(clippy::excessive_precision)]
// Stage arithmetic indexes several arrays with one index.
#![allow(clippy::needless_range_loop)]

use super::OdeSystem;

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

const B: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566,
    1.89151789931450038304281599044,
    -5.8012039600105847814672114227,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

const BHH: [f64; 3] = [
    0.244094488188976377952755905512,
    0.733846688281611857341361741547,
    0.220588235294117647058823529412e-01,
];

const ER: [f64; 12] = [
    0.1312004499419488073250102996e-01,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
];

/// `A[i][j]` for stages `i = 1..16` (row 12 is unused: stage 13 is `f(t + h, y_new)`).
const A: [[f64; 15]; 16] = {
    let mut a = [[0.0; 15]; 16];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;
    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a[13][0] = 5.61675022830479523392909219681e-2;
    a[13][6] = 2.53500210216624811088794765333e-1;
    a[13][7] = -2.46239037470802489917441475441e-1;
    a[13][8] = -1.24191423263816360469010140626e-1;
    a[13][9] = 1.5329179827876569731206322685e-1;
    a[13][10] = 8.20105229563468988491666602057e-3;
    a[13][11] = 7.56789766054569976138603589584e-3;
    a[13][12] = -8.298e-3;
    a[14][0] = 3.18346481635021405060768473261e-2;
    a[14][5] = 2.83009096723667755288322961402e-2;
    a[14][6] = 5.35419883074385676223797384372e-2;
    a[14][7] = -5.49237485713909884646569340306e-2;
    a[14][10] = -1.08347328697249322858509316994e-4;
    a[14][11] = 3.82571090835658412954920192323e-4;
    a[14][12] = -3.40465008687404560802977114492e-4;
    a[14][13] = 1.41312443674632500278074618366e-1;
    a[15][0] = -4.28896301583791923408573538692e-1;
    a[15][5] = -4.69762141536116384314449447206;
    a[15][6] = 7.68342119606259904184240953878;
    a[15][7] = 4.06898981839711007970213554331;
    a[15][8] = 3.56727187455281109270669543021e-1;
    a[15][12] = -1.39902416515901462129418009734e-3;
    a[15][13] = 2.9475147891527723389556272149;
    a[15][14] = -9.15095847217987001081870187138;
    a
};

/// Dense-output coefficients `D[r][j]`, `r = 4..7`, over stages `j = 0..16`.
const D: [[f64; 16]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.0,
        0.0,
        0.0,
        0.0,
        0.56671495351937776962531783590,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];

/// The outcome of one step attempt.
pub(crate) enum Attempt<E> {
    Accepted,
    Rejected,
    Failed(StepFailure<E>),
}

pub(crate) enum StepFailure<E> {
    System(f64, E),
    NonFinite(f64),
    StepSizeTooSmall(f64),
}

/// Tolerances and step limits of a [`Dop853`] run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings<const N: usize> {
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: [f64; N],
    pub h_max: f64,
    /// A fixed step size (error control off).
    pub fixed: Option<f64>,
}

/// DOP853 state for a system of dimension `N`.
pub(crate) struct Dop853<const N: usize> {
    pub t: f64,
    pub y: [f64; N],
    pub t_old: f64,
    pub y_old: [f64; N],
    h: f64,
    h_last: f64,
    f: [f64; N],
    k: [[f64; N]; 16],
    cont: Option<[[f64; N]; 8]>,
    rtol: f64,
    atol: [f64; N],
    h_max: f64,
    fixed: bool,
    facold: f64,
    rejected_last: bool,
    pub evals: usize,
}

fn axpy<const N: usize>(y: &[f64; N], h: f64, coef: &[f64], k: &[[f64; N]; 16]) -> [f64; N] {
    let mut out = *y;
    for (j, &c) in coef.iter().enumerate() {
        if c != 0.0 {
            let hc = h * c;
            for i in 0..N {
                out[i] += hc * k[j][i];
            }
        }
    }
    out
}

impl<const N: usize> Dop853<N> {
    /// Starts at `(t0, y0)` heading for `t1`; `h0 = None` picks the initial step.
    pub fn new<S: OdeSystem<N>>(
        sys: &S,
        t0: f64,
        y0: [f64; N],
        t1: f64,
        settings: Settings<N>,
    ) -> Result<Self, StepFailure<S::Error>> {
        let Settings {
            rtol,
            atol,
            h_max,
            fixed,
        } = settings;
        let mut f = [0.0; N];
        sys.rhs(t0, &y0, &mut f).map_err(|e| StepFailure::System(t0, e))?;
        if f.iter().any(|v| !v.is_finite()) {
            return Err(StepFailure::NonFinite(t0));
        }
        let mut s = Self {
            t: t0,
            y: y0,
            t_old: t0,
            y_old: y0,
            h: 0.0,
            h_last: 0.0,
            f,
            k: [[0.0; N]; 16],
            cont: None,
            rtol,
            atol,
            h_max,
            fixed: fixed.is_some(),
            facold: 1e-4,
            rejected_last: false,
            evals: 1,
        };
        s.h = match fixed {
            Some(h) => h,
            None => s.initial_step(sys, t1)?,
        };
        Ok(s)
    }

    /// Hairer's starting step, made invariant under rescaling time: the derivative estimates
    /// are measured in units of the problem's own time scale `τ = ‖y‖ / ‖f‖`.
    fn initial_step<S: OdeSystem<N>>(&mut self, sys: &S, t1: f64) -> Result<f64, StepFailure<S::Error>> {
        let span = t1 - self.t;
        let sk = |i: usize, v: f64| self.atol[i] + self.rtol * v.abs();
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..N {
            let s = sk(i, self.y[i]);
            dnf += (self.f[i] / s).powi(2);
            dny += (self.y[i] / s).powi(2);
        }
        let fallback = (1e-6 * span).min(self.h_max);
        if !(dnf > 1e-10 && dny > 1e-10 && dnf.is_finite() && dny.is_finite()) {
            return Ok(fallback);
        }
        let tau = (dny / dnf).sqrt();
        let h = (0.01 * tau).min(self.h_max).min(span);
        let mut y1 = self.y;
        for i in 0..N {
            y1[i] += h * self.f[i];
        }
        let mut f1 = [0.0; N];
        sys.rhs(self.t + h, &y1, &mut f1)
            .map_err(|e| StepFailure::System(self.t + h, e))?;
        self.evals += 1;
        let mut der2 = 0.0;
        for i in 0..N {
            der2 += ((f1[i] - self.f[i]) / sk(i, self.y[i])).powi(2);
        }
        // second and first derivative sizes in units of τ
        let d2 = der2.sqrt() / h * tau * tau;
        let d1 = dnf.sqrt() * tau;
        let d12 = d2.abs().max(d1);
        let h1 = if d12 <= 1e-15 {
            (h * 1e-3).max(1e-6 * tau)
        } else {
            tau * (0.01 / d12).powf(1.0 / 8.0)
        };
        let h = (100.0 * h).min(h1).min(self.h_max);
        if h.is_finite() && h > 0.0 { Ok(h) } else { Ok(fallback) }
    }

    /// The step size the next attempt will use.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Sets the next step size (clipped to the largest step).
    pub fn set_h(&mut self, h: f64) {
        self.h = h.min(self.h_max);
    }

    /// One step attempt of size `h()`.
    pub fn attempt<S: OdeSystem<N>>(&mut self, sys: &S) -> Attempt<S::Error> {
        let h = self.h;
        if h.is_nan() || h <= 0.0 || h <= 10.0 * f64::EPSILON * self.t.abs() {
            return Attempt::Failed(StepFailure::StepSizeTooSmall(self.t));
        }
        self.k[0] = self.f;
        for i in 1..12 {
            let yi = axpy(&self.y, h, &A[i][..i], &self.k);
            let ti = self.t + C[i] * h;
            let mut ki = [0.0; N];
            if let Err(e) = sys.rhs(ti, &yi, &mut ki) {
                return Attempt::Failed(StepFailure::System(ti, e));
            }
            self.k[i] = ki;
        }
        self.evals += 11;
        let mut incr = [0.0; N];
        for (j, &b) in B.iter().enumerate() {
            if b != 0.0 {
                for i in 0..N {
                    incr[i] += b * self.k[j][i];
                }
            }
        }
        let mut y_new = self.y;
        for i in 0..N {
            y_new[i] += h * incr[i];
        }
        if y_new.iter().any(|v| !v.is_finite()) {
            if self.fixed {
                return Attempt::Failed(StepFailure::NonFinite(self.t));
            }
            self.h *= 0.25;
            self.rejected_last = true;
            return Attempt::Rejected;
        }
        let accept = if self.fixed {
            true
        } else {
            let (mut err, mut err2) = (0.0, 0.0);
            for i in 0..N {
                let sk = self.atol[i] + self.rtol * self.y[i].abs().max(y_new[i].abs());
                let e2 = incr[i] - BHH[0] * self.k[0][i] - BHH[1] * self.k[8][i] - BHH[2] * self.k[11][i];
                err2 += (e2 / sk).powi(2);
                let mut e = 0.0;
                for (j, &c) in ER.iter().enumerate() {
                    e += c * self.k[j][i];
                }
                err += (e / sk).powi(2);
            }
            let mut deno = err + 0.01 * err2;
            if deno <= 0.0 {
                deno = 1.0;
            }
            let err = h * err * (1.0 / (N as f64 * deno)).sqrt();
            let fac11 = err.sqrt().sqrt().sqrt();
            // safety 0.9, step ratio clamped to [0.2, 10] (the bounds SciPy uses)
            let fac = (fac11 / 0.9).clamp(0.1, 5.0);
            if err <= 1.0 {
                self.facold = err.max(1e-4);
                let mut h_new = h / fac;
                if self.rejected_last {
                    h_new = h_new.min(h);
                }
                self.h = h_new.min(self.h_max);
                self.rejected_last = false;
                true
            } else {
                self.h = h / (fac11 / 0.9).min(5.0);
                self.rejected_last = true;
                false
            }
        };
        if !accept {
            return Attempt::Rejected;
        }
        let t_new = self.t + h;
        let mut f_new = [0.0; N];
        if let Err(e) = sys.rhs(t_new, &y_new, &mut f_new) {
            return Attempt::Failed(StepFailure::System(t_new, e));
        }
        self.evals += 1;
        if f_new.iter().any(|v| !v.is_finite()) {
            return Attempt::Failed(StepFailure::NonFinite(t_new));
        }
        self.k[12] = f_new;
        self.t_old = self.t;
        self.y_old = self.y;
        self.h_last = h;
        self.t = t_new;
        self.y = y_new;
        self.f = f_new;
        self.cont = None;
        Attempt::Accepted
    }

    /// Replaces the current state (after a projection) and re-evaluates its derivative.
    pub fn restart<S: OdeSystem<N>>(&mut self, sys: &S, y: [f64; N]) -> Result<(), StepFailure<S::Error>> {
        let mut f = [0.0; N];
        sys.rhs(self.t, &y, &mut f)
            .map_err(|e| StepFailure::System(self.t, e))?;
        self.evals += 1;
        if f.iter().any(|v| !v.is_finite()) {
            return Err(StepFailure::NonFinite(self.t));
        }
        // The finished step's dense output was consumed before the projection; the next step
        // starts from the projected state.
        self.y = y;
        self.cont = None;
        self.f = f;
        Ok(())
    }

    /// The 7th-order interpolant of the last accepted step at `t_old ≤ s ≤ t`.
    pub fn dense<S: OdeSystem<N>>(&mut self, sys: &S, s: f64) -> Result<[f64; N], StepFailure<S::Error>> {
        if self.cont.is_none() {
            self.prepare_dense(sys)?;
        }
        let cont = self.cont.as_ref().expect("prepared above");
        let th = (s - self.t_old) / self.h_last;
        let th1 = 1.0 - th;
        let mut out = [0.0; N];
        for i in 0..N {
            let conpar = cont[4][i] + th * (cont[5][i] + th1 * (cont[6][i] + th * cont[7][i]));
            out[i] = cont[0][i] + th * (cont[1][i] + th1 * (cont[2][i] + th * (cont[3][i] + th1 * conpar)));
        }
        Ok(out)
    }

    fn prepare_dense<S: OdeSystem<N>>(&mut self, sys: &S) -> Result<(), StepFailure<S::Error>> {
        let h = self.h_last;
        let (t0, y0) = (self.t_old, self.y_old);
        for i in 13..16 {
            let yi = axpy(&y0, h, &A[i][..i], &self.k);
            let ti = t0 + C[i] * h;
            let mut ki = [0.0; N];
            sys.rhs(ti, &yi, &mut ki).map_err(|e| StepFailure::System(ti, e))?;
            self.k[i] = ki;
        }
        self.evals += 3;
        let mut cont = [[0.0; N]; 8];
        for i in 0..N {
            let ydiff = self.y[i] - y0[i];
            let bspl = h * self.k[0][i] - ydiff;
            cont[0][i] = y0[i];
            cont[1][i] = ydiff;
            cont[2][i] = bspl;
            cont[3][i] = ydiff - h * self.k[12][i] - bspl;
        }
        for (r, d) in D.iter().enumerate() {
            for i in 0..N {
                let mut acc = 0.0;
                for (j, &c) in d.iter().enumerate() {
                    if c != 0.0 {
                        acc += c * self.k[j][i];
                    }
                }
                cont[4 + r][i] = h * acc;
            }
        }
        self.cont = Some(cont);
        Ok(())
    }
}
