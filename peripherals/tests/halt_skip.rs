//! A CPU in HALT wakes only at the devices' next events: a board that jumps from one
//! `next_event_t` to the next sees exactly the interrupts, never idles T-state by T-state.

use robo80_peripherals::intc::InterruptController;
use robo80_peripherals::sonar::{EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::timer::Timer;
use robo80_peripherals::Device;

#[test]
fn one_second_of_halt_with_a_10_hz_tick_and_pings_wakes_40_times() {
    let mut timer = Timer::new();
    let mut sonar = Sonar::new(FrontEnd::default(), 1);
    let mut intc = InterruptController::new(6);
    intc.write(0, 0x80, Tstates(0)); // VBASE = 8
    intc.write(1, 0b0000_1010, Tstates(0)); // sources 1 (sonar) and 3 (timer ch1)
    for set in SonarSet::ALL {
        sonar.set_echo_profile(set, EchoProfile::wall(400.0)).unwrap();
    }
    timer.write(1, 125, Tstates(0));
    timer.write(0, 0b0010_0001, Tstates(0)); // ch0: 4 ms, no interrupt
    timer.write(5, 25, Tstates(0));
    timer.write(4, 0b1100_0001, Tstates(0)); // ch1: IE, 25 x 4 ms = 100 ms
    sonar.write(0, 0x80, Tstates(0)); // sonar IE

    let end_t = 8_100_000; // 1 s and the tenth scan's three pings (3 x 18,700 T)
    let mut wakeups = Vec::new();
    let mut set = 0u8;
    loop {
        let next =
            [timer.next_event_t(), sonar.next_event_t()].into_iter().flatten().min().map(|t| t.0);
        let Some(t) = next.filter(|&t| t <= end_t) else { break };
        timer.advance_to(Tstates(t));
        sonar.advance_to(Tstates(t));
        intc.set_request(1, sonar.irq());
        intc.set_request(3, timer.channel_irq(1));
        if !intc.int_line() {
            continue;
        }
        let vector = intc.acknowledge();
        wakeups.push((t, vector));
        // the handlers: the tick starts the scan; each DONE starts the next set
        match vector {
            0x86 => {
                timer.write(7, 1, Tstates(t)); // clear ZC1
                set = 0;
                sonar.write(0, 0x80 | 0x04 | set, Tstates(t));
            }
            0x82 => {
                sonar.write(1, 0x40, Tstates(t)); // clear DONE
                set += 1;
                if set < 3 {
                    sonar.write(0, 0x80 | 0x04 | set, Tstates(t));
                }
            }
            v => panic!("unexpected vector {v:#04x}"),
        }
        intc.set_request(1, sonar.irq());
        intc.set_request(3, timer.channel_irq(1));
        intc.reti();
    }
    // 10 ticks (T = 0.8 M .. 8 M), each followed by three pings: 40 wake-ups.
    assert_eq!(wakeups.len(), 40);
    // tick n at n x 800,000 T; a 400 mm wall latches near 2 x 400 / 0.343 = 2332 us, so the
    // first ping of each scan ends about 18,700 T after the tick.
    assert_eq!(wakeups[0], (800_000, 0x86));
    assert_eq!(wakeups[1].1, 0x82);
    let dt = wakeups[1].0 - wakeups[0].0;
    assert!((18_600..18_800).contains(&dt), "{dt}");
}
