//! IR modem and UART: 8N1 at 1200 baud on one of five carriers.
//!
//! Paper: "frequency division multiplexed, with each robot having its own channel. The
//! carriers of these channels range from 220kHz to 400kHz ... Data is transceived at 1200 baud
//! (120 bytes per second) using differential phase shift keying ... The processor receives an
//! interrupt when the receiver detects a byte of data from another robot."
//!
//! Bit timing (8 MHz): one bit = 8,000,000 / 1200 = 6,666 2/3 T = 833.33 us; one frame (start,
//! 8 data LSB first, stop) = 66,666 2/3 T = 8.333 ms. Times are kept in thirds of a T-state
//! (one bit = 20,000 thirds), so back-to-back frames never drift; a bit is stamped with the
//! T-state it starts in (rounded down).
//!
//! The modem is modelled at the bit level: [`IrModem::take_tx_bits`] hands the world the
//! timed bits `(t, channel, bit)` the transmitter keys onto its carrier; the world delivers
//! them to other robots' [`IrModem::receive_bits`], with the link's errors (geometry and
//! bursts) already applied: there is one error mechanism, the world's. The receiver demodulates only its tuned channel and samples each
//! bit at its middle, as a UART with a 16x clock does.
//!
//! Parts (1997): the UART is a Zilog Z84C40 SIO-class or an 82C51A-class USART cut down to
//! the registers below; the modem is an FM/DPSK receiver IC with its local oscillator set by
//! a DAC from CHANNEL.RX_CH.

use crate::device::Device;
use crate::regs::RegisterBlock;
use crate::time::Tstates;
use std::collections::VecDeque;

/// The five carrier channels, Hz (GUIDE: five robots at 220/265/310/355/400 kHz).
pub const CARRIERS_HZ: [u32; 5] = [220_000, 265_000, 310_000, 355_000, 400_000];
/// Baud rate.
pub const BAUD: u64 = 1200;
/// One bit in thirds of a T-state: 3 * 8,000,000 / 1200 = 20,000.
pub const BIT_THIRDS: u64 = 3 * crate::time::CLOCK_HZ / BAUD;
/// Bits per frame (8N1).
pub const FRAME_BITS: u64 = 10;

/// T-state at which bit `k` of a frame starting at `start_thirds` begins.
pub fn bit_start_t(start_thirds: u64, k: u64) -> Tstates {
    Tstates((start_thirds + k * BIT_THIRDS) / 3)
}

/// One bit keyed onto (or received from) a carrier.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct IrBit {
    /// T-state at which the bit starts.
    pub t: Tstates,
    /// Carrier channel 0..=4.
    pub channel: u8,
    pub bit: bool,
}

/// `DATA` (+0): receive / transmit data.
pub mod data {
    use crate::regs::{Access, Field, Register};
    pub const DATA: Field = Field::new(
        "DATA",
        0,
        8,
        Access::RW,
        "read: received byte (clears RX_FULL); write: byte to send",
    );
    pub const REG: Register = Register::new(0, "DATA", "receive / transmit data", &[DATA]);
}

/// `STATUS` (+1): UART and modem status.
pub mod status {
    use crate::regs::{Access, Field, Register};
    pub const CARRIER: Field = Field::new(
        "CARRIER",
        5,
        1,
        Access::R,
        "carrier on the tuned channel (within 1.5 bit times)",
    );
    pub const TX_IDLE: Field =
        Field::new("TX_IDLE", 4, 1, Access::R, "shift register empty, transmitter silent");
    pub const TX_EMPTY: Field =
        Field::new("TX_EMPTY", 3, 1, Access::R, "transmit holding register may be written");
    pub const FRAMING: Field =
        Field::new("FRAMING", 2, 1, Access::W1C, "a byte arrived with a 0 stop bit");
    pub const OVERRUN: Field = Field::new(
        "OVERRUN",
        1,
        1,
        Access::W1C,
        "a byte arrived while RX_FULL: the unread byte was overwritten",
    );
    pub const RX_FULL: Field =
        Field::new("RX_FULL", 0, 1, Access::R, "a received byte waits in DATA");
    pub const REG: Register = Register::new(
        1,
        "STATUS",
        "UART and modem status",
        &[CARRIER, TX_IDLE, TX_EMPTY, FRAMING, OVERRUN, RX_FULL],
    );
}

/// `CTRL` (+2): interrupt enables.
pub mod ctrl {
    use crate::regs::{Access, Field, Register};
    pub const ERR_IE: Field =
        Field::new("ERR_IE", 2, 1, Access::RW, "interrupt on OVERRUN or FRAMING");
    pub const TX_IE: Field = Field::new("TX_IE", 1, 1, Access::RW, "interrupt while TX_EMPTY");
    pub const RX_IE: Field = Field::new("RX_IE", 0, 1, Access::RW, "interrupt while RX_FULL");
    pub const REG: Register =
        Register::new(2, "CTRL", "interrupt enables", &[ERR_IE, TX_IE, RX_IE]);
}

/// `CHANNEL` (+3): carrier selection.
pub mod channel {
    use crate::regs::{Access, Field, Register};
    pub const TX_EN: Field = Field::new("TX_EN", 7, 1, Access::RW, "transmitter carrier on");
    pub const TX_CH: Field = Field::new(
        "TX_CH",
        4,
        3,
        Access::RW,
        "transmit carrier 0..4 (220/265/310/355/400 kHz); 5..7 = off",
    );
    pub const RX_CH: Field =
        Field::new("RX_CH", 0, 3, Access::RW, "receiver tuning 0..4; 5..7 = tuned to nothing");
    pub const REG: Register =
        Register::new(3, "CHANNEL", "carrier selection", &[TX_EN, TX_CH, RX_CH]);
}

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "ir",
    title: "IR modem and UART, 8N1 at 1200 baud",
    registers: &[data::REG, status::REG, ctrl::REG, channel::REG],
};

use channel::{RX_CH, TX_CH, TX_EN};
use ctrl::{ERR_IE, RX_IE, TX_IE};
use status::{CARRIER, FRAMING, OVERRUN, RX_FULL, TX_EMPTY, TX_IDLE};

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Rx {
    Idle,
    /// In a frame whose start bit began at `t0_thirds`; `next` is the next bit index (1..=9).
    Frame {
        t0_thirds: u64,
        next: u64,
        shift: u8,
    },
}

/// A byte the receiver completed, for traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RxByte {
    /// T-state of the stop bit's sample (when RX_FULL rises).
    pub t: Tstates,
    pub byte: u8,
    pub framing_error: bool,
    pub overrun: bool,
}

/// The modem and UART.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct IrModem {
    now_t: u64,
    ctrl: u8,
    channel: u8,
    status: u8,
    rx_data: u8,
    tx_holding: Option<u8>,
    /// End of the frame in the shift register, thirds of a T-state.
    tx_busy_until: u64,
    tx_out: Vec<IrBit>,
    rx_pending: VecDeque<IrBit>,
    rx: Rx,
    last_carrier_t: Option<u64>,
    rx_log: Vec<RxByte>,
}

const HALF: u64 = BIT_THIRDS / 2;
/// A slot with no bit by 3/4 of its width reads as mark (carrier absent = idle line).
const MARK_DEADLINE: u64 = BIT_THIRDS * 3 / 4;
/// Bytes kept in the trace log.
pub const RX_LOG_MAX: usize = 256;

impl IrModem {
    pub const DATA: u8 = data::REG.offset;
    pub const STATUS: u8 = status::REG.offset;
    pub const CTRL: u8 = ctrl::REG.offset;
    pub const CHANNEL: u8 = channel::REG.offset;

    /// A modem transmitting and listening on `channel`, carrier on.
    pub fn new(channel: u8) -> Self {
        let ch = channel.min(7);
        IrModem {
            now_t: 0,
            ctrl: 0,
            channel: TX_EN.put(TX_CH.put(RX_CH.put(0, ch), ch), 1),
            status: 0,
            rx_data: 0,
            tx_holding: None,
            tx_busy_until: 0,
            tx_out: Vec::new(),
            rx_pending: VecDeque::new(),
            rx: Rx::Idle,
            last_carrier_t: None,
            rx_log: Vec::new(),
        }
    }

    /// Physical output: every bit keyed so far (including bits of a frame still being sent,
    /// stamped in the future), oldest first. Drains.
    pub fn take_tx_bits(&mut self) -> Vec<IrBit> {
        std::mem::take(&mut self.tx_out)
    }

    /// Physical input: bits as they arrive at the photodiodes (the link's errors, geometry
    /// and bursts, are the world's: this receiver adds none). Bits may arrive ahead of time;
    /// each is sampled at its middle. Bits stamped after [`crate::time::MAX_T`] are dropped.
    pub fn receive_bits(&mut self, bits: &[IrBit]) {
        for b in bits.iter().filter(|b| b.t <= crate::time::MAX_T) {
            let at = self.rx_pending.partition_point(|p| p.t <= b.t);
            self.rx_pending.insert(at, *b);
        }
    }

    /// Bytes received so far (last 256), for traces.
    pub fn rx_log(&self) -> &[RxByte] {
        &self.rx_log
    }

    fn tuned(&self) -> Option<u8> {
        let ch = RX_CH.get(self.channel);
        (ch < 5).then_some(ch)
    }

    fn start_frame(&mut self, start_thirds: u64, byte: u8) {
        let ch = TX_CH.get(self.channel);
        if TX_EN.get(self.channel) == 1 && ch < 5 {
            let bits = std::iter::once(false)
                .chain((0..8).map(|i| byte >> i & 1 == 1))
                .chain(std::iter::once(true));
            for (k, bit) in bits.enumerate() {
                self.tx_out.push(IrBit {
                    t: bit_start_t(start_thirds, k as u64),
                    channel: ch,
                    bit,
                });
            }
        }
        self.tx_busy_until = start_thirds + FRAME_BITS * BIT_THIRDS;
    }

    fn rx_bit(&mut self, bit: bool, sample_thirds: u64) {
        match self.rx {
            Rx::Idle => {} // handled by the caller (start bits carry their own time)
            Rx::Frame { t0_thirds, next, shift } => {
                if next <= 8 {
                    let shift = shift | ((bit as u8) << (next - 1));
                    self.rx = Rx::Frame { t0_thirds, next: next + 1, shift };
                } else {
                    let overrun = RX_FULL.get(self.status) == 1;
                    self.rx_data = shift;
                    self.status = RX_FULL.put(self.status, 1);
                    if overrun {
                        self.status = OVERRUN.put(self.status, 1);
                    }
                    if !bit {
                        self.status = FRAMING.put(self.status, 1);
                    }
                    if self.rx_log.len() == RX_LOG_MAX {
                        self.rx_log.remove(0);
                    }
                    self.rx_log.push(RxByte {
                        t: Tstates(sample_thirds.div_ceil(3)),
                        byte: shift,
                        framing_error: !bit,
                        overrun,
                    });
                    self.rx = Rx::Idle;
                }
            }
        }
    }

    fn mark_deadline(&self) -> Option<u64> {
        match self.rx {
            Rx::Frame { t0_thirds, next, .. } => {
                Some(t0_thirds + next * BIT_THIRDS + MARK_DEADLINE)
            }
            Rx::Idle => None,
        }
    }

    fn advance_rx(&mut self, now_thirds: u64) {
        loop {
            let bit_sample = self.rx_pending.front().map(|b| b.t.0 * 3 + HALF);
            let mark = self.mark_deadline();
            let take_bit = match (bit_sample, mark) {
                (Some(s), Some(m)) => s <= m,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            if take_bit {
                let s = bit_sample.unwrap_or(0);
                if s > now_thirds {
                    break;
                }
                let Some(b) = self.rx_pending.pop_front() else { break };
                if Some(b.channel) != self.tuned() {
                    continue;
                }
                self.last_carrier_t = Some(b.t.0);
                match self.rx {
                    Rx::Idle => {
                        if !b.bit {
                            self.rx = Rx::Frame { t0_thirds: b.t.0 * 3, next: 1, shift: 0 };
                        }
                    }
                    Rx::Frame { t0_thirds, next, .. } => {
                        let idx =
                            (b.t.0 * 3).saturating_sub(t0_thirds).saturating_add(HALF) / BIT_THIRDS;
                        if idx == next {
                            self.rx_bit(b.bit, s);
                        } // else: a second transmitter's bit in a slot already decided: lost
                    }
                }
            } else {
                let m = mark.unwrap_or(0);
                if m > now_thirds {
                    break;
                }
                self.rx_bit(true, m);
            }
        }
    }

    fn advance_tx(&mut self, now_thirds: u64) {
        while self.tx_busy_until <= now_thirds {
            match self.tx_holding.take() {
                Some(b) => self.start_frame(self.tx_busy_until, b),
                None => break,
            }
        }
    }
}

impl Device for IrModem {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }

    fn read(&mut self, offset: u8, now_t: Tstates) -> u8 {
        self.advance_to(now_t);
        match offset {
            Self::DATA => {
                self.status = RX_FULL.put(self.status, 0);
                self.rx_data
            }
            Self::STATUS => {
                let now3 = self.now_t * 3;
                let carrier =
                    self.last_carrier_t.is_some_and(|t| now3 < t * 3 + BIT_THIRDS * 3 / 2);
                let mut s = self.status;
                s = TX_EMPTY.put(s, self.tx_holding.is_none() as u8);
                s = TX_IDLE.put(s, (self.tx_holding.is_none() && self.tx_busy_until <= now3) as u8);
                CARRIER.put(s, carrier as u8)
            }
            Self::CTRL => self.ctrl,
            Self::CHANNEL => self.channel,
            _ => 0xFF,
        }
    }

    fn write(&mut self, offset: u8, value: u8, now_t: Tstates) {
        self.advance_to(now_t);
        match offset {
            Self::DATA => {
                let now3 = self.now_t * 3;
                if self.tx_busy_until <= now3 && self.tx_holding.is_none() {
                    self.start_frame(now3, value);
                } else if self.tx_holding.is_none() {
                    self.tx_holding = Some(value);
                } // holding full: the byte is lost (the firmware must wait for TX_EMPTY)
            }
            Self::STATUS => self.status = status::REG.apply_write(self.status, value),
            Self::CTRL => self.ctrl = ctrl::REG.apply_write(self.ctrl, value),
            Self::CHANNEL => self.channel = channel::REG.apply_write(self.channel, value),
            _ => {}
        }
    }

    fn advance_to(&mut self, now_t: Tstates) {
        self.now_t = self.now_t.max(now_t.min(crate::time::MAX_T).0);
        let now3 = self.now_t * 3;
        self.advance_tx(now3);
        self.advance_rx(now3);
    }

    fn next_event_t(&self) -> Option<Tstates> {
        let tx = self.tx_holding.map(|_| self.tx_busy_until.div_ceil(3));
        let bit = self.rx_pending.front().map(|b| (b.t.0 * 3 + HALF).div_ceil(3));
        let mark = self.mark_deadline().map(|m| m.div_ceil(3));
        [tx, bit, mark].into_iter().flatten().min().map(Tstates)
    }

    fn irq(&self) -> bool {
        let rx = RX_IE.get(self.ctrl) == 1 && RX_FULL.get(self.status) == 1;
        let tx = TX_IE.get(self.ctrl) == 1 && self.tx_holding.is_none();
        let err = ERR_IE.get(self.ctrl) == 1
            && (OVERRUN.get(self.status) | FRAMING.get(self.status)) == 1;
        rx || tx || err
    }
}

impl IrBit {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::IrBitState {
        crate::state::IrBitState { t: self.t.0, channel: self.channel, bit: self.bit }
    }

    /// The bit from a saved state.
    pub fn from_state(s: &crate::state::IrBitState) -> Self {
        IrBit { t: Tstates(s.t), channel: s.channel, bit: s.bit }
    }
}

impl IrModem {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::IrModemState {
        use crate::state::{IrFrameState, IrRxState, RxByteState};
        crate::state::IrModemState {
            now_t: self.now_t,
            ctrl: self.ctrl,
            channel: self.channel,
            status: self.status,
            rx_data: self.rx_data,
            tx_holding: self.tx_holding,
            tx_busy_until_thirds: self.tx_busy_until,
            tx_out: self.tx_out.iter().map(IrBit::state).collect(),
            rx_pending: self.rx_pending.iter().map(IrBit::state).collect(),
            rx: match self.rx {
                Rx::Idle => IrRxState::Idle,
                Rx::Frame { t0_thirds, next, shift } => IrRxState::Frame(IrFrameState {
                    start_thirds: t0_thirds,
                    next_bit: next,
                    shift,
                }),
            },
            last_carrier_t: self.last_carrier_t,
            rx_log: self
                .rx_log
                .iter()
                .map(|b| RxByteState {
                    t: b.t.0,
                    byte: b.byte,
                    framing_error: b.framing_error,
                    overrun: b.overrun,
                })
                .collect(),
        }
    }

    /// The modem from a saved state.
    pub fn from_state(s: &crate::state::IrModemState) -> Self {
        use crate::state::IrRxState;
        IrModem {
            now_t: s.now_t,
            ctrl: s.ctrl,
            channel: s.channel,
            status: s.status,
            rx_data: s.rx_data,
            tx_holding: s.tx_holding,
            tx_busy_until: s.tx_busy_until_thirds,
            tx_out: s.tx_out.iter().map(IrBit::from_state).collect(),
            rx_pending: s.rx_pending.iter().map(IrBit::from_state).collect(),
            rx: match &s.rx {
                IrRxState::Idle => Rx::Idle,
                IrRxState::Frame(f) => {
                    Rx::Frame { t0_thirds: f.start_thirds, next: f.next_bit, shift: f.shift }
                }
            },
            last_carrier_t: s.last_carrier_t,
            rx_log: s
                .rx_log
                .iter()
                .map(|b| RxByte {
                    t: Tstates(b.t),
                    byte: b.byte,
                    framing_error: b.framing_error,
                    overrun: b.overrun,
                })
                .collect(),
        }
    }
}
