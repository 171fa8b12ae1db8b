//! The learning robot: Z80 + EPROM + RAM + the devices on their ports.
//!
//! The port map and the interrupt chain are the tables of
//! [`robo80_peripherals::portmap`]: a 74HC138 on A6..A4 selects a 16-port block, A3..A0 are
//! the device's register offset; ports 80h-FFh select nothing and read FFh. The Z80 puts the
//! port number on A7..A0 (A15..A8 carry A or B, ignored by this decoder).
//!
//! Interrupts (IM 2): the devices' request lines feed the daisy chain; the chain drives /INT
//! and answers the acknowledge cycle with the vector; the board watches opcode fetches for
//! RETI (ED 4D) and tells the chain, as Z80-family peripherals do by decoding the data bus.
//!
//! Time: devices are advanced lazily, at the T-state of each port access and whenever the
//! CPU samples /INT; between device events the line cannot change, so sampling it costs a
//! comparison. A CPU in HALT skips straight to the next device event, and one in a polling
//! loop proved idle skips whole turns of it ([`super::spin`]).

use super::memory::{self, Region, RAM_SIZE, ROM_SIZE};
use super::spin::{self, Recorder, Turn};
use super::{BoardError, Surroundings};
use crate::bus::{Bus, Cycle};
use crate::time::Tstates;
use crate::trace::probe::{Flow, Probe, Stopped};
use crate::trace::{BusEvent, BusTrace, TraceFilter};
use crate::z80::Z80;
use robo80_peripherals::intc::InterruptController;
use robo80_peripherals::ir::IrModem;
use robo80_peripherals::motor::driver::MotorDriver;
use robo80_peripherals::panel::Panel;
use robo80_peripherals::portmap::{self, DeviceId, IRQ_DEVICES, LEARNER_IRQS};
use robo80_peripherals::sonar::{self as sonar_regs, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::timer::Timer;
use robo80_peripherals::Device;

/// `$body` with `$d` bound to the field of `$hw` that device `$id` is (`mut $hw` for a
/// mutable borrow): the one place that joins the port map's [`DeviceId`]s to the board's
/// parts.
macro_rules! with_device {
    (mut $hw:expr, $id:expr, $d:ident => $body:expr) => {
        match $id {
            DeviceId::Intc => {
                let $d = &mut $hw.intc;
                $body
            }
            DeviceId::Timer => {
                let $d = &mut $hw.timer;
                $body
            }
            DeviceId::Sonar => {
                let $d = &mut $hw.sonar;
                $body
            }
            DeviceId::Motor => {
                let $d = &mut $hw.motors;
                $body
            }
            DeviceId::Ir => {
                let $d = &mut $hw.ir;
                $body
            }
            DeviceId::Panel => {
                let $d = &mut $hw.panel;
                $body
            }
        }
    };
    ($hw:expr, $id:expr, $d:ident => $body:expr) => {
        match $id {
            DeviceId::Intc => {
                let $d = &$hw.intc;
                $body
            }
            DeviceId::Timer => {
                let $d = &$hw.timer;
                $body
            }
            DeviceId::Sonar => {
                let $d = &$hw.sonar;
                $body
            }
            DeviceId::Motor => {
                let $d = &$hw.motors;
                $body
            }
            DeviceId::Ir => {
                let $d = &$hw.ir;
                $body
            }
            DeviceId::Panel => {
                let $d = &$hw.panel;
                $body
            }
        }
    };
}

/// How a learning robot is built and set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LearnerConfig {
    /// The four mode-select switches (bits 3..0).
    pub switches: u8,
    /// The IR carrier channel the robot transmits and first listens on (0..=4).
    pub ir_channel: u8,
    /// Seed of the robot's random streams (sonar noise, motor mismatch, power-on RAM).
    pub seed: u64,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig { switches: 0, ir_channel: 0, seed: 1 }
    }
}

/// Everything on the board but the CPU: memory and devices. Implements [`Bus`] together with
/// a [`Surroundings`] (see [`LearnerBus`]).
#[derive(Clone, Debug)]
pub struct LearnerHardware {
    pub(crate) rom: Box<[u8]>,
    pub(crate) ram: Box<[u8]>,
    pub intc: InterruptController,
    pub timer: Timer,
    pub sonar: Sonar,
    pub motors: MotorDriver,
    pub ir: IrModem,
    pub panel: Panel,
    /// Writes to the EPROM's addresses (ignored by the chip): a firmware bug worth seeing.
    pub rom_writes: u64,
    /// Port accesses (or all cycles) with their T-states, when enabled.
    pub trace: Option<BusTrace>,
    pub(crate) last_fetch_was_ed: bool,
    /// The /INT line is known not to change before this T-state (unless a port is touched).
    pub(crate) int_valid_until: Tstates,
    pub(crate) int_level: bool,
}

/// The CPU's view of the board during a run: the hardware plus the world around it.
///
/// The world is a trait object, not a type parameter: the board asks it for echoes only at a
/// ping's start (tens of times a second), and so the core's step over this bus is compiled
/// once, here, not again in every crate that runs a learner with a world of its own (each
/// test binary did, a minute of the build each with one codegen unit).
pub struct LearnerBus<'a> {
    pub hw: &'a mut LearnerHardware,
    pub env: &'a mut dyn Surroundings,
    /// A stable port was read (see [`super::spin`]): the run may try to skip a polling loop.
    stable_read: bool,
}

impl<'a> LearnerBus<'a> {
    pub fn new(hw: &'a mut LearnerHardware, env: &'a mut dyn Surroundings) -> Self {
        LearnerBus { hw, env, stable_read: false }
    }
}

/// A learning robot's electronics.
#[derive(Clone, Debug)]
pub struct LearningRobot {
    pub cpu: Z80,
    pub hw: LearnerHardware,
}

impl LearnerHardware {
    fn new(rom: &[u8], cfg: &LearnerConfig) -> Result<Self, BoardError> {
        if rom.len() > ROM_SIZE {
            return Err(BoardError::RomTooBig { len: rom.len(), max: ROM_SIZE });
        }
        if cfg.ir_channel > 4 {
            return Err(BoardError::BadChannel(cfg.ir_channel));
        }
        // Unprogrammed EPROM cells read FFh (RST 38h).
        let mut image = vec![0xFF; ROM_SIZE].into_boxed_slice();
        image[..rom.len()].copy_from_slice(rom);
        Ok(LearnerHardware {
            rom: image,
            ram: power_on_ram(cfg.seed),
            intc: InterruptController::new(LEARNER_IRQS.len()),
            timer: Timer::new(),
            sonar: Sonar::new(FrontEnd::default(), cfg.seed),
            motors: MotorDriver::seeded(cfg.seed),
            ir: IrModem::new(cfg.ir_channel),
            panel: Panel::new(cfg.switches & 0x0F),
            rom_writes: 0,
            trace: None,
            last_fetch_was_ed: false,
            int_valid_until: Tstates::ZERO,
            int_level: false,
        })
    }

    /// The byte at `addr` as the CPU would read it, without side effects.
    pub fn peek(&self, addr: u16) -> u8 {
        match memory::region(addr) {
            Region::Rom => self.rom[addr as usize],
            Region::Ram => self.ram[(addr as usize) & (RAM_SIZE - 1)],
        }
    }

    /// Writes RAM directly (a debugger's poke); ROM addresses are left alone.
    pub fn poke(&mut self, addr: u16, value: u8) {
        if memory::region(addr) == Region::Ram {
            self.ram[(addr as usize) & (RAM_SIZE - 1)] = value;
        }
    }

    /// ROM and RAM lengths (bytes), for checking a restored snapshot.
    pub fn memory_sizes(&self) -> (usize, usize) {
        (self.rom.len(), self.ram.len())
    }

    /// The first device field of a restored snapshot the board cannot run with, as
    /// (field path below `hw`, reason).
    pub fn check_state(&self) -> Result<(), (String, String)> {
        for k in 0..2 {
            if let Some(c) = self.motors.channel(k) {
                super::check_motor(c, robo80_peripherals::motor::Pwm::LEARNER)
                    .map_err(|why| (format!("motors.channels[{k}]"), why))?;
            }
        }
        Ok(())
    }

    /// The RAM, from 8000h.
    pub fn ram(&self) -> &[u8] {
        &self.ram
    }

    /// The bus's latches as a snapshot saves them: (the last opcode fetched was EDh, /INT is
    /// known not to change before this T-state, the /INT level).
    pub fn bus_latches(&self) -> (bool, u64, bool) {
        (self.last_fetch_was_ed, self.int_valid_until.0, self.int_level)
    }

    /// The device `id` selects.
    #[inline(always)]
    pub fn device(&self, id: DeviceId) -> &dyn Device {
        with_device!(self, id, d => d)
    }

    /// The device `id` selects, to read, write or advance.
    #[inline(always)]
    pub fn device_mut(&mut self, id: DeviceId) -> &mut dyn Device {
        with_device!(mut self, id, d => d)
    }

    /// Reads `offsets` of device `id` at `t` from a copy of it: a read that clears a flag
    /// clears it in the copy only (a debugger's peek).
    pub fn peek_registers(&self, id: DeviceId, offsets: &[u8], t: Tstates) -> Vec<u8> {
        fn read_all(mut d: impl Device, offsets: &[u8], t: Tstates) -> Vec<u8> {
            offsets.iter().map(|&o| d.read(o, t)).collect()
        }
        with_device!(self, id, d => read_all(d.clone(), offsets, t))
    }

    /// Brings every device that can interrupt ([`IRQ_DEVICES`]) to `t` and copies their
    /// request lines into the daisy chain. (The others catch up when touched.)
    fn sync_devices(&mut self, t: Tstates) {
        for id in IRQ_DEVICES {
            with_device!(mut self, id, d => d.advance_to(t));
        }
        self.update_requests();
        self.int_valid_until = self.next_event_t().unwrap_or(Tstates::MAX);
    }

    /// Copies the devices' request lines (as of their own time) into the chain, wired as
    /// [`LEARNER_IRQS`] says: chain position `source` is line `line` of `device`.
    fn update_requests(&mut self) {
        for q in &LEARNER_IRQS {
            let level = with_device!(self, q.device, d => d.irq_line(q.line));
            self.intc.set_request(q.source as usize, level);
        }
        self.int_level = self.intc.int_line();
    }

    /// After a port access to `dev`: its request lines and next event may have changed; the
    /// others' have not. Devices that cannot change /INT are done.
    fn after_access(&mut self, dev: DeviceId) {
        if !dev.drives_int() {
            return;
        }
        let next = with_device!(self, dev, d => d.next_event_t());
        self.update_requests();
        if let Some(e) = next {
            self.int_valid_until = self.int_valid_until.min(e);
        }
    }

    /// Bits arriving at the photodiodes from outside. They may bring the receiver's next event
    /// forward, so the cached "no /INT change before" time is pulled in with them (else a busy
    /// CPU would not see the byte until some other device's event).
    pub fn receive_ir_bits(&mut self, bits: &[robo80_peripherals::ir::IrBit]) {
        self.ir.receive_bits(bits);
        if let Some(e) = self.ir.next_event_t() {
            self.int_valid_until = self.int_valid_until.min(e);
        }
    }

    /// Late echoes for the listening set (see [`super::Board::hear_late`]): the sonar reruns
    /// its comparator; its DONE may move, so the cached "no /INT change before" time is made
    /// again as the end of `run_until` made it.
    pub fn hear_late(&mut self, set: SonarSet, echoes: &[robo80_peripherals::sonar::Echo]) {
        if self.sonar.active_ping().is_some_and(|p| p.set == set)
            && self.sonar.add_late_echoes(echoes).is_ok_and(|n| n > 0)
        {
            self.int_valid_until = self.next_event_t().unwrap_or(Tstates::MAX);
        }
    }

    /// The earliest T-state at which a device changes something the CPU can see.
    pub fn next_event_t(&self) -> Option<Tstates> {
        IRQ_DEVICES.into_iter().filter_map(|id| with_device!(self, id, d => d.next_event_t())).min()
    }

    #[inline]
    fn record(&mut self, t: Tstates, cycle: Cycle, addr: u16, value: u8) {
        if let Some(trace) = &mut self.trace {
            trace.record(BusEvent { t, cycle, addr, value });
        }
    }

    #[inline(always)]
    fn mem_read(&self, addr: u16) -> u8 {
        self.peek(addr)
    }

    /// An `IN`: the port map decodes A7..A0 (A15..A8 are not decoded).
    fn port_read(&mut self, port: u16, t: Tstates) -> u8 {
        let Some((dev, offset)) = portmap::decode(port as u8) else {
            return 0xFF;
        };
        // Static dispatch (each arm calls its own type's `read`): this is every IN.
        let v = with_device!(mut self, dev, d => Device::read(d, offset, t));
        self.after_access(dev);
        v
    }

    /// An `OUT`. A ping's outcome is fixed by what the set hears from the moment it starts,
    /// so a write that sets the sonar's `CTRL.START` first asks the world for that set's echo
    /// profile at this T-state.
    fn port_write(&mut self, env: &mut dyn Surroundings, port: u16, value: u8, t: Tstates) {
        let Some((dev, offset)) = portmap::decode(port as u8) else {
            return;
        };
        if dev == DeviceId::Sonar
            && offset == sonar_regs::ctrl::REG.offset
            && sonar_regs::ctrl::START.get(value) == 1
        {
            let set = SonarSet::from_index(sonar_regs::ctrl::SET.get(value));
            // A START while a ping is under way is ignored by the controller: no ping.
            if let Some(set) = set.filter(|_| self.sonar.can_start(t)) {
                env.ping(set, t);
                let profile = env.echo_profile(set, t);
                // An invalid profile from the world keeps the old one.
                let _ = self.sonar.set_echo_profile(set, profile);
            }
        }
        with_device!(mut self, dev, d => Device::write(d, offset, value, t));
        self.after_access(dev);
    }
}

/// The 62256's contents at power-on: each cell settles by the mismatch of its transistors
/// (plus noise), so the pattern differs between chips and between power-ons (Holcomb,
/// Burleson and Fu, "Initializing SRAM to a random state", 2007). Modelled as uniform random
/// bytes from the robot's own stream; firmware that needs zeros clears RAM, as real firmware
/// must (the learner seeds its random numbers from these contents, docs/learner.md).
fn power_on_ram(seed: u64) -> Box<[u8]> {
    use rand_core::RngCore;
    let mut ram = vec![0; RAM_SIZE].into_boxed_slice();
    robo80_peripherals::rng::stream(seed, robo80_peripherals::rng::SRAM_POWER_ON)
        .fill_bytes(&mut ram);
    ram
}

impl Bus for LearnerBus<'_> {
    // Always: left to LLVM, the opcode fetch stayed a call from the core's loop (every M1,
    // about 11 of its 28 host instructions the call's own); inlined, the default run takes
    // 1.8 % fewer instructions and the loop grows 98 -> 105 KB. The same for `read` and
    // `write` took 0.4 % more off and doubled the loop (189 KB) for no gain in time.
    #[inline(always)]
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
        let hw = &mut *self.hw;
        let op = hw.mem_read(addr);
        // RETI is ED 4D in two opcode fetches: the daisy chain ends the service it sees.
        if hw.last_fetch_was_ed && op == 0x4D {
            hw.intc.reti();
            hw.int_level = hw.intc.int_line();
        }
        hw.last_fetch_was_ed = op == 0xED;
        hw.record(t, Cycle::Fetch, addr, op);
        op
    }

    #[inline]
    fn read(&mut self, addr: u16, t: Tstates) -> u8 {
        let v = self.hw.mem_read(addr);
        self.hw.record(t, Cycle::MemRead, addr, v);
        v
    }

    #[inline]
    fn write(&mut self, addr: u16, value: u8, t: Tstates) {
        let hw = &mut *self.hw;
        match memory::region(addr) {
            Region::Rom => hw.rom_writes += 1,
            Region::Ram => hw.ram[(addr as usize) & (RAM_SIZE - 1)] = value,
        }
        hw.record(t, Cycle::MemWrite, addr, value);
    }

    fn input(&mut self, port: u16, t: Tstates) -> u8 {
        self.stable_read |= spin::stable_port(port).is_some();
        let v = self.hw.port_read(port, t);
        self.hw.record(t, Cycle::IoRead, port, v);
        v
    }

    fn output(&mut self, port: u16, value: u8, t: Tstates) {
        self.hw.port_write(self.env, port, value, t);
        self.hw.record(t, Cycle::IoWrite, port, value);
    }

    fn int_ack(&mut self, t: Tstates) -> u8 {
        let hw = &mut *self.hw;
        hw.sync_devices(t);
        let v = hw.intc.acknowledge();
        hw.int_level = hw.intc.int_line();
        hw.record(t, Cycle::IntAck, 0, v);
        v
    }

    #[inline]
    fn int_line(&mut self, t: Tstates) -> bool {
        let hw = &mut *self.hw;
        if t >= hw.int_valid_until {
            hw.sync_devices(t);
        }
        hw.int_level
    }
}

impl LearningRobot {
    /// A robot running `rom` (at most 32 KiB, the rest of the EPROM reads FFh).
    pub fn new(rom: &[u8], cfg: LearnerConfig) -> Result<Self, BoardError> {
        let mut cpu = Z80::new();
        cpu.reset();
        Ok(LearningRobot { cpu, hw: LearnerHardware::new(rom, &cfg)? })
    }

    /// Runs one CPU step (see [`Z80::step`]).
    pub fn step<S: Surroundings>(&mut self, env: &mut S) -> u32 {
        self.step_in(env)
    }

    // The generic entry points above and below only turn the world into a trait object:
    // the bodies (and the core's step over `LearnerBus`) are compiled once, in this crate.
    // The single-step and probed paths share the core's out-of-line step; the hot loop of
    // `run_until_in` keeps its own inlined copy.
    fn step_in(&mut self, env: &mut dyn Surroundings) -> u32 {
        let mut bus = LearnerBus::new(&mut self.hw, env);
        self.cpu.step_out_of_line(&mut bus)
    }

    /// Runs until the CPU clock reaches `until`; the last instruction may end past it. A CPU in
    /// HALT skips whole 4 T NOP cycles up to the next device event or `until`; a CPU in a
    /// polling loop proved idle skips whole turns of it the same way ([`super::spin`]).
    pub fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S) {
        self.run_until_with(until, env, true);
    }

    /// [`LearningRobot::run_until`] with its accelerators on or off (off: every turn of a
    /// polling loop stepped, and a HALT brings the devices up to date before every skip; the
    /// reference the accelerators are tested against). Returns the turns skipped.
    pub fn run_until_with<S: Surroundings>(
        &mut self,
        until: Tstates,
        env: &mut S,
        spin: bool,
    ) -> u64 {
        self.run_until_in(until, env, spin)
    }

    fn run_until_in(&mut self, until: Tstates, env: &mut dyn Surroundings, spin: bool) -> u64 {
        let mut skipped = 0;
        while self.cpu.t < until {
            if self.cpu.regs.halted {
                self.skip_idle(until, spin);
                if self.cpu.t >= until {
                    break;
                }
            }
            let mut bus = LearnerBus::new(&mut self.hw, &mut *env);
            self.cpu.step(&mut bus);
            if bus.stable_read && spin && self.hw.trace.is_none() {
                skipped += self.skip_spin(until, env);
            }
        }
        self.hw.sync_devices(self.cpu.t);
        skipped
    }

    /// Right after a step that read a stable port: runs one more turn of the loop through a
    /// [`Recorder`] and, if it proves a fixed point, accounts for every further turn that ends
    /// before anything the loop reads can change (see [`super::spin`]); how many.
    #[inline(never)]
    fn skip_spin(&mut self, until: Tstates, env: &mut dyn Surroundings) -> u64 {
        let Some(turn) = self.prove_turn(until, env) else {
            return 0;
        };
        let now = self.cpu.t;
        let mut horizon = self.hw.int_valid_until.min(until);
        for &(_, _, dev) in &turn.reads[..turn.n_reads] {
            if let Some(e) = self.hw.device(dev).next_event_t() {
                horizon = horizon.min(e);
            }
        }
        // Every skipped turn's last /INT sample (its end - 1) and reads come before `horizon`.
        let n = horizon.saturating_sub(now).0 / turn.period_t;
        if n == 0 {
            return 0;
        }
        // The devices as the last skipped turn leaves them: its reads, at their T-states.
        let shift_t = n * turn.period_t;
        for &(port, t, _) in &turn.reads[..turn.n_reads] {
            self.hw.port_read(port, Tstates(t + shift_t));
        }
        self.cpu.skip_loop_iterations(n, turn.period_t, turn.m1);
        n
    }

    /// Steps on from PC `p` (just after a stable read) through a [`Recorder`] until a step that
    /// reads a stable port ends at `p` again; the turn, if it is a fixed point.
    fn prove_turn(&mut self, until: Tstates, env: &mut dyn Surroundings) -> Option<Turn> {
        let before = self.cpu.clone();
        let mut bus = LearnerBus::new(&mut self.hw, env);
        let mut rec = Recorder::new(&mut bus);
        for _ in 0..spin::MAX_STEPS {
            if self.cpu.t >= until || self.cpu.regs.halted {
                return None;
            }
            rec.stable_read = false;
            self.cpu.step(&mut rec);
            if rec.spoiled {
                return None;
            }
            if rec.stable_read && self.cpu.regs.pc == before.regs.pc {
                let (period_t, m1) = spin::fixed_point(&before, &self.cpu)?;
                return Some(Turn { period_t, m1, reads: rec.reads, n_reads: rec.n_reads });
            }
        }
        None
    }

    /// [`LearningRobot::run_until`] under the eyes of `probe`, which is shown the CPU and the
    /// board before and after every step with that step's machine cycles (see
    /// [`crate::trace::probe`]). Returns [`Stopped::Probe`] when the probe stopped the run
    /// (the robot then stands between two steps, and a later call carries on), else
    /// [`Stopped::Time`]. A bus trace already on the board keeps recording.
    pub fn run_probed<S: Surroundings, P: Probe + ?Sized>(
        &mut self,
        until: Tstates,
        env: &mut S,
        probe: &mut P,
    ) -> Stopped {
        // `&mut P` is a sized probe (the blanket impl), whatever `P` is.
        let mut probe = probe;
        self.run_probed_in(until, env, &mut probe)
    }

    fn run_probed_in(
        &mut self,
        until: Tstates,
        env: &mut dyn Surroundings,
        probe: &mut dyn Probe,
    ) -> Stopped {
        let mut own = self.hw.trace.replace(BusTrace::new(TraceFilter::All, usize::MAX));
        let mut stopped = Stopped::Time;
        while self.cpu.t < until {
            if probe.before(&self.cpu, &self.hw) == Flow::Stop {
                stopped = Stopped::Probe;
                break;
            }
            if self.cpu.regs.halted {
                self.skip_idle(until, false);
            }
            if self.cpu.t < until {
                let mut bus = LearnerBus::new(&mut self.hw, &mut *env);
                self.cpu.step_out_of_line(&mut bus);
            }
            let mut cycles =
                self.hw.trace.take().unwrap_or_else(|| BusTrace::new(TraceFilter::All, 0));
            let flow = probe.after(&self.cpu, &self.hw, &cycles.events);
            if let Some(t) = &mut own {
                cycles.events.iter().for_each(|&e| t.record(e));
            }
            cycles.events.clear();
            self.hw.trace = Some(cycles);
            if flow == Flow::Stop {
                stopped = Stopped::Probe;
                break;
            }
        }
        std::mem::swap(&mut self.hw.trace, &mut own);
        self.hw.sync_devices(self.cpu.t);
        stopped
    }

    /// In HALT with /INT quiet: jump over the NOP cycles before the next event, landing on the
    /// first M1 boundary at which /INT is sampled at or after it.
    ///
    /// `lazy`: when the cached horizon already covers the whole skip (`int_valid_until` at or
    /// past both the first sample and `until`), the devices are not brought up to date first.
    /// The sync would find the same /INT level (the cache says it cannot change before its
    /// horizon) and a horizon at or past the cached one (the cache is a lower bound), so the
    /// skip ends at `until` either way; the devices catch up lazily at the end of the run
    /// (`run_until_with`'s last sync), to the state a sync here would have left them in on the
    /// way. A robot asleep over a whole quantum (most quanta of the learner) then pays one
    /// sync per quantum instead of two. Off under a probe, which looks at the devices.
    fn skip_idle(&mut self, until: Tstates, lazy: bool) {
        let now = self.cpu.t;
        // /INT is sampled at the last T-state of each cycle: the step starting at `s`
        // samples at `s - 1`.
        let sample_t = now.saturating_sub(Tstates(1));
        // (The run loop calls this only while `now < until`, so then the first sample too
        // comes before the horizon.)
        let covered = sample_t < until && until <= self.hw.int_valid_until;
        if !(lazy && covered) {
            self.hw.sync_devices(sample_t);
        }
        if self.hw.int_level && self.cpu.regs.iff1 {
            return;
        }
        // The sync just set `int_valid_until` to the next device event (or u64::MAX); without
        // it the target is `until`, as it would have been.
        let target = self.hw.int_valid_until.min(until);
        // Smallest s = now + 4k with s - 1 >= target.
        if target + 1 > now {
            let cycles = (target + 1 - now).div_ceil(Tstates(4));
            self.cpu.skip_halt_cycles(cycles);
        }
    }

    /// Current wheel speeds (left, right) in mm/s, after bringing the motors to the CPU's time.
    pub fn wheel_speeds_mm_s(&mut self) -> (f64, f64) {
        self.hw.motors.advance_to(self.cpu.t);
        self.hw.motors.wheel_speeds_mm_s()
    }

    /// The world held the robot back: the ground under the wheels moved at `ground` (left,
    /// right, mm/s) over the last `dt_s`; the tyres grip with at most `traction_n` each.
    pub fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64) {
        self.hw.motors.apply_ground_speeds(ground, traction_n, dt_s, self.cpu.t);
    }
}

/// The learning robot's three sets, in transducer order.
const LEARNER_SETS: [SonarSet; 3] = [SonarSet::Forward, SonarSet::FrontLeft, SonarSet::FrontRight];

impl super::Board for LearningRobot {
    fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S) {
        LearningRobot::run_until(self, until, env)
    }

    fn now(&self) -> Tstates {
        self.cpu.t
    }

    fn wheel_speeds_mm_s(&mut self) -> (f64, f64) {
        LearningRobot::wheel_speeds_mm_s(self)
    }

    fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64) {
        LearningRobot::apply_ground_speeds(self, ground, traction_n, dt_s)
    }

    fn take_ir_bits(&mut self, until: Tstates) -> Vec<robo80_peripherals::ir::IrBit> {
        self.hw.ir.advance_to(until);
        self.hw.ir.take_tx_bits()
    }

    fn receive_ir_bits(&mut self, bits: &[robo80_peripherals::ir::IrBit]) {
        self.hw.receive_ir_bits(bits);
    }

    fn sonar_sets(&self) -> &'static [SonarSet] {
        &LEARNER_SETS
    }

    fn transducers(&self) -> Vec<crate::world::Transducer> {
        crate::world::Transducer::learning_robot().to_vec()
    }

    fn peek(&self, addr: u16) -> Option<u8> {
        Some(self.hw.peek(addr))
    }

    fn listening(&self) -> Option<(SonarSet, Tstates)> {
        // `run_until` ends with the sonar brought to the CPU's time.
        self.hw.sonar.active_ping().map(|p| (p.set, p.start_t))
    }

    fn hear_late(&mut self, set: SonarSet, echoes: &[robo80_peripherals::sonar::Echo]) {
        self.hw.hear_late(set, echoes);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_device_id_selects_the_device_with_its_register_table() {
        let hw = LearnerHardware::new(&[], &LearnerConfig::default()).unwrap();
        for id in DeviceId::ALL {
            assert_eq!(hw.device(id).registers().device, id.name());
        }
    }
}
