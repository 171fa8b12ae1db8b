//! Cross-talk between near robots within one quantum: a pulse from a transmitter closer than
//! one quantum's flight (3,232 T, 138.6 mm) reaches a set already listening before the
//! quantum ends, and is heard as if the sender's ping had been known from the start
//! (`Sim::run_machines`, `NearField`). Before, that part was not heard (the lockstep's
//! latency bound, 137 mm).

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::time::Tstates;
use robo80_emu::trace::probe::{Flow, Probe, Stopped};
use robo80_emu::world::crosstalk::SOUND_MM_PER_T;

/// Two learning robots nose to nose on the x axis, their forward transducers (on the front
/// face, 100 mm ahead of the rear axle) `gap_mm` apart, each running `roms/ping_soon.asm`
/// (one ping of the forward set after `mode` x 122 T). `swap` lists B first.
fn nose_to_nose(gap_mm: f64, mode_a: u8, mode_b: u8, swap: bool, threads: usize) -> Sim {
    let rom = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/roms/ping_soon.asm");
    let robot = |mode: u8, ch: u8, x: f64, heading: f64| {
        format!(
            "[[robot]]\nkind = \"learning\"\nrom = {rom:?}\nmode = {mode}\nir_channel = {ch}\n\
             x_mm = {x:?}\ny_mm = 0.0\nheading_deg = {heading:?}\narena = 0\n"
        )
    };
    let a = robot(mode_a, 0, 0.0, 0.0);
    let b = robot(mode_b, 1, 200.0 + gap_mm, 180.0);
    let (first, second) = if swap { (b, a) } else { (a, b) };
    let toml = format!(
        "seed = 9\nduration_s = 1.0\n[[arena]]\nshape = \"rect\"\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n{first}{second}"
    );
    let sc = Scenario::parse(&toml, "near.toml").unwrap();
    Sim::new(&sc, SimOptions { threads, ..SimOptions::default() }).unwrap()
}

/// What robot `r`'s one ping did: (start T-state, latched count, DONE T-state).
fn ping_of(sim: &Sim, r: usize) -> (u64, u16, u64) {
    assert_eq!(sim.robots[r].read_u16("pinged").map(|v| v & 0xFF), Some(1), "robot {r}");
    let Machine::Learning(m) = &sim.robots[r].machine else { panic!("robot {r}") };
    let p = m.hw.sonar.last_ping().expect("a ping");
    assert_eq!(sim.robots[r].read_u16("count"), Some(p.count), "robot {r}");
    (p.start_t.0, p.count, p.done_t.0)
}

fn run_ms(sim: &mut Sim, ms: u64) {
    sim.run_until(Tstates::from_ms(ms), |_| {});
}

/// The tick on which a set latches a direct pulse, by hand from the front end's equations
/// (docs/hardware.md, peripherals' acoustics.rs): the pulse reaches the receiver `a_t` after
/// the set's own ping started; over a path of `d_mm` on both axes it is
/// `200 mV x 10^(-1.3 dB/m x d / 20) / d[m]` (the echo units' 200 mV per unit), rising as
/// `A (1 - e^(-s/20 us))` and clipped at 845 mV, on top of the set's transmit ringing
/// `400 mV e^(-(t - 200 us)/50 us)`, against the threshold `20 + 1980 e^(-t/200 us)` mV.
/// Over the few us of the rise the threshold and the ringing are taken as at the arrival
/// (they move by under 3 %), so the comparator fires `s = -20 ln(1 - (V - ring)/A)` us after
/// the arrival, on the first 4 us tick past it.
fn latch_tick(a_t: f64, d_mm: f64) -> (u16, f64) {
    let a_us = a_t / 8.0;
    let amp = 200.0 * 10f64.powf(-1.3 * (d_mm / 1000.0) / 20.0) / (d_mm / 1000.0);
    let threshold = 20.0 + 1980.0 * (-a_us / 200.0).exp();
    let ring = 400.0 * (-(a_us - 200.0) / 50.0).exp();
    let s_us = -20.0 * (1.0 - (threshold - ring) / amp).ln();
    (((a_us + s_us) / 4.0).floor() as u16 + 1, s_us)
}

#[test]
fn nose_to_nose_robots_hear_pings_sent_within_the_quantum() {
    // A (mode 0) pings about 80 T after reset, B (mode 3) about 3 x 122 T later: both in
    // the first quantum (0..3,200 T). Transducers 100 mm apart: each pulse flies
    // 100 / 0.042875 = 2,332.4 T, so B's reaches A at about 80 + 366 + 2,332 = 2,778 T and
    // A's reaches B at about 2,412 T, both before the quantum's end (the old bound: not
    // heard; A then latched B's body, 100 mm, about tick 146, and B likewise).
    //
    // A: the pulse arrives lead + 2,332.4 T = about 2,698 T (337 us) after A's ping
    // started, at an apparent (100 + c lead) / 2 = 57.8 mm. Amplitude 200 x 0.98515 / 0.1
    // = 1970.3 mV; threshold 20 + 1980 e^(-1.687) = 386.6 mV, ringing 400 e^(-2.74) =
    // 25.8 mV: s = -20 ln(1 - 360.8 / 1970.3) = 4.05 us, tick floor(341.3 / 4) + 1 = 86.
    // B: A's pulse arrives 2,332.4 - lead = about 1,966 T (245.8 us) after B's ping:
    // threshold 598.5 mV, ringing 160.4 mV, s = 5.00 us, tick floor(250.8 / 4) + 1 = 63.
    let mut sim = nose_to_nose(100.0, 0, 3, false, 1);
    run_ms(&mut sim, 5);
    let (ta, ca, _) = ping_of(&sim, 0);
    let (tb, cb, _) = ping_of(&sim, 1);
    let lead = (tb - ta) as f64;
    assert!(ta < 3_200 && tb < 3_200 && (300.0..500.0).contains(&lead), "pings at {ta}, {tb}");
    let d = 100.0;
    let flight = d / SOUND_MM_PER_T;
    assert!(tb as f64 + flight < 3_200.0, "B's pulse reaches A within the quantum");
    let (tick_a, s_a) = latch_tick(lead + flight, d);
    let (tick_b, s_b) = latch_tick(flight - lead, d);
    println!(
        "lead {lead} T: A latched {ca} (by hand {tick_a}, {s_a:.2} us after arrival), \
         B latched {cb} (by hand {tick_b}, {s_b:.2} us)"
    );
    // One tick's leeway: the threshold's fall over the rise moves the crossing under 0.3 us.
    assert!(ca == tick_a || ca == tick_a + 1, "A latched {ca}, the pulse by hand {tick_a}");
    assert!(cb == tick_b || cb == tick_b + 1, "B latched {cb}, the pulse by hand {tick_b}");
}

#[test]
fn the_robots_order_and_the_thread_count_do_not_matter() {
    // The same two robots listed B first: the same pings, counts and DONE times for each.
    let mut ab = nose_to_nose(100.0, 0, 3, false, 1);
    let mut ba = nose_to_nose(100.0, 0, 3, true, 1);
    let mut two = nose_to_nose(100.0, 0, 3, false, 2);
    for s in [&mut ab, &mut ba, &mut two] {
        run_ms(s, 5);
    }
    assert_eq!(ping_of(&ab, 0), ping_of(&ba, 1), "A");
    assert_eq!(ping_of(&ab, 1), ping_of(&ba, 0), "B");
    for r in 0..2 {
        assert_eq!(format!("{:?}", ab.robots[r].machine), format!("{:?}", two.robots[r].machine));
    }
}

/// Stops the run every `every` steps.
struct Every {
    every: u32,
    n: u32,
}

impl Probe for Every {
    fn after(
        &mut self,
        _cpu: &robo80_emu::Z80,
        _hw: &robo80_emu::board::LearnerHardware,
        _cycles: &[robo80_emu::trace::BusEvent],
    ) -> Flow {
        self.n += 1;
        if self.n % self.every == 0 {
            Flow::Stop
        } else {
            Flow::Go
        }
    }
}

#[test]
fn a_probed_robot_runs_as_a_plain_run_near_another() {
    // Probing robot 0 (A) and stopping every 7 steps leaves quanta open with A part-run: A
    // must run knowing B's ping before B has run (the quantum looked ahead), and both end
    // as in a plain run, bit for bit.
    for probed in [0, 1] {
        // 12 quanta: a probed run stops at `until`, a plain one at the next quantum's end.
        let until = Tstates(12 * 3_200);
        let mut plain = nose_to_nose(100.0, 0, 3, false, 1);
        plain.run_until(until, |_| {});
        let mut sim = nose_to_nose(100.0, 0, 3, false, 1);
        let mut probe = Every { every: 7, n: 0 };
        while sim.run_probed(probed, until, &mut probe) == Stopped::Probe {}
        for r in 0..2 {
            let (a, b) =
                (format!("{:?}", plain.robots[r].machine), format!("{:?}", sim.robots[r].machine));
            let at = a.bytes().zip(b.bytes()).position(|(x, y)| x != y);
            let show =
                |s: &str| at.map(|k| s[k.saturating_sub(200)..(k + 200).min(s.len())].to_string());
            assert!(
                a == b,
                "probing {probed}: robot {r}: plain {:?}\nprobed {:?}",
                show(&a),
                show(&b)
            );
        }
        assert_eq!(ping_of(&plain, 0), ping_of(&sim, 0));
    }
}
