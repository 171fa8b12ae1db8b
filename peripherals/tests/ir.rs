//! IR modem and UART. Bit k of a frame that starts at T-state s lasts from
//! s + k * 20000/3 T (1 bit = 8e6/1200 = 6666 2/3 T), rounded down to a whole T-state.

use robo80_peripherals::ir::{IrBit, IrModem};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::Device;

const RX_FULL: u8 = 0x01;
const OVERRUN: u8 = 0x02;
const FRAMING: u8 = 0x04;
const TX_EMPTY: u8 = 0x08;
const TX_IDLE: u8 = 0x10;
const CARRIER: u8 = 0x20;

/// Hand-built 8N1 frame on `channel` starting at `t0`, with an explicit stop bit.
fn frame(t0: u64, channel: u8, byte: u8, stop: bool) -> Vec<IrBit> {
    let mut bits = vec![false];
    bits.extend((0..8).map(|i| byte >> i & 1 == 1));
    bits.push(stop);
    bits.into_iter()
        .enumerate()
        .map(|(k, bit)| IrBit { t: Tstates(t0 + (k as u64 * 20_000) / 3), channel, bit })
        .collect()
}

#[test]
fn transmitted_bits_of_0x55_by_hand() {
    let mut a = IrModem::new(2);
    a.write(IrModem::DATA, 0x55, Tstates(1_000));
    let bits = a.take_tx_bits();
    // start 0, data LSB first 1,0,1,0,1,0,1,0, stop 1
    let want: Vec<bool> = vec![false, true, false, true, false, true, false, true, false, true];
    assert_eq!(bits.iter().map(|b| b.bit).collect::<Vec<_>>(), want);
    // times: 1000 + floor(k * 6666.67): 1000, 7666, 14333, 21000, ..., 61000
    let t: Vec<u64> = bits.iter().map(|b| b.t.0).collect();
    assert_eq!(
        t,
        vec![1_000, 7_666, 14_333, 21_000, 27_666, 34_333, 41_000, 47_666, 54_333, 61_000]
    );
    assert!(bits.iter().all(|b| b.channel == 2));
    assert_eq!(
        a.read(IrModem::STATUS, Tstates(1_000)) & (TX_EMPTY | TX_IDLE),
        TX_EMPTY,
        "shifting"
    );
    // the frame ends at 1000 + 66,666.67: idle from T = 67,667
    assert_eq!(a.read(IrModem::STATUS, Tstates(67_666)) & TX_IDLE, 0);
    assert_eq!(a.read(IrModem::STATUS, Tstates(67_667)) & TX_IDLE, TX_IDLE);
}

#[test]
fn back_to_back_frames_do_not_drift() {
    // 30 bytes queued as fast as TX_EMPTY allows: frame n starts at 1000 + floor(n * 200000/3);
    // byte 29 at 1000 + 1,933,333.33 -> 1,934,333 (a float bit time of 6666.67 would drift).
    let mut a = IrModem::new(0);
    let mut t = 1_000;
    let mut sent = 0u8;
    a.write(IrModem::DATA, 0, Tstates(t));
    sent += 1;
    while sent < 30 {
        a.write(IrModem::DATA, sent, Tstates(t)); // into the holding register
        sent += 1;
        t = a.next_event_t().unwrap().0; // the holding register empties at the frame end
        a.advance_to(Tstates(t));
    }
    a.advance_to(Tstates(3_000_000));
    let bits = a.take_tx_bits();
    assert_eq!(bits.len(), 300);
    for n in 0..30u64 {
        assert_eq!(bits[(n * 10) as usize].t.0, 1_000 + n * 200_000 / 3, "start bit of frame {n}");
        assert!(!bits[(n * 10) as usize].bit);
    }
    assert_eq!(bits[290].t.0, 1_934_333);
}

#[test]
fn loopback_receive_sets_rx_full_at_mid_stop_bit_and_interrupts() {
    let mut a = IrModem::new(3);
    let mut b = IrModem::new(3);
    b.write(IrModem::CTRL, 0x01, Tstates(0)); // RX_IE
    a.write(IrModem::DATA, 0xA7, Tstates(1_000));
    b.receive_bits(&a.take_tx_bits());
    // stop bit starts at 61,000, sampled half a bit later: 61,000 + 3,333.33 -> T 64,334
    assert_eq!(
        b.next_event_t(),
        Some(Tstates(1_000 + 3_334)),
        "first sample: middle of the start bit"
    );
    b.advance_to(Tstates(64_333));
    assert_eq!(b.read(IrModem::STATUS, Tstates(64_333)) & RX_FULL, 0);
    assert!(!b.irq());
    b.advance_to(Tstates(64_334));
    assert!(b.irq());
    let st = b.read(IrModem::STATUS, Tstates(64_334));
    assert_eq!(st & (RX_FULL | FRAMING | OVERRUN | CARRIER), RX_FULL | CARRIER);
    assert_eq!(b.read(IrModem::DATA, Tstates(64_400)), 0xA7);
    assert!(!b.irq(), "reading DATA clears RX_FULL");
    // carrier gone 1.5 bit times after the last bit started: 61,000 + 10,000 = 71,000
    assert_eq!(b.read(IrModem::STATUS, Tstates(70_999)) & CARRIER, CARRIER);
    assert_eq!(b.read(IrModem::STATUS, Tstates(71_000)) & CARRIER, 0);
}

#[test]
fn corrupted_stop_bit_is_a_framing_error() {
    let mut b = IrModem::new(0);
    b.receive_bits(&frame(500, 0, 0x3C, false));
    b.advance_to(Tstates(200_000));
    let st = b.read(IrModem::STATUS, Tstates(200_000));
    assert_eq!(st & (RX_FULL | FRAMING), RX_FULL | FRAMING);
    assert_eq!(
        b.read(IrModem::DATA, Tstates(200_000)),
        0x3C,
        "the byte is still delivered, as on an 8250"
    );
    b.write(IrModem::STATUS, FRAMING, Tstates(200_000)); // W1C
    assert_eq!(b.read(IrModem::STATUS, Tstates(200_000)) & FRAMING, 0);
}

#[test]
fn unread_byte_overwritten_is_an_overrun() {
    let mut b = IrModem::new(0);
    b.write(IrModem::CTRL, 0x04, Tstates(0)); // ERR_IE
    let mut bits = frame(0, 0, 0x11, true);
    bits.extend(frame(70_000, 0, 0x22, true));
    b.receive_bits(&bits);
    b.advance_to(Tstates(200_000));
    let st = b.read(IrModem::STATUS, Tstates(200_000));
    assert_eq!(st & (RX_FULL | OVERRUN), RX_FULL | OVERRUN);
    assert!(b.irq());
    assert_eq!(b.read(IrModem::DATA, Tstates(200_000)), 0x22);
    assert!(b.rx_log()[1].overrun);
}

#[test]
fn receiver_hears_only_its_tuned_channel_and_can_scan() {
    let mut b = IrModem::new(0);
    b.receive_bits(&frame(0, 4, 0x44, true));
    b.advance_to(Tstates(100_000));
    assert_eq!(
        b.read(IrModem::STATUS, Tstates(100_000)) & (RX_FULL | CARRIER),
        0,
        "channel 4 (400 kHz) ignored"
    );
    b.write(IrModem::CHANNEL, 0x80 | 4, Tstates(100_000)); // RX_CH = 4
    b.receive_bits(&frame(110_000, 4, 0x45, true));
    b.receive_bits(&frame(110_000, 1, 0x99, true)); // another robot at the same time
    b.advance_to(Tstates(300_000));
    assert_eq!(b.read(IrModem::DATA, Tstates(300_000)), 0x45);
    assert_eq!(b.rx_log().len(), 1);
}

#[test]
fn missing_bits_read_as_mark() {
    // Only the start bit and data bits 0..3 arrive (the robot drove out of range): the rest of
    // the frame is mark (1), so the byte reads 0xF0 | low nibble and the stop bit is fine.
    let mut b = IrModem::new(0);
    let bits: Vec<IrBit> = frame(0, 0, 0x05, true).into_iter().take(5).collect();
    b.receive_bits(&bits);
    b.advance_to(Tstates(100_000));
    assert_eq!(b.read(IrModem::STATUS, Tstates(100_000)) & (RX_FULL | FRAMING), RX_FULL);
    assert_eq!(b.read(IrModem::DATA, Tstates(100_000)), 0xF5);
}

#[test]
fn a_frame_with_any_bit_flipped_on_the_link_is_not_received_intact() {
    // The link's errors are the world's (one mechanism): here the test flips each bit with
    // probability 0.01 before the receiver sees it. Frames 30 bit times apart, so every
    // frame resynchronises. A frame arrives intact when none of its 10 bits flips:
    // 0.99^10 = 0.9044, s.e. sqrt(0.9044*0.0956/4000) = 0.0047.
    let mut b = IrModem::new(0);
    let mut rng = robo80_peripherals::rng::stream(99, 1);
    let n = 4_000u64;
    let mut good = 0;
    for k in 0..n {
        let t0 = k * 200_000;
        let byte = (k % 251) as u8;
        let mut bits = frame(t0, 0, byte, true);
        for bit in &mut bits {
            bit.bit ^= robo80_peripherals::rng::uniform01(&mut rng) < 0.01;
        }
        b.receive_bits(&bits);
        b.advance_to(Tstates(t0 + 199_999));
        let _ = b.read(IrModem::DATA, Tstates(t0 + 199_999)); // keep RX_FULL clear
        let stop_sample = t0 + 63_334; // 9.5 bits after the start, rounded up
        if b.rx_log().iter().any(|r| r.t.0 == stop_sample && r.byte == byte && !r.framing_error) {
            good += 1;
        }
    }
    let frac = good as f64 / n as f64;
    assert!((frac - 0.9044).abs() < 0.019, "{frac}"); // 4 s.e.
}

#[test]
fn holding_register_full_drops_the_third_byte() {
    let mut a = IrModem::new(0);
    a.write(IrModem::DATA, 1, Tstates(0)); // shift register
    a.write(IrModem::DATA, 2, Tstates(0)); // holding register
    assert_eq!(a.read(IrModem::STATUS, Tstates(0)) & TX_EMPTY, 0);
    a.write(IrModem::DATA, 3, Tstates(0)); // lost
    a.advance_to(Tstates(1_000_000));
    let bits = a.take_tx_bits();
    assert_eq!(bits.len(), 20);
    // TX_IE interrupts while the holding register is empty
    a.write(IrModem::CTRL, 0x02, Tstates(1_000_000));
    assert!(a.irq());
    // TX_EN = 0: the UART shifts but no carrier, so no bits
    a.write(IrModem::CHANNEL, 0x00, Tstates(1_000_000));
    a.write(IrModem::DATA, 9, Tstates(1_000_000));
    assert!(a.take_tx_bits().is_empty());
}
