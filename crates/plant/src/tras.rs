//! INTECO Two Rotor Aero-dynamical System (Al-Haddad & Wahid, Eq. 1–12, Table 1).
//!
//! States `[α_h, S_h, I_h ω_h, α_v, S_v, I_v ω_v]`: azimuth angle (rad), azimuth angular
//! momentum, tail-rotor momentum, then the same for the vertical (pitch) plane with the main
//! rotor. Inputs `[u_h, u_v]` normalised to `[-1, 1]` (±24 V on the rig).
//!
//! ```text
//! ω_h = x3/I_h   ω_v = x6/I_v   Ω_h = x2/J_h(α_v)   Ω_v = x5/J_v
//! x1' = Ω_h
//! x2' = l_t F_h(ω_h) cos α_v − k_h Ω_h − a1 Ω_h |ω_h| cos α_v + k_vh u_v cos α_v
//! x3' = u_h − H_h(ω_h)
//! x4' = Ω_v
//! x5' = l_m F_v(ω_v) − k_v Ω_v − a2 Ω_v |ω_v| + G(α_v) − c_g Ω_h² sin α_v cos α_v + k_hv u_h
//! x6' = u_v − H_v(ω_v)
//! ```
//!
//! Readings of the paper, each with its reason in `docs/tras.md` §Deviations (items 1–4, 6):
//! the rotor state is the momentum `I ω`; the friction terms are dissipative; gravity is the
//! INTECO `G(α)`; the main-rotor curve `H_v` is the linear part of Eq. 10
//! ([`EQ10_AS_PRINTED`] keeps the printed one); the coupling terms (`J_h(α_v)`, the `cos α_v`
//! factors, `k_vh`, `k_hv`, `c_g`) are the INTECO model's, and [`TrasCoupling::NONE`] gives the
//! paper's decoupled Eq. 1–10.

use crate::encoders::Encoders;
use crate::linearise::Linearisation;
use crate::model::Plant;
use crate::stops::Stops;

/// Evaluate `c[0] x⁵ + c[1] x⁴ + … + c[5]` (coefficients highest power first, as printed).
fn poly5(c: &[f64; 6], x: f64) -> f64 {
    c.iter().fold(0.0, |acc, &k| acc * x + k)
}

/// Physical parameters (Table 1) and the rotor curves (Eq. 4, 5, 9, 10).
///
/// ```
/// use twinrotor_plant::TrasParams;
///
/// // A robustness sample: every rotor curve 10 % weaker, as a whole.
/// let mut p = twinrotor_rig::papers::inteco_plant();
/// p.scale_physical(|name| if name.starts_with("f_") { 0.9 } else { 1.0 });
/// assert_eq!(p.f_v[4], 0.9 * twinrotor_rig::papers::inteco_plant().f_v[4]);
/// assert_eq!(p.encoders.counts_per_rev, [4096, 4096]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrasParams {
    /// Tail-rotor arm `l_t`, m.
    pub l_t: f64,
    /// Main-rotor arm `l_m`, m.
    pub l_m: f64,
    /// Horizontal friction `k_h`.
    pub k_h: f64,
    /// Vertical friction `k_v`.
    pub k_v: f64,
    /// Moment of inertia about the vertical axis `J_h`, kg·m².
    pub j_h: f64,
    /// Moment of inertia about the horizontal axis `J_v`, kg·m².
    pub j_v: f64,
    /// Tail-rotor inertia `I_h`, kg·m².
    pub i_h: f64,
    /// Main-rotor inertia `I_v`, kg·m².
    pub i_v: f64,
    /// Mechanical constant `a1`.
    pub a1: f64,
    /// Mechanical constant `a2`.
    pub a2: f64,
    /// Tail thrust `F_h(ω)`, Eq. 4 (x⁵ … x⁰).
    pub f_h: [f64; 6],
    /// Tail rotor drive curve `H_h(ω)` (the paper's `u_h(x3)`), Eq. 5.
    pub h_h: [f64; 6],
    /// Main thrust `F_v(ω)`, Eq. 9.
    pub f_v: [f64; 6],
    /// Main rotor drive curve `H_v(ω)`: the linear part of Eq. 10 (see the module docs).
    pub h_v: [f64; 6],
    /// Gravity torque `G(α) = g_cos cos α + g_sin sin α`: `[g_cos, g_sin]`.
    pub gravity: [f64; 2],
    /// Cross-coupling terms.
    pub coupling: TrasCoupling,
    /// The encoders: resolution, direction, power-up angle.
    pub encoders: Encoders,
    /// Per motor: command magnitude below which the rotor does not turn, rig units (the
    /// papers' models: 0).
    pub dead_band: [f64; 2],
    /// Per motor: the time constant of its first-order lag behind the command, s
    /// ([`Motors`](crate::Motors); the papers' models: 0).
    pub motor_lag: [f64; 2],
    /// Thrust of each rotor relative to its curve, `[tail (F_h), main (F_v)]` (1 = nominal;
    /// fault studies: a damaged propeller).
    pub thrust_gain: [f64; 2],
    /// Mechanical stops `[horizontal, vertical]` ([`Stops`]; [`Stops::NONE`] in the paper's
    /// model): applied after each RK4 step to the angles and their momenta (`x2`, `x5`), the
    /// rotors spin on.
    pub stops: Stops,
}

/// Eq. 10 exactly as printed: non-monotone, kept for the record and for its test
/// (`docs/tras.md` §Deviations, item 4).
///
/// ```
/// use twinrotor_plant::tras::EQ10_AS_PRINTED;
///
/// let h = |w: f64| EQ10_AS_PRINTED.iter().fold(0.0, |acc, &c| acc * w + c);
/// // It peaks near 0.322 at ω ≈ 2077 rad/s and falls beyond: a larger u_v has no steady state.
/// assert!((h(2077.0) - 0.322).abs() < 1e-3);
/// assert!(h(3000.0) < h(2077.0));
/// ```
pub const EQ10_AS_PRINTED: [f64; 6] = [
    -1.1e-18, 1.522e-16, -8.796e-12, -1.46e-9, 0.00021664, -0.003139,
];

impl TrasParams {
    /// Multiply each physical parameter by `factor(name)`, called once per parameter in a fixed
    /// order: `l_t, l_m, k_h, k_v, j_h, j_v, i_h, i_v, a1, a2`, the rotor curves `f_h, h_h, f_v,
    /// h_v` (each scaled as a whole, all coefficients by one factor, so that it keeps its
    /// shape), the gravity terms `g_cos, g_sin` and the coupling terms `j_h_fixed, k_vh, k_hv,
    /// c_g` (for robustness studies; the encoders stay).
    pub fn scale_physical(&mut self, mut factor: impl FnMut(&'static str) -> f64) {
        let c = &mut self.coupling;
        let [g_cos, g_sin] = &mut self.gravity;
        for (name, value) in [
            ("l_t", &mut self.l_t),
            ("l_m", &mut self.l_m),
            ("k_h", &mut self.k_h),
            ("k_v", &mut self.k_v),
            ("j_h", &mut self.j_h),
            ("j_v", &mut self.j_v),
            ("i_h", &mut self.i_h),
            ("i_v", &mut self.i_v),
            ("a1", &mut self.a1),
            ("a2", &mut self.a2),
        ] {
            *value *= factor(name);
        }
        for (name, curve) in [
            ("f_h", &mut self.f_h),
            ("h_h", &mut self.h_h),
            ("f_v", &mut self.f_v),
            ("h_v", &mut self.h_v),
        ] {
            let k = factor(name);
            curve.iter_mut().for_each(|v| *v *= k);
        }
        for (name, value) in [
            ("g_cos", g_cos),
            ("g_sin", g_sin),
            ("j_h_fixed", &mut c.j_h_fixed),
            ("k_vh", &mut c.k_vh),
            ("k_hv", &mut c.k_hv),
            ("c_g", &mut c.c_g),
        ] {
            *value *= factor(name);
        }
    }
}

/// The INTECO cross-coupling terms between the two planes.
///
/// ```
/// use twinrotor_plant::{Plant, Tras, TrasCoupling, TrasParams};
///
/// // Without coupling the azimuth does not see the main rotor's command u_v.
/// let plain = Tras::new(TrasParams { coupling: TrasCoupling::NONE, ..twinrotor_rig::papers::inteco_plant() });
/// let x = [0.0, 0.0, 0.0, 0.2, 0.0, 0.0];
/// let f = |p: &Tras, u_v| p.derivative(&x, &[0.0, u_v], &[0.0; 2])[1];
/// assert_eq!(f(&plain, 0.0), f(&plain, 0.8));
/// assert_ne!(f(&twinrotor_rig::papers::inteco_tras(), 0.0), f(&twinrotor_rig::papers::inteco_tras(), 0.8));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrasCoupling {
    /// Whether `J_h` varies with the pitch angle and the horizontal forces carry `cos α_v`.
    pub geometric: bool,
    /// Part of `J_h` that does not scale with `cos² α_v`: `J_h(α) = (J_h − j0) cos² α + j0`.
    pub j_h_fixed: f64,
    /// Main-rotor input reaction on the azimuth `k_vh`.
    pub k_vh: f64,
    /// Tail-rotor input reaction on the pitch `k_hv`.
    pub k_hv: f64,
    /// Centrifugal (gyroscopic) coefficient `c_g`.
    pub c_g: f64,
}

impl TrasCoupling {
    /// No coupling: the paper's decoupled Eq. 1–10.
    pub const NONE: Self = Self {
        geometric: false,
        j_h_fixed: 0.0,
        k_vh: 0.0,
        k_hv: 0.0,
        c_g: 0.0,
    };
}

/// The two planes of the TRAS, each a 3-state single-input subsystem.
///
/// ```
/// use twinrotor_plant::{Tras, TrasPlane, linearise};
///
/// // Eq. 11 as printed and the model's own block: B = [0 0 1]ᵀ, a stable rotor pole (1/s).
/// let (a, b) = TrasPlane::Horizontal.printed();
/// assert_eq!((a[2][2], b), (-5.68, [0.0, 0.0, 1.0]));
/// let lin = linearise(&twinrotor_rig::papers::inteco_tras(), &[0.0; 6], &[0.0; 2]);
/// let (a, b) = TrasPlane::Horizontal.block(&lin);
/// assert!(a[2][2] < 0.0 && (b[2] - 1.0).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrasPlane {
    /// Azimuth: states `x1..x3`, input `u_h`.
    Horizontal,
    /// Pitch: states `x4..x6`, input `u_v`.
    Vertical,
}

impl TrasPlane {
    /// Index of the plane's first state and of its input.
    fn offsets(self) -> (usize, usize) {
        match self {
            Self::Horizontal => (0, 0),
            Self::Vertical => (3, 1),
        }
    }

    /// The plane's own `(A, B)` block of a full linearisation (cross terms dropped: the
    /// decoupled design of the paper).
    pub fn block(self, lin: &Linearisation<6>) -> ([[f64; 3]; 3], [f64; 3]) {
        let (s, k) = self.offsets();
        let a = core::array::from_fn(|i| core::array::from_fn(|j| lin.a[s + i][s + j]));
        let b = core::array::from_fn(|i| lin.b[s + i][k]);
        (a, b)
    }

    /// The matrices printed in the paper: Eq. 11 (horizontal) and Eq. 12 (vertical).
    pub fn printed(self) -> ([[f64; 3]; 3], [f64; 3]) {
        match self {
            Self::Horizontal => (
                [[0.0, 37.27, 0.0], [0.0, -0.22, 0.195], [0.0, 0.0, -5.68]],
                [0.0, 0.0, 1.0],
            ),
            Self::Vertical => (
                [[0.0, 33.27, 0.0], [-0.10, -0.42, 0.25], [0.0, 0.0, -1.42]],
                [0.0, 0.0, 1.0],
            ),
        }
    }
}

/// The TRAS model (Al-Haddad & Wahid Eq. 1–10 with the INTECO coupling).
///
/// ```
/// use twinrotor_plant::{Plant, Tras};
///
/// // Gravity `G(α_v)`, N·m, vanishes below the horizontal: the unpowered beam's rest angle.
/// let tras = twinrotor_rig::papers::inteco_tras();
/// let [g_cos, g_sin] = tras.params.gravity;
/// let rest = (-g_cos / g_sin).atan();
/// assert!(rest < 0.0 && tras.gravity(rest).abs() < 1e-12);
/// assert_eq!(tras.input_limits(), [1.0, 1.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tras {
    /// Its parameters.
    pub params: TrasParams,
}

impl Tras {
    /// A model with the given parameters.
    pub fn new(params: TrasParams) -> Self {
        Self { params }
    }

    /// The same model with the coupling between the planes off: the paper's decoupled
    /// Eq. 1–10.
    pub fn decoupled(self) -> Self {
        Self::new(TrasParams {
            coupling: TrasCoupling::NONE,
            ..self.params
        })
    }

    /// Gravity torque `G(α_v)`.
    pub fn gravity(&self, alpha_v: f64) -> f64 {
        let (sin, cos) = libm::sincos(alpha_v);
        self.gravity_of(sin, cos)
    }

    /// `G` from `sin α_v`, `cos α_v`.
    fn gravity_of(&self, sin_v: f64, cos_v: f64) -> f64 {
        let [gc, gs] = self.params.gravity;
        gc * cos_v + gs * sin_v
    }

    /// Horizontal inertia `J_h(α_v)` (constant `J_h` without geometric coupling).
    pub fn j_h(&self, alpha_v: f64) -> f64 {
        self.j_h_of(libm::cos(alpha_v))
    }

    /// `J_h` from `cos α_v`.
    fn j_h_of(&self, cos_v: f64) -> f64 {
        let p = &self.params;
        if p.coupling.geometric {
            (p.j_h - p.coupling.j_h_fixed) * cos_v * cos_v + p.coupling.j_h_fixed
        } else {
            p.j_h
        }
    }
}

impl Plant<6> for Tras {
    const AXES: [&'static str; 2] = ["horizontal", "vertical"];

    #[inline]
    fn derivative(&self, x: &[f64; 6], u: &[f64; 2], d: &[f64; 2]) -> [f64; 6] {
        let p = &self.params;
        let cp = &p.coupling;
        let [u_h, u_v] = self.actuator(u, d);
        let [_a_h, s_h, m_h, a_v, s_v, m_v] = *x;
        let (w_h, w_v) = (m_h / p.i_h, m_v / p.i_v);
        // One sincos per evaluation: the trigonometry is most of the model's cost.
        let (sin_v, cos_v) = libm::sincos(a_v);
        let om_h = s_h / self.j_h_of(cos_v);
        let om_v = s_v / p.j_v;
        let cos_g = if cp.geometric { cos_v } else { 1.0 };
        let ds_h = p.l_t * p.thrust_gain[0] * poly5(&p.f_h, w_h) * cos_g
            - p.k_h * om_h
            - p.a1 * om_h * w_h.abs() * cos_g
            + cp.k_vh * u_v * cos_g;
        let dm_h = u_h - poly5(&p.h_h, w_h);
        let ds_v =
            p.l_m * p.thrust_gain[1] * poly5(&p.f_v, w_v) - p.k_v * om_v - p.a2 * om_v * w_v.abs()
                + self.gravity_of(sin_v, cos_v)
                - cp.c_g * om_h * om_h * sin_v * cos_v
                + cp.k_hv * u_h;
        let dm_v = u_v - poly5(&p.h_v, w_v);
        [om_h, ds_h, dm_h, om_v, ds_v, dm_v]
    }

    fn stops(&self) -> Stops {
        self.params.stops
    }

    /// The momenta `S_h`, `S_v` carry the rates' signs (`J > 0`): zeroing one stops its axis.
    #[inline]
    fn at_stops(&self, [a_h, s_h, m_h, a_v, s_v, m_v]: [f64; 6]) -> [f64; 6] {
        let ([a_h, a_v], [s_h, s_v]) = self.params.stops.project([a_h, a_v], [s_h, s_v]);
        [a_h, s_h, m_h, a_v, s_v, m_v]
    }

    fn at_rest(&self, [a_h, a_v]: [f64; 2]) -> [f64; 6] {
        [a_h, 0.0, 0.0, a_v, 0.0, 0.0]
    }

    fn angles(&self, x: &[f64; 6]) -> [f64; 2] {
        [x[0], x[3]]
    }

    fn rates(&self, x: &[f64; 6]) -> [f64; 2] {
        [x[1] / self.j_h(x[3]), x[4] / self.params.j_v]
    }

    fn input_limits(&self) -> [f64; 2] {
        [1.0, 1.0]
    }

    fn encoders(&self) -> Encoders {
        self.params.encoders
    }

    fn dead_band(&self) -> [f64; 2] {
        self.params.dead_band
    }

    fn motor_lag(&self) -> [f64; 2] {
        self.params.motor_lag
    }

    fn with_thrust_gain(&self, gain: [f64; 2]) -> Self {
        let mut plant = *self;
        plant.params.thrust_gain = gain;
        plant
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // matrix entries by (row, column) read clearest
mod tests {
    use super::*;
    use crate::{linearise, step_zoh};

    /// `|ours − paper| ≤` half a unit in the paper's last printed digit.
    fn at_printed_precision(ours: f64, paper: f64, decimals: i32) -> bool {
        (ours - paper).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
    }

    /// Decimals printed in Eq. 11 / Eq. 12 for each entry.
    const EQ11_DECIMALS: [[i32; 3]; 3] = [[0, 2, 0], [0, 2, 3], [0, 0, 2]];
    const EQ12_DECIMALS: [[i32; 3]; 3] = [[0, 2, 0], [2, 2, 2], [0, 0, 2]];

    #[test]
    fn horizontal_linearisation_reproduces_eq11() {
        for tras in [
            Tras::new(crate::test_papers::inteco_plant()),
            Tras::new(crate::test_papers::inteco_plant()).decoupled(),
        ] {
            let lin = linearise(&tras, &[0.0; 6], &[0.0; 2]);
            let (a, b) = TrasPlane::Horizontal.block(&lin);
            let (pa, pb) = TrasPlane::Horizontal.printed();
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        at_printed_precision(a[i][j], pa[i][j], EQ11_DECIMALS[i][j]),
                        "A[{i}][{j}] = {} vs Eq. 11 {}",
                        a[i][j],
                        pa[i][j]
                    );
                }
                assert!((b[i] - pb[i]).abs() < 1e-9, "B[{i}] = {}", b[i]);
            }
        }
    }

    #[test]
    fn vertical_linearisation_reproduces_eq12_but_two_entries() {
        let lin = linearise(
            &Tras::new(crate::test_papers::inteco_plant()),
            &[0.0; 6],
            &[0.0; 2],
        );
        let (a, b) = TrasPlane::Vertical.block(&lin);
        let (pa, pb) = TrasPlane::Vertical.printed();
        for i in 0..3 {
            for j in 0..3 {
                if (i, j) == (1, 0) || (i, j) == (2, 2) {
                    continue;
                }
                assert!(
                    at_printed_precision(a[i][j], pa[i][j], EQ12_DECIMALS[i][j]),
                    "A[{i}][{j}] = {} vs Eq. 12 {}",
                    a[i][j],
                    pa[i][j]
                );
            }
            assert!((b[i] - pb[i]).abs() < 1e-9);
        }
        // Eq. 12 is inconsistent with Table 1 in two entries; we pin what Table 1 gives.
        // A21 = dG/dα at 0 = −0.093601 (the paper prints −0.10).
        assert!((a[1][0] - -0.093601).abs() < 1e-7, "A21 = {}", a[1][0]);
        // A33 = −H_v'(0)/I_v = −0.00021664/1.64e-4 = −1.3210 (the paper prints −1.42).
        assert!((a[2][2] - -1.320976).abs() < 1e-5, "A33 = {}", a[2][2]);
    }

    #[test]
    fn eq10_as_printed_is_non_monotone() {
        // Why H_v is the linear part of Eq. 10: the printed polynomial peaks near ω ≈ 2077 at
        // ≈ 0.322, so `x6' = u_v − H_v(ω)` has no equilibrium for u_v above that.
        let (mut best_w, mut best) = (0.0, f64::MIN);
        for i in 0..4000 {
            let w = f64::from(i);
            let h = poly5(&EQ10_AS_PRINTED, w);
            if h > best {
                (best_w, best) = (w, h);
            }
        }
        assert!((best - 0.322).abs() < 0.001, "max {best}");
        assert!((best_w - 2077.0).abs() < 10.0, "at {best_w}");
        assert!(poly5(&EQ10_AS_PRINTED, 3000.0) < best);
    }

    #[test]
    fn scale_physical_reaches_every_parameter() {
        let nominal = crate::test_papers::inteco_plant();
        let mut p = nominal;
        let mut n = 0;
        p.scale_physical(|_| {
            n += 1;
            2.0
        });
        assert_eq!(n, 20);
        // Every physical number doubled, a whole curve by one factor, the encoders kept.
        assert_eq!((p.l_t, p.a2), (2.0 * nominal.l_t, 2.0 * nominal.a2));
        assert_eq!(p.f_v, nominal.f_v.map(|c| 2.0 * c));
        assert_eq!(p.gravity, nominal.gravity.map(|g| 2.0 * g));
        assert_eq!(p.coupling.c_g, 2.0 * nominal.coupling.c_g);
        assert_eq!(p.encoders, nominal.encoders);
        let mut once = nominal;
        once.scale_physical(|name| if name == "h_h" { 0.5 } else { 1.0 });
        assert_eq!(once.h_h, nominal.h_h.map(|c| 0.5 * c));
        assert_eq!(
            TrasParams {
                h_h: nominal.h_h,
                ..once
            },
            nominal
        );
    }

    #[test]
    fn thrust_gain_scales_the_rotor_curve() {
        let x = [0.1, 0.002, 0.01, 0.2, 0.001, 0.05];
        let weak = Tras::new(crate::test_papers::inteco_plant()).with_thrust_gain([1.0, 0.0]);
        let no_main = TrasParams {
            f_v: [0.0; 6],
            ..crate::test_papers::inteco_plant()
        };
        assert_eq!(
            weak.derivative(&x, &[0.3, 0.4], &[0.0; 2]),
            Tras::new(no_main).derivative(&x, &[0.3, 0.4], &[0.0; 2])
        );
    }

    /// `sincos` is bit for bit `(sin, cos)`: the model computes it once per evaluation.
    #[test]
    fn sincos_equals_sin_and_cos() {
        for k in -20_000..20_000 {
            let x = f64::from(k) * 1.37e-3;
            let (s, c) = libm::sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (libm::sin(x).to_bits(), libm::cos(x).to_bits()),
                "{x}"
            );
        }
    }

    #[test]
    fn coupling_switches_off_cleanly() {
        let x = [0.1, 0.002, 0.01, 0.3, 0.001, 0.05];
        let u = [0.4, 0.6];
        let coupled = Tras::new(crate::test_papers::inteco_plant()).derivative(&x, &u, &[0.0; 2]);
        let decoupled = Tras::new(crate::test_papers::inteco_plant())
            .decoupled()
            .derivative(&x, &u, &[0.0; 2]);
        assert_ne!(coupled[1], decoupled[1]);
        assert_ne!(coupled[4], decoupled[4]);
        // Decoupled: the horizontal plane does not see u_v and vice versa.
        let dec_other = Tras::new(crate::test_papers::inteco_plant())
            .decoupled()
            .derivative(&x, &[0.4, -0.6], &[0.0; 2]);
        assert_eq!(decoupled[1], dec_other[1]);
        // ...and the rotors' own equations do not depend on coupling at all.
        assert_eq!(coupled[2], decoupled[2]);
        assert_eq!(coupled[5], decoupled[5]);
    }

    #[test]
    fn beam_falls_to_the_gravity_rest_angle_with_rotors_off() {
        // G(α) = 0 at tan α = −0.050058/0.093601, α ≈ −0.4915 rad: the unpowered beam hangs
        // below the horizontal (the rotors' residual thrust moves the rest angle a little).
        let tras = Tras::new(crate::test_papers::inteco_plant());
        let rest = libm::atan(-0.050058 / 0.093601);
        assert!(tras.gravity(rest).abs() < 1e-12);
        // Integrate 60 s with u = 0: the pitch ends near a rest angle below 0, the state stays finite.
        let mut x = [0.0; 6];
        for _ in 0..6000 {
            x = step_zoh(&tras, &x, &[0.0; 2], &[0.0; 2], 0.01, 1);
        }
        assert!(x.iter().all(|v| v.is_finite()));
        assert!(x[3] < -0.3, "pitch {}", x[3]);
    }
}
