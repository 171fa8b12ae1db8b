//! H-bridge of four MOSFETs.
//!
//! ```text
//!        +6 V ----+-----------------+
//!                 |                 |
//!            Q1 (P-ch)         Q3 (P-ch)
//!                 |                 |
//!                 A ----( M )------ B
//!                 |                 |
//!            Q2 (N-ch)         Q4 (N-ch)
//!                 |                 |
//!         0 V ----+-----------------+
//! ```
//!
//! Q1+Q4: A high, B low, forward. Q3+Q2: reverse. Q2+Q4: brake (motor shorted through the low
//! side). All off: coast (current, if any, returns to the supply through the body diodes).
//! Q1+Q2 or Q3+Q4 on together short the supply (shoot-through): the model counts it as a fault
//! and treats the bridge as off (the regulator's current limit trips). A single switch on
//! drives nothing: coast. Q1+Q3 (high-side brake) is legal and brakes.
//! Parts (1997): complementary pairs such as the Zetex ZXM or Siliconix Si9942 dual N/P
//! MOSFETs, whose on-resistance (about 0.1 ohm) is lumped into the motor's R.

/// The four gate signals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Gates {
    pub q1: bool,
    pub q2: bool,
    pub q3: bool,
    pub q4: bool,
}

impl Gates {
    pub const OFF: Gates = Gates { q1: false, q2: false, q3: false, q4: false };
}

/// What the bridge does to the motor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BridgeState {
    /// Supply across the motor: +1 forward, -1 reverse.
    Drive(i8),
    Brake,
    Coast,
}

/// The bridge, counting shoot-through faults.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct HBridge {
    faults: u64,
}

impl HBridge {
    /// The state four gates give, or `None` for shoot-through.
    pub fn decode(g: Gates) -> Option<BridgeState> {
        if (g.q1 && g.q2) || (g.q3 && g.q4) {
            return None;
        }
        Some(match (g.q1, g.q2, g.q3, g.q4) {
            (true, false, false, true) => BridgeState::Drive(1),
            (false, true, true, false) => BridgeState::Drive(-1),
            (false, true, false, true) | (true, false, true, false) => BridgeState::Brake,
            _ => BridgeState::Coast,
        })
    }

    /// Apply gates; shoot-through is counted and leaves the bridge off.
    pub fn apply(&mut self, g: Gates) -> BridgeState {
        match Self::decode(g) {
            Some(s) => s,
            None => {
                self.faults += 1;
                BridgeState::Coast
            }
        }
    }

    /// Shoot-through attempts so far.
    pub fn faults(&self) -> u64 {
        self.faults
    }
}

impl HBridge {
    /// A bridge that has refused `faults` shoot-through attempts (a saved state).
    pub fn with_faults(faults: u64) -> Self {
        HBridge { faults }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truth_table() {
        let g = |q1, q2, q3, q4| Gates { q1, q2, q3, q4 };
        assert_eq!(HBridge::decode(g(true, false, false, true)), Some(BridgeState::Drive(1)));
        assert_eq!(HBridge::decode(g(false, true, true, false)), Some(BridgeState::Drive(-1)));
        assert_eq!(HBridge::decode(g(false, true, false, true)), Some(BridgeState::Brake));
        assert_eq!(HBridge::decode(Gates::OFF), Some(BridgeState::Coast));
        assert_eq!(HBridge::decode(g(true, true, false, false)), None);
        assert_eq!(HBridge::decode(g(false, false, true, true)), None);
    }

    #[test]
    fn every_gate_combination_the_driver_logic_makes_is_legal() {
        use super::super::{DriveMode, MotorChannel};
        let mut b = HBridge::default();
        for mode in [DriveMode::Coast, DriveMode::Forward, DriveMode::Reverse, DriveMode::Brake] {
            for on in [false, true] {
                b.apply(MotorChannel::gates(mode, on));
            }
        }
        assert_eq!(b.faults(), 0);
        b.apply(Gates { q1: true, q2: true, ..Gates::OFF });
        assert_eq!(b.faults(), 1);
    }
}
