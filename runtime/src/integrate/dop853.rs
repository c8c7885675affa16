//! DOP853: the explicit Runge-Kutta pair of order 8(5,3) of Dormand and Prince with its
//! 7th-order continuous extension.
//!
//! Coefficients: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I:
//! Nonstiff Problems*, 2nd ed., Springer 1993, Section II.10, as tabulated in Hairer's Fortran code
//! `dop853.f` (version of 2004, subroutines DOP853/DP86CO and CONTD8). The error estimate combines
//! the 5th- and 3rd-order embedded solutions as in `dop853.f`:
//! err = |h| |e5|^2 / sqrt(n (|e5|^2 + 0.01 |e3|^2)).

// The tables keep the digits exactly as published in dop853.f.
#![allow(clippy::excessive_precision)]

use super::error::RhsError;
use super::method::{DenseOutput, Method, Rhs, Trial};
use super::tolerance::Tolerances;
use nalgebra::SVector;

/// Number of stages of the basic step (the 13th, f(t+h, y_new), is first-same-as-last).
const STAGES: usize = 12;
/// Stages including the three extra ones of the continuous extension.
const STAGES_DENSE: usize = 16;

/// Nodes c_i (`dop853.f`: C2..C16).
const C: [f64; STAGES_DENSE] = [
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

/// Stage coefficients a_ij (`dop853.f`: A21..A1615); row 12 holds the weights b_i of the
/// 8th-order solution.
const A: [[f64; STAGES_DENSE]; STAGES_DENSE] = {
    let mut a = [[0.0; STAGES_DENSE]; STAGES_DENSE];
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
    // Row 12: the weights b_i (`dop853.f`: B1..B12).
    a[12][0] = 5.42937341165687622380535766363e-2;
    a[12][5] = 4.45031289275240888144113950566;
    a[12][6] = 1.89151789931450038304281599044;
    a[12][7] = -5.8012039600105847814672114227;
    a[12][8] = 3.1116436695781989440891606237e-1;
    a[12][9] = -1.52160949662516078556178806805e-1;
    a[12][10] = 2.01365400804030348374776537501e-1;
    a[12][11] = 4.47106157277725905176885569043e-2;
    // Rows 13..15: the extra stages of the continuous extension (A141..A1615).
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

/// Weights of the 3rd-order embedded solution subtracted from b (`dop853.f`: BHH1..BHH3),
/// applied to stages 1, 9 and 12.
const BHH: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];

/// Coefficients of the 5th-order error estimate (`dop853.f`: ER1, ER6..ER12).
const ER: [(usize, f64); 8] = [
    (0, 0.1312004499419488073250102996e-01),
    (5, -0.1225156446376204440720569753e+01),
    (6, -0.4957589496572501915214079952),
    (7, 0.1664377182454986536961530415e+01),
    (8, -0.3503288487499736816886487290),
    (9, 0.3341791187130174790297318841),
    (10, 0.8192320648511571246570742613e-01),
    (11, -0.2235530786388629525884427845e-01),
];

/// Coefficients of the continuous extension (`dop853.f`: D41..D716), rows for the
/// polynomial coefficients 5..8, columns for stages 1..16.
const D: [[f64; STAGES_DENSE]; 4] = {
    let mut d = [[0.0; STAGES_DENSE]; 4];
    d[0][0] = -0.84289382761090128651353491142e+01;
    d[0][5] = 0.56671495351937776962531783590;
    d[0][6] = -0.30689499459498916912797304727e+01;
    d[0][7] = 0.23846676565120698287728149680e+01;
    d[0][8] = 0.21170345824450282767155149946e+01;
    d[0][9] = -0.87139158377797299206789907490;
    d[0][10] = 0.22404374302607882758541771650e+01;
    d[0][11] = 0.63157877876946881815570249290;
    d[0][12] = -0.88990336451333310820698117400e-01;
    d[0][13] = 0.18148505520854727256656404962e+02;
    d[0][14] = -0.91946323924783554000451984436e+01;
    d[0][15] = -0.44360363875948939664310572000e+01;
    d[1][0] = 0.10427508642579134603413151009e+02;
    d[1][5] = 0.24228349177525818288430175319e+03;
    d[1][6] = 0.16520045171727028198505394887e+03;
    d[1][7] = -0.37454675472269020279518312152e+03;
    d[1][8] = -0.22113666853125306036270938578e+02;
    d[1][9] = 0.77334326684722638389603898808e+01;
    d[1][10] = -0.30674084731089398182061213626e+02;
    d[1][11] = -0.93321305264302278729567221706e+01;
    d[1][12] = 0.15697238121770843886131091075e+02;
    d[1][13] = -0.31139403219565177677282850411e+02;
    d[1][14] = -0.93529243588444783865713862664e+01;
    d[1][15] = 0.35816841486394083752465898540e+02;
    d[2][0] = 0.19985053242002433820987653617e+02;
    d[2][5] = -0.38703730874935176555105901742e+03;
    d[2][6] = -0.18917813819516756882830838328e+03;
    d[2][7] = 0.52780815920542364900561016686e+03;
    d[2][8] = -0.11573902539959630126141871134e+02;
    d[2][9] = 0.68812326946963000169666922661e+01;
    d[2][10] = -0.10006050966910838403183860980e+01;
    d[2][11] = 0.77771377980534432092869265740;
    d[2][12] = -0.27782057523535084065932004339e+01;
    d[2][13] = -0.60196695231264120758267380846e+02;
    d[2][14] = 0.84320405506677161018159903784e+02;
    d[2][15] = 0.11992291136182789328035130030e+02;
    d[3][0] = -0.25693933462703749003312586129e+02;
    d[3][5] = -0.15418974869023643374053993627e+03;
    d[3][6] = -0.23152937917604549567536039109e+03;
    d[3][7] = 0.35763911791061412378285349910e+03;
    d[3][8] = 0.93405324183624310003907691704e+02;
    d[3][9] = -0.37458323136451633156875139351e+02;
    d[3][10] = 0.10409964950896230045147246184e+03;
    d[3][11] = 0.29840293426660503123344363579e+02;
    d[3][12] = -0.43533456590011143754432175058e+02;
    d[3][13] = 0.96324553959188282948394950600e+02;
    d[3][14] = -0.39177261675615439165231486172e+02;
    d[3][15] = -0.14972683625798562581422125276e+03;
    d
};

/// The DOP853 pair; holds its 16 stage vectors and the stage state so stepping allocates and
/// copies nothing: the right-hand side writes each stage's derivative into its slot.
#[derive(Clone)]
pub struct Dop853<const N: usize> {
    k: [SVector<f64, N>; STAGES_DENSE],
    /// The state at which the next stage is evaluated.
    y_stage: SVector<f64, N>,
}

impl<const N: usize> Default for Dop853<N> {
    fn default() -> Self {
        Self {
            k: [SVector::zeros(); STAGES_DENSE],
            y_stage: SVector::zeros(),
        }
    }
}

/// y + h sum_{j < S} a_Sj k_j into `out` (the sum in stage order, then scaled by h and added to
/// y, as `dop853.f` forms it). With the stage a constant the sum over j unrolls, its zero
/// coefficients drop out, and the loop over the components vectorises with the partial sums in
/// registers.
#[inline(always)]
fn stage_state<const S: usize, const N: usize>(
    k: &[SVector<f64, N>; STAGES_DENSE],
    y: &SVector<f64, N>,
    h: f64,
    out: &mut SVector<f64, N>,
) {
    for i in 0..N {
        let mut acc = 0.0;
        for (j, &a) in A[S][..S].iter().enumerate() {
            if a != 0.0 {
                acc += a * k[j][i];
            }
        }
        out[i] = y[i] + acc * h;
    }
}

impl<const N: usize> Dop853<N> {
    /// Stage `S`: k_S = f(t + c_S h, y + h sum_{j < S} a_Sj k_j).
    #[inline(always)]
    fn stage<const S: usize, R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> Result<(), RhsError> {
        stage_state::<S, N>(&self.k, y, h, &mut self.y_stage);
        rhs.eval(t + C[S] * h, &self.y_stage, &mut self.k[S])
    }
}

/// The 7th-order continuous extension of one DOP853 step (`dop853.f`: CONTD8).
#[derive(Debug, Clone)]
pub struct Dop853Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [SVector<f64, N>; 8],
}

impl<const N: usize> DenseOutput<N> for Dop853Dense<N> {
    fn t_start(&self) -> f64 {
        self.t0
    }
    fn t_end(&self) -> f64 {
        self.t0 + self.h
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        let par = r[4] + (r[5] + (r[6] + r[7] * s) * s1) * s;
        r[0] + (r[1] + (r[2] + (r[3] + par * s1) * s) * s1) * s
    }
}

impl<const N: usize> Method<N> for Dop853<N> {
    type Dense = Dop853Dense<N>;
    const ERROR_EXPONENT: f64 = 1.0 / 8.0;
    const BETA: f64 = 0.0;
    const FAC_MIN: f64 = 0.333;
    const FAC_MAX: f64 = 6.0;
    const ORDER: i32 = 8;

    fn trial<R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        tol: &Tolerances<N>,
    ) -> Result<Trial<N>, RhsError> {
        self.k[0] = *f0;
        self.stage::<1, R>(rhs, t, y, h)?;
        self.stage::<2, R>(rhs, t, y, h)?;
        self.stage::<3, R>(rhs, t, y, h)?;
        self.stage::<4, R>(rhs, t, y, h)?;
        self.stage::<5, R>(rhs, t, y, h)?;
        self.stage::<6, R>(rhs, t, y, h)?;
        self.stage::<7, R>(rhs, t, y, h)?;
        self.stage::<8, R>(rhs, t, y, h)?;
        self.stage::<9, R>(rhs, t, y, h)?;
        self.stage::<10, R>(rhs, t, y, h)?;
        self.stage::<11, R>(rhs, t, y, h)?;
        // Row STAGES of A holds the weights: this "stage" is y_new and f(t + h, y_new).
        self.stage::<STAGES, R>(rhs, t, y, h)?;
        let (y_new, f_new) = (self.y_stage, self.k[STAGES]);

        // The two error estimates, component-wise: e3 = (y_new - y)/h - sum BHH_j k_j and
        // e5 = sum ER_j k_j, each summed in coefficient order.
        let mut e3 = [0.0; N];
        let mut e5 = [0.0; N];
        for i in 0..N {
            e3[i] = (y_new[i] - y[i]) / h;
        }
        for &(j, b) in &BHH {
            let k = self.k[j].as_slice();
            for i in 0..N {
                e3[i] -= b * k[i];
            }
        }
        for &(j, e) in &ER {
            let k = self.k[j].as_slice();
            for i in 0..N {
                e5[i] += e * k[i];
            }
        }
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..N {
            let sk = tol.weight(i, y[i], y_new[i]);
            err3 += (e3[i] / sk).powi(2);
            err5 += (e5[i] / sk).powi(2);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err5 * (1.0 / (N as f64 * deno)).sqrt();
        Ok(Trial { y_new, f_new, err })
    }

    fn dense<R: Rhs<N>>(
        &mut self,
        rhs: &mut R,
        t: f64,
        y: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        y_new: &SVector<f64, N>,
        f_new: &SVector<f64, N>,
    ) -> Result<Dop853Dense<N>, RhsError> {
        self.k[0] = *f0;
        self.k[STAGES] = *f_new;
        self.stage::<13, R>(rhs, t, y, h)?;
        self.stage::<14, R>(rhs, t, y, h)?;
        self.stage::<15, R>(rhs, t, y, h)?;
        let dy = y_new - y;
        let bspl = f0 * h - dy;
        let r3 = dy - f_new * h - bspl;
        let mut r = [*y, dy, bspl, r3, dy, dy, dy, dy];
        for (row, coeffs) in D.iter().enumerate() {
            let mut acc = SVector::<f64, N>::zeros();
            for (j, &d) in coeffs.iter().enumerate() {
                if d != 0.0 {
                    acc.axpy(d, &self.k[j], 1.0);
                }
            }
            r[4 + row] = acc * h;
        }
        Ok(Dop853Dense { t0: t, h, r })
    }
}
