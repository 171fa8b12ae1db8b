//! Programmable timer: four channels modelled on the Z80 CTC (Zilog Z84C30) in its timer and
//! counter modes, with the board wiring ZC/TO of channel n to CLK/TRG of channel n+1 so that
//! channels cascade (the usual way to get slow control-loop ticks out of a CTC).
//!
//! Timer mode: the channel's down-counter is clocked by the system clock divided by 16 or 256
//! and reloads from its time constant TC (1..=256, a written 0 means 256); zero count every
//! `prescale * TC` T-states. Counter mode: the down-counter counts zero counts of the previous
//! channel (channel 0 has no such input: its CLK/TRG0 is tied inactive, so it never counts).
//!
//! Timing (8 MHz): prescale 256 x TC 250 = 64,000 T = 8 ms; the longest single channel period
//! is 256 x 256 = 65,536 T = 8.192 ms. A 10 Hz sonar-scan tick: ch0 timer 256 x 125 = 4 ms,
//! ch1 counter TC 25 -> 100 ms. A 5 Hz fitness tick: ch2 counter on ch1, TC 2 -> 200 ms.
//!
//! Differences from the CTC, chosen so the registers are plain data rather than a control
//! word protocol: each channel has its own CTRL/TC/COUNT/STATUS registers, and the zero-count
//! flag is a W1C status bit (the CTC clears its request on acknowledge). A channel starts at
//! the T-state of the CTRL write that sets RUN; its first zero count is one full period later.
//! A TC written while running is taken at the next reload, as on the CTC.

use crate::device::Device;
use crate::regs::{Register, RegisterBlock};
use crate::time::Tstates;

/// Number of channels.
pub const CHANNELS: usize = 4;

/// Register offsets for channel `ch`: `4*ch + X`.
pub mod offset {
    pub const CTRL: u8 = 0;
    pub const TC: u8 = 1;
    pub const COUNT: u8 = 2;
    pub const STATUS: u8 = 3;
}

/// `CTRLn` (+4n): channel n's mode, prescaler, run and interrupt enable.
pub mod ctrl {
    use crate::regs::{Access, Field, Register};
    pub const IE: Field = Field::new("IE", 7, 1, Access::RW, "interrupt on zero count");
    pub const COUNTER: Field = Field::new(
        "COUNTER",
        6,
        1,
        Access::RW,
        "0 = timer (prescaled clock), 1 = count zero counts of channel n-1",
    );
    pub const P256: Field =
        Field::new("P256", 5, 1, Access::RW, "timer prescaler: 0 = /16 (2 us), 1 = /256 (32 us)");
    pub const RUN: Field = Field::new(
        "RUN",
        0,
        1,
        Access::RW,
        "1 = run; writing CTRL with RUN=1 (re)loads TC and restarts",
    );
    const FIELDS: &[Field] = &[IE, COUNTER, P256, RUN];
    /// One per channel.
    pub const REG: [Register; super::CHANNELS] = [
        Register::new(0, "CTRL0", "channel 0 control", FIELDS),
        Register::new(4, "CTRL1", "channel 1 control", FIELDS),
        Register::new(8, "CTRL2", "channel 2 control", FIELDS),
        Register::new(12, "CTRL3", "channel 3 control", FIELDS),
    ];
}

/// `TCn` (+4n+1): channel n's time constant.
pub mod tc {
    use crate::regs::{Access, Field, Register};
    pub const TC: Field = Field::new("TC", 0, 8, Access::RW, "reload value");
    /// One per channel.
    pub const REG: [Register; super::CHANNELS] = [
        Register::new(1, "TC0", "channel 0 time constant, 0 = 256", &[TC]),
        Register::new(5, "TC1", "channel 1 time constant, 0 = 256", &[TC]),
        Register::new(9, "TC2", "channel 2 time constant, 0 = 256", &[TC]),
        Register::new(13, "TC3", "channel 3 time constant, 0 = 256", &[TC]),
    ];
}

/// `COUNTn` (+4n+2): channel n's down-counter.
pub mod count {
    use crate::regs::{Access, Field, Register};
    pub const COUNT: Field = Field::new("COUNT", 0, 8, Access::R, "counts left to zero");
    /// One per channel.
    pub const REG: [Register; super::CHANNELS] = [
        Register::new(2, "COUNT0", "channel 0 down-counter now (256 reads 0)", &[COUNT]),
        Register::new(6, "COUNT1", "channel 1 down-counter now (256 reads 0)", &[COUNT]),
        Register::new(10, "COUNT2", "channel 2 down-counter now (256 reads 0)", &[COUNT]),
        Register::new(14, "COUNT3", "channel 3 down-counter now (256 reads 0)", &[COUNT]),
    ];
}

/// `STATUSn` (+4n+3): channel n's zero-count flag.
pub mod status {
    use crate::regs::{Access, Field, Register};
    pub const ZC: Field =
        Field::new("ZC", 0, 1, Access::W1C, "zero count reached since last cleared");
    /// One per channel.
    pub const REG: [Register; super::CHANNELS] = [
        Register::new(3, "STATUS0", "channel 0 status", &[ZC]),
        Register::new(7, "STATUS1", "channel 1 status", &[ZC]),
        Register::new(11, "STATUS2", "channel 2 status", &[ZC]),
        Register::new(15, "STATUS3", "channel 3 status", &[ZC]),
    ];
}

static TIMER_REGS: [Register; 4 * CHANNELS] = {
    let mut regs = [ctrl::REG[0]; 4 * CHANNELS];
    let mut ch = 0;
    while ch < CHANNELS {
        regs[4 * ch] = ctrl::REG[ch];
        regs[4 * ch + 1] = tc::REG[ch];
        regs[4 * ch + 2] = count::REG[ch];
        regs[4 * ch + 3] = status::REG[ch];
        ch += 1;
    }
    regs
};

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "timer",
    title: "CTC-like timer, four cascadable channels",
    registers: &TIMER_REGS,
};

#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Channel {
    ctrl: u8,
    tc: u8,
    running: bool,
    /// Timer mode: T-state of the next zero count.
    next_zc_t: Tstates,
    /// Counter mode: input pulses left until zero (1..=256).
    count: u32,
    zc_flag: bool,
    zc_total: u64,
}

impl Channel {
    fn tc_value(&self) -> u64 {
        if self.tc == 0 {
            256
        } else {
            self.tc as u64
        }
    }
    fn prescale(&self) -> u64 {
        if ctrl::P256.get(self.ctrl) == 1 {
            256
        } else {
            16
        }
    }
    fn period_t(&self) -> Tstates {
        Tstates(self.prescale() * self.tc_value())
    }
    fn counter_mode(&self) -> bool {
        ctrl::COUNTER.get(self.ctrl) == 1
    }
}

/// The four-channel timer.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Timer {
    ch: [Channel; CHANNELS],
    now_t: Tstates,
}

impl Timer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Zero counts of channel `ch` since power-on (for tests and traces).
    pub fn zero_counts(&self, ch: usize) -> u64 {
        self.ch.get(ch).map_or(0, |c| c.zc_total)
    }

    /// Interrupt line of one channel (IE and ZC), for boards that give each channel its own
    /// place in the daisy chain, as the CTC does.
    pub fn channel_irq(&self, ch: usize) -> bool {
        self.ch.get(ch).is_some_and(|c| c.zc_flag && ctrl::IE.get(c.ctrl) == 1)
    }

    /// Deliver `pulses` input pulses to channel `ch` (only counts in counter mode), then cascade.
    fn pulse(&mut self, ch: usize, pulses: u64) {
        if ch >= CHANNELS || pulses == 0 {
            return;
        }
        let c = &mut self.ch[ch];
        if !c.running || !c.counter_mode() {
            return;
        }
        let count = c.count as u64;
        if pulses < count {
            c.count -= pulses as u32;
            return;
        }
        // zero counts: first after `count` pulses, then one per `tc` pulses
        let tc = c.tc_value();
        let zcs = 1 + (pulses - count) / tc;
        let left = (pulses - count) % tc;
        c.count = (tc - left) as u32;
        c.zc_flag = true;
        c.zc_total += zcs;
        self.pulse(ch + 1, zcs);
    }

    /// T-state of the `n`-th (n >= 1) future zero count of `ch`, if it is determined.
    fn nth_zc_t(&self, ch: usize, n: u64) -> Option<Tstates> {
        let c = self.ch.get(ch)?;
        if !c.running || n == 0 {
            return None;
        }
        if c.counter_mode() {
            if ch == 0 {
                return None;
            }
            let pulses = c.count as u64 + (n - 1) * c.tc_value();
            self.nth_zc_t(ch - 1, pulses)
        } else {
            Some(c.next_zc_t.saturating_add(c.period_t().saturating_mul(n - 1)))
        }
    }

    fn start(&mut self, ch: usize, now_t: Tstates) {
        let c = &mut self.ch[ch];
        c.running = true;
        c.count = c.tc_value() as u32;
        c.next_zc_t = now_t + c.period_t();
    }
}

impl Device for Timer {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }

    fn read(&mut self, offset: u8, now_t: Tstates) -> u8 {
        self.advance_to(now_t);
        let now_t = self.now_t;
        let (ch, reg) = ((offset / 4) as usize, offset % 4);
        let Some(c) = self.ch.get(ch) else { return 0xFF };
        match reg {
            offset::CTRL => c.ctrl,
            offset::TC => c.tc,
            offset::COUNT => {
                if !c.running {
                    c.tc
                } else if c.counter_mode() {
                    c.count as u8
                } else {
                    // the counter shows whole prescaler periods left, rounded up
                    let left_t = c.next_zc_t - now_t; // > 0 after advance_to
                    left_t.0.div_ceil(c.prescale()) as u8
                }
            }
            _ => c.zc_flag as u8,
        }
    }

    fn write(&mut self, offset: u8, value: u8, now_t: Tstates) {
        self.advance_to(now_t);
        let now_t = self.now_t;
        let (ch, reg) = ((offset / 4) as usize, offset % 4);
        if ch >= CHANNELS {
            return;
        }
        match reg {
            offset::CTRL => {
                self.ch[ch].ctrl = ctrl::REG[ch].apply_write(self.ch[ch].ctrl, value);
                if ctrl::RUN.get(value) == 1 {
                    self.start(ch, now_t);
                } else {
                    self.ch[ch].running = false;
                }
            }
            offset::TC => self.ch[ch].tc = value,
            offset::STATUS if status::ZC.get(value) == 1 => self.ch[ch].zc_flag = false,
            _ => {}
        }
    }

    fn advance_to(&mut self, now_t: Tstates) {
        let now_t = now_t.min(crate::time::MAX_T);
        if now_t <= self.now_t {
            return;
        }
        self.now_t = now_t;
        for ch in 0..CHANNELS {
            let c = &mut self.ch[ch];
            if c.running && !c.counter_mode() && c.next_zc_t <= now_t {
                let p = c.period_t();
                let zcs = 1 + (now_t - c.next_zc_t) / p;
                c.next_zc_t += zcs * p;
                c.zc_flag = true;
                c.zc_total += zcs;
                self.pulse(ch + 1, zcs);
            }
        }
    }

    fn next_event_t(&self) -> Option<Tstates> {
        (0..CHANNELS)
            .filter(|&ch| ctrl::IE.get(self.ch[ch].ctrl) == 1 && !self.ch[ch].zc_flag)
            .filter_map(|ch| self.nth_zc_t(ch, 1))
            .min()
    }

    fn irq(&self) -> bool {
        (0..CHANNELS).any(|ch| self.channel_irq(ch))
    }

    /// Channel `line`'s zero-count interrupt.
    fn irq_line(&self, line: u8) -> bool {
        self.channel_irq(line as usize)
    }
}

impl Timer {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::TimerState {
        crate::state::TimerState {
            channels: self.ch.clone().map(|c| crate::state::TimerChannelState {
                ctrl: c.ctrl,
                time_constant: c.tc,
                running: c.running,
                next_zero_t: c.next_zc_t.0,
                count: c.count,
                zero_flag: c.zc_flag,
                zero_total: c.zc_total,
            }),
            now_t: self.now_t.0,
        }
    }

    /// The timer from a saved state.
    pub fn from_state(s: &crate::state::TimerState) -> Self {
        Timer {
            ch: s.channels.clone().map(|c| Channel {
                ctrl: c.ctrl,
                tc: c.time_constant,
                running: c.running,
                next_zc_t: Tstates(c.next_zero_t),
                count: c.count,
                zc_flag: c.zero_flag,
                zc_total: c.zero_total,
            }),
            now_t: Tstates(s.now_t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CH1: u8 = 4;
    const CH2: u8 = 8;

    #[test]
    fn timer_mode_period_is_prescale_times_tc() {
        let mut t = Timer::new();
        t.write(offset::TC, 250, Tstates(100));
        t.write(offset::CTRL, 0b1010_0001, Tstates(100)); // IE, /256, RUN at T=100
                                                          // first zero count at 100 + 256*250 = 64,100 (8 ms later)
        assert_eq!(t.next_event_t(), Some(Tstates(64_100)));
        t.advance_to(Tstates(64_099));
        assert!(!t.irq());
        t.advance_to(Tstates(64_100));
        assert!(t.irq());
        assert_eq!(t.zero_counts(0), 1);
        t.write(offset::STATUS, 1, Tstates(64_100));
        assert!(!t.irq());
        assert_eq!(t.next_event_t(), Some(Tstates(128_100)));
    }

    #[test]
    fn count_register_counts_prescaler_periods_down() {
        let mut t = Timer::new();
        t.write(offset::TC, 10, Tstates(0));
        t.write(offset::CTRL, 0b0000_0001, Tstates(0)); // /16, period 160 T
                                                        // at T=0 the counter holds 10; at T=17 it has 143 T = 8.94 prescaler periods left -> 9
        assert_eq!(t.read(offset::COUNT, Tstates(17)), 9);
        assert_eq!(t.read(offset::COUNT, Tstates(160)), 10); // just reloaded
    }

    #[test]
    fn cascade_gives_10_hz_and_5_hz_ticks() {
        let mut t = Timer::new();
        t.write(offset::TC, 125, Tstates(0));
        t.write(offset::CTRL, 0b0010_0001, Tstates(0)); // ch0: /256 x 125 = 32,000 T = 4 ms
        t.write(CH1 + offset::TC, 25, Tstates(0));
        t.write(CH1 + offset::CTRL, 0b1100_0001, Tstates(0)); // ch1: IE, counter, 25 x 4 ms = 100 ms
        t.write(CH2 + offset::TC, 2, Tstates(0));
        t.write(CH2 + offset::CTRL, 0b1100_0001, Tstates(0)); // ch2: IE, counter, 2 x 100 ms = 200 ms
                                                              // 100 ms = 800,000 T
        assert_eq!(t.next_event_t(), Some(Tstates(800_000)));
        t.advance_to(Tstates(800_000));
        assert!(t.channel_irq(1) && !t.channel_irq(2));
        t.write(CH1 + offset::STATUS, 1, Tstates(800_000));
        assert_eq!(t.next_event_t(), Some(Tstates(1_600_000)));
        t.advance_to(Tstates(10 * 800_000)); // one second
        assert_eq!(t.zero_counts(1), 10);
        assert_eq!(t.zero_counts(2), 5);
        assert_eq!(t.zero_counts(0), 250);
    }

    #[test]
    fn tc_written_while_running_is_taken_at_reload() {
        let mut t = Timer::new();
        t.write(offset::TC, 100, Tstates(0));
        t.write(offset::CTRL, 0b1000_0001, Tstates(0)); // /16 x 100 = 1,600 T
        t.write(offset::TC, 50, Tstates(10));
        assert_eq!(t.next_event_t(), Some(Tstates(1_600)));
        t.advance_to(Tstates(1_600));
        t.write(offset::STATUS, 1, Tstates(1_600));
        assert_eq!(t.next_event_t(), Some(Tstates(1_600 + 800))); // 16 x 50
    }

    #[test]
    fn channel0_counter_mode_never_counts_and_tc0_means_256() {
        let mut t = Timer::new();
        t.write(offset::CTRL, 0b1100_0001, Tstates(0));
        assert_eq!(t.next_event_t(), None);
        t.write(CH1 + offset::TC, 0, Tstates(0));
        t.write(CH1 + offset::CTRL, 0b1010_0001, Tstates(0)); // 256 x 256 = 65,536 T
        assert_eq!(t.next_event_t(), Some(Tstates(65_536)));
    }
}
