//! Mechanical stops: the ends of an axis' travel, as an inelastic contact.
//!
//! A stop is applied as a projection after each RK4 step ([`crate::step_zoh`]): an angle that
//! left its range is set back to the bound and its rate *into* the stop is set to 0; a rate
//! away from the stop is kept. So
//!
//! - a beam resting on its stop under gravity stays exactly there (the step pushes it in, the
//!   projection puts it back with zero rate), and leaves as soon as the net torque points away
//!   from the stop (the thrust beats gravity);
//! - the contact only ever removes kinetic energy (the impact is perfectly inelastic: no
//!   bounce), it never adds any;
//! - it has no stiffness: no chatter at the control period and no limit on the step size (a
//!   stiff spring-damper contact would need steps far below 1 ms for RK4 to stay stable).
//!
//! A real stop (a rubber bumper) bounces a little; the inelastic one is the limit of a well
//! damped bumper and is all the take-off and landing studies need: when the beam leaves its
//! stop, and that it comes to rest on it.
//!
//! ```
//! use twinrotor_plant::{StopRange, Stops};
//!
//! let pitch = StopRange::new(-0.7, 0.7).unwrap();
//! // Past the lower stop and falling: at the stop, at rest.
//! assert_eq!(pitch.project(-0.71, -0.3), (-0.7, 0.0));
//! // At the stop and rising: the rate away from it is kept.
//! assert_eq!(pitch.project(-0.7, 0.2), (-0.7, 0.2));
//! // Within the range nothing changes.
//! assert_eq!(pitch.project(0.1, -5.0), (0.1, -5.0));
//! // A range needs lo < hi, both finite.
//! assert!(StopRange::new(0.7, -0.7).is_none() && StopRange::new(0.0, f64::INFINITY).is_none());
//! let stops = Stops { range: [Some(pitch), None] };
//! assert_eq!(stops.project([-0.8, 9.0], [-1.0, -1.0]), ([-0.7, 9.0], [0.0, -1.0]));
//! ```

/// The mechanical range `[lo, hi]` of one axis, rad: both finite, `lo < hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopRange {
    lo: f64,
    hi: f64,
}

impl StopRange {
    /// The range `[lo, hi]`, or `None` unless both are finite and `lo < hi`.
    pub fn new(lo: f64, hi: f64) -> Option<Self> {
        (lo.is_finite() && hi.is_finite() && lo < hi).then_some(Self { lo, hi })
    }

    /// The lower stop, rad.
    pub fn lo(self) -> f64 {
        self.lo
    }

    /// The upper stop, rad.
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// `(angle, rate)` after the stops: outside the range, the angle at the bound and a rate
    /// into the stop zeroed. `rate` may be any quantity of the rate's sign (the TRAS's angular
    /// momentum). Within the range, or for a NaN angle, unchanged.
    #[inline]
    pub fn project(self, angle: f64, rate: f64) -> (f64, f64) {
        if angle < self.lo {
            (self.lo, if rate < 0.0 { 0.0 } else { rate })
        } else if angle > self.hi {
            (self.hi, if rate > 0.0 { 0.0 } else { rate })
        } else {
            (angle, rate)
        }
    }
}

/// The stops of both axes, in input order (TRMS `[pitch, yaw]`, TRAS `[horizontal,
/// vertical]`); `None`: the axis turns freely.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stops {
    /// The range of each axis that has stops.
    pub range: [Option<StopRange>; 2],
}

impl Stops {
    /// No stops on either axis: the plant integrates exactly as without this module.
    pub const NONE: Self = Self { range: [None; 2] };

    /// Whether either axis has stops.
    pub fn any(&self) -> bool {
        self.range.iter().any(Option::is_some)
    }

    /// Both axes' `(angles, rates)` after their stops ([`StopRange::project`]).
    #[inline]
    pub fn project(&self, angles: [f64; 2], rates: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let one = |range: Option<StopRange>, angle, rate| match range {
            Some(r) => r.project(angle, rate),
            None => (angle, rate),
        };
        let ([r0, r1], [a0, a1], [w0, w1]) = (self.range, angles, rates);
        let ((a0, w0), (a1, w1)) = (one(r0, a0, w0), one(r1, a1, w1));
        ([a0, a1], [w0, w1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_papers::{inteco_plant, taskin_plant};
    use crate::{Plant, Tras, Trms, TrmsParams, step_zoh};

    /// The Quanser 2-DOF helicopter's pitch travel, roughly ±40°.
    fn pitch_stops() -> Stops {
        Stops {
            range: [StopRange::new(-0.7, 0.7), None],
        }
    }

    fn trms_with(params: TrmsParams) -> Trms {
        Trms::new(TrmsParams {
            stops: pitch_stops(),
            ..params
        })
    }

    /// Pitch energy with the yaw at rest, J: `½ J_pitch θ̇² + m g l sin θ` (gravity's torque
    /// `−m g l cos θ` is `−dV/dθ`).
    fn pitch_energy(p: &TrmsParams, x: &[f64; 4]) -> f64 {
        let [j_pitch, _] = p.inertias(x[0]);
        0.5 * j_pitch * x[2] * x[2] + p.m * p.g * p.l_cm * libm::sin(x[0])
    }

    #[test]
    fn without_stops_or_within_them_the_step_is_plain_rk4_bit_for_bit() {
        let plain = Trms::new(taskin_plant());
        let wide = Trms::new(TrmsParams {
            stops: Stops {
                range: [StopRange::new(-100.0, 100.0), StopRange::new(-100.0, 100.0)],
            },
            ..taskin_plant()
        });
        let (mut a, mut b, mut c) = (
            [0.3, -0.2, 1.0, -2.0],
            [0.3, -0.2, 1.0, -2.0],
            [0.3, -0.2, 1.0, -2.0],
        );
        for k in 0..5000 {
            let u = [20.0 * libm::sin(f64::from(k) * 1e-3), 7.0];
            a = step_zoh(&plain, &a, &u, &[0.0; 2], 1e-3, 2);
            b = step_zoh(&wide, &b, &u, &[0.0; 2], 1e-3, 2);
            for _ in 0..2 {
                c = plain.rk4_step(&c, &u, &[0.0; 2], 5e-4);
            }
        }
        assert_eq!(a.map(f64::to_bits), c.map(f64::to_bits));
        assert_eq!(b.map(f64::to_bits), c.map(f64::to_bits));
    }

    #[test]
    fn beam_resting_on_its_stop_stays_put_for_10_s_at_1_khz() {
        // Powered up on its lower stop: it starts there, at rest.
        let mut params = taskin_plant();
        params.encoders.rest_angle = [-0.7, 0.0];
        let trms = trms_with(params);
        let mut x = trms.rest_state();
        assert_eq!(x, [-0.7, 0.0, 0.0, 0.0]);
        for _ in 0..10_000 {
            x = step_zoh(&trms, &x, &[0.0; 2], &[0.0; 2], 1e-3, 1);
            // Exactly on the stop, exactly at rest: no chatter.
            assert_eq!(x, [-0.7, 0.0, 0.0, 0.0]);
        }
    }

    #[test]
    fn dropped_beam_lands_on_its_stop_without_bouncing_and_stays() {
        // No damping: the fall itself conserves energy, so any gain would be the stop's.
        let p = TrmsParams {
            b_p: 0.0,
            ..taskin_plant()
        };
        let trms = trms_with(p);
        let start = [0.5, 0.0, 0.0, 0.0];
        let e0 = pitch_energy(&p, &start);
        let mut x = start;
        let mut landed = None;
        for k in 0..5000 {
            x = step_zoh(&trms, &x, &[0.0; 2], &[0.0; 2], 1e-3, 1);
            assert!(x[0] <= start[0], "above its release height at {k}: {x:?}");
            // RK4's own energy error over the fall is far below a µJ.
            assert!(pitch_energy(&p, &x) <= e0 + 1e-9, "energy grew at {k}");
            if x[0] == -0.7 && landed.is_none() {
                landed = Some(k);
            }
            if landed.is_some() {
                assert_eq!((x[0], x[2]), (-0.7, 0.0), "left the stop at {k}");
            }
        }
        // Free fall through 1.2 rad takes about 0.3 s; the impact took all the kinetic energy.
        let k = landed.unwrap();
        assert!((200..600).contains(&k), "landed after {k} ms");
        assert!((pitch_energy(&p, &x) - p.m * p.g * p.l_cm * libm::sin(-0.7)).abs() < 1e-12);
    }

    #[test]
    fn lift_off_voltage_is_the_gravity_voltage_at_the_stop() {
        // Without the pitch motor's torque on yaw, the yaw stays at rest and the lift-off is
        // exactly where the thrust equals gravity at the stop: K_pp V = m g l cos θ_s.
        let p = TrmsParams {
            k_yp: 0.0,
            ..taskin_plant()
        };
        let trms = trms_with(p);
        let v_lift = p.m * p.g * p.l_cm * libm::cos(-0.7) / p.k_pp;
        assert_eq!(v_lift, p.gravity_voltage(-0.7));
        // 12.38 V at θ = 0 (the hover voltage) times cos 0.7 = 0.7648.
        assert!((v_lift - 9.470).abs() < 1e-3, "{v_lift} V");
        let rest = [-0.7, 0.0, 0.0, 0.0];
        assert!(trms.derivative(&rest, &[v_lift, 0.0], &[0.0; 2])[2].abs() < 1e-12);
        let run = |v: f64, seconds: u32| {
            let mut x = rest;
            for _ in 0..seconds * 1000 {
                x = step_zoh(&trms, &x, &[v, 0.0], &[0.0; 2], 1e-3, 1);
            }
            x
        };
        // 0.1 % below: on the stop, at rest, after 10 s.
        assert_eq!(run(0.999 * v_lift, 10), rest);
        // 0.1 % above: it leaves, and keeps rising.
        let x = run(1.001 * v_lift, 1);
        assert!(x[0] > -0.7 && x[2] > 0.0, "{x:?}");
    }

    #[test]
    fn full_thrust_lifts_the_coupled_beam_off_and_it_falls_back_when_cut() {
        let trms = trms_with(taskin_plant());
        let mut x = [-0.7, 0.0, 0.0, 0.0];
        for _ in 0..300 {
            x = step_zoh(&trms, &x, &[24.0, 0.0], &[0.0; 2], 1e-3, 1);
        }
        assert!(x[0] > -0.6, "{x:?}");
        for _ in 0..5000 {
            x = step_zoh(&trms, &x, &[0.0, 0.0], &[0.0; 2], 1e-3, 1);
        }
        assert_eq!((x[0], x[2]), (-0.7, 0.0));
    }

    #[test]
    fn tras_beam_lifts_off_its_stop_when_the_main_thrust_beats_gravity() {
        // Decoupled, so the vertical plane sees only its own rotor: at rest on the stop at
        // α_s the beam leaves when l_m F_v(ω) + G(α_s) > 0, with the rotor's steady speed
        // H_v(ω) = u_v (H_v linear: ω = (u_v − h0) / h1).
        let lo = -0.3;
        let params = crate::TrasParams {
            stops: Stops {
                range: [None, StopRange::new(lo, 1.0)],
            },
            ..inteco_plant()
        };
        let mut tras = Tras::new(params).decoupled();
        tras.params.encoders.rest_angle = [0.0, lo];
        let p = tras.params;
        let omega = |u_v: f64| (u_v - p.h_v[5]) / p.h_v[4];
        let f_v = |w: f64| p.f_v.iter().fold(0.0, |acc, &c| acc * w + c);
        let net = |u_v: f64| p.l_m * f_v(omega(u_v)) + tras.gravity(lo);
        // Gravity holds the beam on the stop (its equilibrium is at −0.49 rad, below).
        assert!(tras.gravity(lo) < 0.0);
        let (mut a, mut b) = (0.0, 1.0);
        assert!(net(a) < 0.0 && net(b) > 0.0);
        for _ in 0..100 {
            let mid = 0.5 * (a + b);
            if net(mid) < 0.0 { a = mid } else { b = mid }
        }
        let u_lift = a;
        assert_eq!(tras.rest_state(), [0.0, 0.0, 0.0, lo, 0.0, 0.0]);
        let run = |u_v: f64| {
            let mut x = tras.rest_state();
            for _ in 0..6000 {
                x = step_zoh(&tras, &x, &[0.0, u_v], &[0.0; 2], 0.01, 1);
            }
            x
        };
        // 2 % below, after 60 s (the rotor long at its speed): on the stop, at rest; the rotor
        // spins on.
        let x = run(0.98 * u_lift);
        assert_eq!((x[3], x[4]), (lo, 0.0));
        assert!((x[5] / p.i_v - omega(0.98 * u_lift)).abs() < 1e-6);
        // 2 % above: it has left.
        assert!(run(1.02 * u_lift)[3] > lo);
    }

    #[test]
    fn tras_stop_zeroes_the_momentum_into_it_and_keeps_the_rotors() {
        let tras = Tras::new(crate::TrasParams {
            stops: Stops {
                range: [StopRange::new(-3.0, 3.0), StopRange::new(-0.3, 1.0)],
            },
            ..inteco_plant()
        });
        let x = [3.1, 0.2, 0.01, -0.4, -0.05, 0.07];
        assert_eq!(tras.at_stops(x), [3.0, 0.0, 0.01, -0.3, 0.0, 0.07]);
        let away = [3.1, -0.2, 0.01, -0.4, 0.05, 0.07];
        assert_eq!(tras.at_stops(away), [3.0, -0.2, 0.01, -0.3, 0.05, 0.07]);
        assert!(tras.stops().any() && !Stops::NONE.any());
    }
}
