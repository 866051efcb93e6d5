//! Which motors and encoders are the other way round: the sign evidence of every pulse, solved
//! together.
//!
//! Four unknowns, each `+1` (as the rig file says) or `−1` (the other way): the two motors'
//! wiring `m₀, m₁` and the two encoders' directions `e₀, e₁`. Each pulse's motion of an axis
//! `j` is predicted for every wiring of the motors; the wirings whose prediction, times some
//! scale, explains the motion best are allowed, each with the encoder sign `eⱼ` its scale has.
//! That one rule covers every case: on an axis without gravity the two wirings of the pulsed
//! motor predict mirror images, so the pair (`mᵢ = +1, eⱼ = +1`) is as good as (`−1, −1`):
//! only the product is known; gravity (or a stop) breaks the mirror on its axis (the beam lifts
//! one way, falls or stays on its stop the other), so the factors are known alone. Each of the
//! 16 assignments is scored by the number of pieces of evidence that allow it; the best ones
//! are the answer. Where several are best (a TRAS whose beam hangs free: all four the other way
//! round looks like none), the one closest to the rig file is reported and the others are kept,
//! so that the report can say what cannot be told apart.

/// A sign unknown: a motor's wiring or an encoder's direction, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// Motor `i`'s wiring.
    Motor(usize),
    /// Encoder (axis) `j`'s direction.
    Encoder(usize),
}

impl Unknown {
    /// Its index in an [`Assignment`].
    pub fn slot(self) -> usize {
        match self {
            Self::Motor(i) => i.min(1),
            Self::Encoder(j) => 2 + j.min(1),
        }
    }
}

/// An assignment: `[m₀, m₁, e₀, e₁]`, each `±1`.
pub type Assignment = [f64; 4];

/// What one motor's pulses said about one axis: the motor wirings `[m₀, m₁]` that explain its
/// motion, each with the sign of encoder `axis` it needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Evidence {
    /// The axis.
    pub axis: usize,
    /// The allowed `([m₀, m₁], eₐₓᵢₛ)`.
    pub allowed: Vec<([f64; 2], f64)>,
}

impl Evidence {
    fn admits(&self, a: &Assignment) -> bool {
        self.allowed
            .iter()
            .any(|(m, e)| a[0] == m[0] && a[1] == m[1] && a[2 + self.axis] == *e)
    }

    /// The unknowns it says something about: flipping one of them alone turns an allowed
    /// combination into one that is not.
    fn touches(&self) -> [bool; 4] {
        let has = |t: [f64; 3]| {
            self.allowed
                .iter()
                .any(|(m, e)| m[0] == t[0] && m[1] == t[1] && *e == t[2])
        };
        let mut touched = [false; 4];
        for &(m, e) in &self.allowed {
            let t = [m[0], m[1], e];
            for k in 0..3 {
                let mut flipped = t;
                flipped[k] = -flipped[k];
                if !has(flipped) {
                    touched[if k < 2 { k } else { 2 + self.axis }] = true;
                }
            }
        }
        touched
    }
}

/// The solution: the reported assignment, the other equally good ones, and which unknowns
/// some evidence touched.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The best assignment closest to the rig file (fewest `−1`).
    pub best: Assignment,
    /// Every other assignment with the same score that differs only in touched unknowns.
    pub alternatives: Vec<Assignment>,
    /// Per unknown (slot order of [`Assignment`]): some evidence says something about it.
    pub touched: [bool; 4],
    /// Evidence the best assignment disagrees with (a model whose coupling signs are wrong,
    /// or a rig that moved in an unexpected way).
    pub contradicted: usize,
}

impl Solution {
    /// The sign of `u` in the reported assignment.
    pub fn sign(&self, u: Unknown) -> f64 {
        self.best[u.slot()]
    }

    /// Whether `u` is known: some evidence involves it and every best assignment agrees.
    pub fn known(&self, u: Unknown) -> bool {
        let s = u.slot();
        self.touched[s] && self.alternatives.iter().all(|a| a[s] == self.best[s])
    }

    /// Whether any evidence involves `u`.
    pub fn touched(&self, u: Unknown) -> bool {
        self.touched[u.slot()]
    }
}

/// Solve `evidence` (see the module docs).
pub fn solve(evidence: &[Evidence]) -> Solution {
    let all: Vec<Assignment> = (0..16u32)
        .map(|bits| [0, 1, 2, 3].map(|b| if bits >> b & 1 == 1 { -1.0 } else { 1.0 }))
        .collect();
    let score = |a: &Assignment| evidence.iter().filter(|e| e.admits(a)).count();
    let top = all.iter().map(score).max().unwrap_or(0);
    let mut touched = [false; 4];
    for e in evidence {
        for (t, u) in touched.iter_mut().zip(e.touches()) {
            *t |= u;
        }
    }
    // Closest to the rig file first (`all` counts up in bits, so ties keep that order); the
    // unknowns no evidence touched stay as the rig file says.
    let mut best: Vec<Assignment> = all
        .into_iter()
        .filter(|a| score(a) == top)
        .filter(|a| (0..4).all(|s| touched[s] || a[s] > 0.0))
        .collect();
    best.sort_by_key(|a| a.iter().filter(|s| **s < 0.0).count());
    let first = best.first().copied().unwrap_or([1.0; 4]);
    Solution {
        best: first,
        alternatives: best.into_iter().skip(1).collect(),
        touched,
        contradicted: evidence.iter().filter(|e| !e.admits(&first)).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Evidence that motor `i` times encoder `j` is `sign` (the other motor either way).
    fn product(i: usize, j: usize, sign: f64) -> Evidence {
        let mut allowed = Vec::new();
        for other in [1.0, -1.0] {
            for m in [1.0, -1.0] {
                let mut motors = [other; 2];
                motors[i] = m;
                allowed.push((motors, m * sign));
            }
        }
        Evidence { axis: j, allowed }
    }

    #[test]
    fn gravity_fixes_every_sign_of_a_trms() {
        // Pitch: only the reversed pitch motor lifts, and the encoder counts right; the yaw
        // moved the model's way under the pitch motor and against it under the yaw motor.
        let pitch = Evidence {
            axis: 0,
            allowed: vec![([-1.0, 1.0], 1.0), ([-1.0, -1.0], 1.0)],
        };
        let s = solve(&[pitch, product(0, 1, -1.0), product(1, 1, -1.0)]);
        assert_eq!(s.best, [-1.0, -1.0, 1.0, 1.0]);
        assert!(s.alternatives.is_empty() && s.contradicted == 0);
        let all = [0, 1]
            .map(Unknown::Motor)
            .into_iter()
            .chain([0, 1].map(Unknown::Encoder));
        assert!(all.into_iter().all(|u| s.known(u)));
    }

    #[test]
    fn products_alone_leave_one_common_sign() {
        // A TRAS hanging free: only products. The vertical encoder reversed looks the same as
        // both motors and the horizontal encoder reversed.
        let s = solve(&[
            product(1, 1, -1.0),
            product(1, 0, 1.0),
            product(0, 0, 1.0),
            product(0, 1, -1.0),
        ]);
        assert_eq!(s.best, [1.0, 1.0, 1.0, -1.0]);
        assert_eq!(s.alternatives, vec![[-1.0, -1.0, -1.0, 1.0]]);
        assert!(!s.known(Unknown::Encoder(1)) && s.touched(Unknown::Encoder(1)));
    }

    #[test]
    fn untouched_unknowns_stay_as_the_rig_file_says() {
        // Motor 1 or encoder 1: one of them, which cannot be told.
        let s = solve(&[product(1, 1, -1.0)]);
        assert_eq!(s.best, [1.0, -1.0, 1.0, 1.0]);
        assert_eq!(s.alternatives, vec![[1.0, 1.0, 1.0, -1.0]]);
        assert!(!s.touched(Unknown::Motor(0)) && !s.known(Unknown::Motor(0)));
    }
}
