//! D.c. motor with in-line gearbox driving one back wheel.
//!
//! ```text
//!   electrical:  L di/dt = v - R i - Ke w          (first order, tau_e = L/R = 0.2 ms)
//!   mechanical:  J dw/dt = Kt i - b w - Tc sgn(w)  (first order, tau_m = J/(Kt Ke/R + b) = 40.5 ms)
//!   wheel:       v_wheel = w / G * r_wheel
//! ```
//!
//! Nominal values (proposed: a small 6 V ferrite motor of the Mabuchi RE-260 class with a 20:1
//! in-line gearbox and a 50 mm wheel):
//!
//! | quantity | value |
//! |---|---|
//! | R (winding + two MOSFETs) | 3.0 ohm |
//! | L | 0.6 mH |
//! | Ke = Kt | 6.5 mV s/rad = 6.5 mN m/A (no-load 923 rad/s = 8,800 rpm at 6 V) |
//! | J (rotor + half the 600 g robot reflected through the gearbox) | 6.2e-7 kg m^2 |
//! | b (viscous, gearbox) | 1.2e-6 N m s/rad |
//! | Tc (Coulomb: gearbox and rolling) | 0.8 mN m |
//! | G | 20 |
//! | wheel radius | 25 mm |
//!
//! Steady state at full forward on 6 V:
//! `w = (Kt V/R - Tc) / (Kt Ke/R + b) = (0.013 - 0.0008) / (1.40833e-5 + 1.2e-6) = 798.26 rad/s`,
//! wheel `798.26 / 20 * 25 mm = 997.8 mm/s`, the paper's "up to 1 m/s".
//!
//! Integration: over each PWM phase the bridge state is constant; the current is advanced by
//! the exact exponential solution with w frozen, the speed by Euler with the phase's mean
//! current (phases are at most 120 us, 1/340 of tau_m). In coast the current decays through
//! the body diodes (0.7 V each) against the supply and stops at zero.

use crate::motor::BridgeState;
use crate::rng;
use rand_pcg::Pcg32;

/// Motor, gearbox and wheel parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotorParams {
    pub r_ohm: f64,
    pub l_h: f64,
    pub ke_v_s_rad: f64,
    pub j_kg_m2: f64,
    pub b_nm_s_rad: f64,
    pub coulomb_nm: f64,
    pub gear_ratio: f64,
    pub wheel_radius_mm: f64,
    pub diode_v: f64,
}

impl MotorParams {
    /// The nominal motor (table above).
    pub const NOMINAL: MotorParams = MotorParams {
        r_ohm: 3.0,
        l_h: 0.6e-3,
        ke_v_s_rad: 6.5e-3,
        j_kg_m2: 6.2e-7,
        b_nm_s_rad: 1.2e-6,
        coulomb_nm: 0.8e-3,
        gear_ratio: 20.0,
        wheel_radius_mm: 25.0,
        diode_v: 0.7,
    };

    /// A production sample: R, Ke and Tc each scaled by `1 + spread * g`, g standard normal
    /// clipped to +-3, drawn from `rng`. `spread` 0.03 gives the few-percent spread of cheap
    /// motors that makes two "equal" wheels drift.
    pub fn mismatched(&self, rng: &mut Pcg32, spread: f64) -> MotorParams {
        let spread = if spread.is_finite() { spread.clamp(0.0, 0.3) } else { 0.0 };
        let mut k = || 1.0 + spread * rng::gaussian(rng).clamp(-3.0, 3.0);
        MotorParams {
            r_ohm: self.r_ohm * k(),
            ke_v_s_rad: self.ke_v_s_rad * k(),
            coulomb_nm: self.coulomb_nm * k(),
            ..*self
        }
    }

    /// Motor `index` of a robot seeded `seed`, with 3 % mismatch (stream MOTOR_MISMATCH + index).
    pub fn sample(seed: u64, index: u64) -> MotorParams {
        Self::NOMINAL.mismatched(&mut rng::stream(seed, rng::MOTOR_MISMATCH + index), 0.03)
    }

    /// Steady wheel speed in mm/s for a constant `volts` across the motor (forward).
    pub fn steady_speed_mm_s(&self, volts: f64) -> f64 {
        let kt = self.ke_v_s_rad;
        let w = (kt * volts / self.r_ohm - self.coulomb_nm)
            / (kt * self.ke_v_s_rad / self.r_ohm + self.b_nm_s_rad);
        w.max(0.0) / self.gear_ratio * self.wheel_radius_mm
    }

    /// Mechanical time constant, s.
    pub fn tau_m_s(&self) -> f64 {
        self.j_kg_m2 / (self.ke_v_s_rad * self.ke_v_s_rad / self.r_ohm + self.b_nm_s_rad)
    }
}

/// The motor's state.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct DcMotor {
    p: MotorParams,
    i_a: f64,
    w_rad_s: f64,
    travel_mm: f64,
    /// Remembered exponentials (not state: never saved, rebuilt as the motor runs).
    #[serde(skip)]
    memo: ExpMemo,
}

#[derive(Clone, Copy)]
struct StepResult {
    i_a: f64,
    w_rad_s: f64,
    travel_mm: f64,
}

/// `exp(x)` for the few arguments a PWM's phases repeat (the on and off phase, the quantum's
/// cut), remembered: the very same value as calling `exp`, without its cost (about 15 ns,
/// once per PWM phase: 10 million phases in the default run).
#[derive(Clone, Copy)]
struct ExpMemo {
    keys: [u64; 4],
    values: [f64; 4],
    next: usize,
}

impl Default for ExpMemo {
    fn default() -> Self {
        // Key 0 is +0.0, and exp(+0.0) is exactly 1.
        ExpMemo { keys: [0; 4], values: [1.0; 4], next: 0 }
    }
}

impl std::fmt::Debug for ExpMemo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("..") // not state: a restored motor prints as the original
    }
}

impl ExpMemo {
    fn exp(&mut self, x: f64) -> f64 {
        let key = x.to_bits();
        if let Some(k) = self.keys.iter().position(|&k| k == key) {
            return self.values[k];
        }
        let v = x.exp();
        self.keys[self.next] = key;
        self.values[self.next] = v;
        self.next = (self.next + 1) % self.keys.len();
        v
    }
}

impl DcMotor {
    pub fn new(p: MotorParams) -> Self {
        DcMotor { p, i_a: 0.0, w_rad_s: 0.0, travel_mm: 0.0, memo: ExpMemo::default() }
    }

    pub fn params(&self) -> &MotorParams {
        &self.p
    }

    /// No current, no motion.
    pub fn at_rest(&self) -> bool {
        self.i_a == 0.0 && self.w_rad_s == 0.0
    }

    pub fn current_a(&self) -> f64 {
        self.i_a
    }

    pub fn wheel_speed_mm_s(&self) -> f64 {
        self.w_rad_s / self.p.gear_ratio * self.p.wheel_radius_mm
    }

    pub fn wheel_travel_mm(&self) -> f64 {
        self.travel_mm
    }

    /// The mass (kg) at the wheel's rim that the drive train's inertia amounts to,
    /// `J (G / r)^2`: 0.397 kg for the nominal motor (rotor, gears and half the robot).
    pub fn rim_mass_kg(&self) -> f64 {
        let k = self.p.gear_ratio / (self.p.wheel_radius_mm / 1000.0);
        self.p.j_kg_m2 * k * k
    }

    /// The ground under the wheel moved at `ground_mm_s` over the last `dt_s` (the world's
    /// contact solve): the tyre pulls the rim towards that speed with the force it takes,
    /// `m (ground - rim) / dt`, but at most `traction_n` (beyond that the tyre slips and the
    /// rim keeps the difference). Returns the force applied (N, positive forward), the load
    /// the motor felt.
    pub fn apply_ground_speed(&mut self, ground_mm_s: f64, traction_n: f64, dt_s: f64) -> f64 {
        if !(ground_mm_s.is_finite() && traction_n.is_finite() && dt_s > 0.0 && dt_s.is_finite()) {
            return 0.0;
        }
        let m = self.rim_mass_kg();
        let dv_m_s = (ground_mm_s - self.wheel_speed_mm_s()) / 1000.0;
        let force_n = (m * dv_m_s / dt_s).clamp(-traction_n.abs(), traction_n.abs());
        let dv_mm_s = force_n * dt_s / m * 1000.0;
        self.w_rad_s += dv_mm_s / self.p.wheel_radius_mm * self.p.gear_ratio;
        force_n
    }

    /// Add travel covered in a skipped stretch of periodic steady state.
    pub fn add_travel_mm(&mut self, mm: f64) {
        self.travel_mm += mm;
    }

    /// Advance `dt_s` seconds with the bridge in `state` on a `supply_v` supply.
    pub fn step(&mut self, state: BridgeState, supply_v: f64, dt_s: f64) {
        if dt_s <= 0.0 {
            return;
        }
        // Not remembered: a step's start state (current, speed) repeats to the bit only once
        // a PWM level has held for about 1.2 s, which the robots' changing commands seldom
        // allow; a two-step memo hit 6.7 % of the default scenario's steps and 0.1 % of the
        // Dwarfs' among poles, and cost more than it saved (3.2 and 2.4 % of their host
        // instructions, callgrind).
        let r = self.compute_step(state, supply_v, dt_s);
        self.i_a = r.i_a;
        self.w_rad_s = r.w_rad_s;
        self.travel_mm += r.travel_mm;
    }

    /// One step's new current and speed and the travel it adds, from the motor's state.
    fn compute_step(&mut self, state: BridgeState, supply_v: f64, dt_s: f64) -> StepResult {
        let p = &self.p;
        let tau_e = p.l_h / p.r_ohm;
        let emf = p.ke_v_s_rad * self.w_rad_s;
        let i0 = self.i_a;
        let memo = &mut self.memo;
        // exact RL response over `d` seconds toward i_inf; returns (i_end, mean current)
        let mut rl = |v: f64, d: f64| {
            let i_inf = (v - emf) / p.r_ohm;
            let decay = memo.exp(-d / tau_e);
            (i_inf + (i0 - i_inf) * decay, i_inf + (i0 - i_inf) * tau_e / d * (1.0 - decay))
        };
        let (i1, i_mean) = match state {
            BridgeState::Drive(dir) => rl(dir as f64 * supply_v, dt_s),
            BridgeState::Brake => rl(0.0, dt_s),
            BridgeState::Coast => {
                if i0 == 0.0 {
                    (0.0, 0.0)
                } else {
                    let v = -i0.signum() * (supply_v + 2.0 * p.diode_v);
                    let i_inf = (v - emf) / p.r_ohm;
                    if i_inf.signum() == i0.signum() || i_inf == 0.0 {
                        rl(v, dt_s) // the motor generates above the supply: diodes keep conducting
                    } else {
                        let t0 = tau_e * ((i0 - i_inf) / -i_inf).ln();
                        if t0 >= dt_s {
                            rl(v, dt_s)
                        } else {
                            let (_, m) = rl(v, t0.max(1e-12));
                            (0.0, m * t0 / dt_s)
                        }
                    }
                }
            }
        };
        let i_end = if i1.is_finite() { i1 } else { 0.0 };
        let drive_nm = p.ke_v_s_rad * if i_mean.is_finite() { i_mean } else { 0.0 };
        let w0 = self.w_rad_s;
        let w1 = if w0 == 0.0 && drive_nm.abs() <= p.coulomb_nm {
            0.0 // stiction holds
        } else {
            let dir = if w0 != 0.0 { w0.signum() } else { drive_nm.signum() };
            let acc = (drive_nm - p.b_nm_s_rad * w0 - p.coulomb_nm * dir) / p.j_kg_m2;
            let w = w0 + acc * dt_s;
            if w0 != 0.0 && w.signum() != w0.signum() {
                0.0 // friction stops the wheel; it restarts next step if the drive beats Tc
            } else {
                w
            }
        };
        StepResult {
            i_a: i_end,
            w_rad_s: w1,
            travel_mm: 0.5 * (w0 + w1) * dt_s / p.gear_ratio * p.wheel_radius_mm,
        }
    }
}

impl DcMotor {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::DcMotorState {
        let p = &self.p;
        crate::state::DcMotorState {
            r_ohm: p.r_ohm,
            l_h: p.l_h,
            ke_v_s_rad: p.ke_v_s_rad,
            j_kg_m2: p.j_kg_m2,
            b_nm_s_rad: p.b_nm_s_rad,
            coulomb_nm: p.coulomb_nm,
            gear_ratio: p.gear_ratio,
            wheel_radius_mm: p.wheel_radius_mm,
            diode_v: p.diode_v,
            current_a: self.i_a,
            speed_rad_s: self.w_rad_s,
            travel_mm: self.travel_mm,
        }
    }

    /// The motor from a saved state.
    pub fn from_state(s: &crate::state::DcMotorState) -> Self {
        DcMotor {
            p: MotorParams {
                r_ohm: s.r_ohm,
                l_h: s.l_h,
                ke_v_s_rad: s.ke_v_s_rad,
                j_kg_m2: s.j_kg_m2,
                b_nm_s_rad: s.b_nm_s_rad,
                coulomb_nm: s.coulomb_nm,
                gear_ratio: s.gear_ratio,
                wheel_radius_mm: s.wheel_radius_mm,
                diode_v: s.diode_v,
            },
            i_a: s.current_a,
            w_rad_s: s.speed_rad_s,
            travel_mm: s.travel_mm,
            memo: ExpMemo::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exp_memo_returns_exactly_exp_through_hits_and_evictions() {
        let mut m = ExpMemo::default();
        let xs = [0.0, -0.5, -1.25, -0.5, -3.0, -7.0, -11.0, -0.5, -1.25, 0.0, -0.0, -1e-300];
        for _ in 0..3 {
            for x in xs {
                assert_eq!(m.exp(x).to_bits(), x.exp().to_bits(), "exp({x})");
            }
        }
    }

    #[test]
    fn nominal_steady_speed_is_about_one_metre_per_second() {
        // (0.0065*6/3 - 0.0008) / (0.0065^2/3 + 1.2e-6) = 0.0122 / 1.528333e-5 = 798.26 rad/s
        // / 20 * 25 mm = 997.8 mm/s
        let v = MotorParams::NOMINAL.steady_speed_mm_s(6.0);
        assert!((v - 997.8).abs() < 0.1, "{v}");
        // tau_m = 6.2e-7 / 1.528333e-5 = 40.57 ms
        assert!((MotorParams::NOMINAL.tau_m_s() - 0.04057).abs() < 1e-4);
    }

    #[test]
    fn stall_current_then_first_order_rise() {
        // 10 us after 6 V is applied from rest: i = 6/3 * (1 - e^(-10us/200us)) = 2 * 0.04877 = 0.0975 A
        let mut m = DcMotor::new(MotorParams::NOMINAL);
        m.step(BridgeState::Drive(1), 6.0, 10e-6);
        assert!((m.current_a() - 0.0975).abs() < 0.001, "{}", m.current_a());
    }

    #[test]
    fn mismatch_is_seeded_and_small() {
        let a = MotorParams::sample(1, 0);
        let b = MotorParams::sample(1, 1);
        assert_eq!(a, MotorParams::sample(1, 0));
        assert_ne!(a, b);
        for p in [a, b] {
            assert!((p.r_ohm / 3.0 - 1.0).abs() <= 0.09);
            assert!((p.steady_speed_mm_s(6.0) / 997.8 - 1.0).abs() < 0.25);
        }
    }
}
