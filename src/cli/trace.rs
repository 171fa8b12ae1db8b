//! `robo80 trace ROM`: run one learning robot's ROM on the board and show what crossed the
//! bus, each access with the T-state of its strobe; optionally a VCD waveform of the port
//! accesses and the IR transmitter for GTKWave and friends.
//!
//! The robot stands still in front of fixed walls (`--walls FWD,LEFT,RIGHT` in mm, or open
//! space), so a firmware engineer sees exactly what the ROM does with known sensor inputs.

use robo80_emu::board::{FixedEchoes, LearnerConfig, LearningRobot};
use robo80_emu::trace::vcd::{write_vcd, Signal};
use robo80_emu::trace::{BusTrace, TraceFilter};
use robo80_emu::{Cycle, Tstates};
use robo80_peripherals::sonar::EchoProfile;
use std::path::PathBuf;
use std::process::ExitCode;

use super::report::say;

#[derive(Debug, clap::Args)]
pub struct TraceArgs {
    /// The ROM: a binary image, or Z80 source (`.asm`) assembled first.
    pub rom: PathBuf,
    /// Robot time to run, milliseconds.
    #[arg(long, default_value_t = 100)]
    pub ms: u64,
    /// Every machine cycle (opcode fetches, memory), not only I/O and interrupt acknowledges.
    #[arg(long)]
    pub all: bool,
    /// The most events to keep.
    #[arg(long, default_value_t = 100_000)]
    pub limit: usize,
    /// Mode-select switches, 0 to 15.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u8).range(0..16))]
    pub switches: u8,
    /// Walls in front of the forward, front-left and front-right sonar sets, mm (e.g.
    /// `300,500,150`); none: open space.
    #[arg(long, value_delimiter = ',')]
    pub walls: Option<Vec<f64>>,
    /// Also write the accesses and the IR transmit line as a VCD waveform.
    #[arg(long, value_name = "FILE")]
    pub vcd: Option<PathBuf>,
    /// Overwrite an existing VCD file.
    #[arg(long)]
    pub force: bool,
}

fn load_rom(path: &PathBuf) -> Result<Vec<u8>, String> {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("asm")) {
        let asm = robo80_rom::assemble_file(path).map_err(|e| e.render())?;
        if asm.rom.origin != 0 {
            return Err(format!("{}: a ROM must start at 0000h", path.display()));
        }
        Ok(asm.rom.image)
    } else {
        std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
    }
}

fn trace(args: &TraceArgs) -> Result<(), String> {
    if let Some(vcd) = &args.vcd {
        if vcd.exists() && !args.force {
            return Err(format!("{} exists; pass --force to overwrite it", vcd.display()));
        }
    }
    let image = load_rom(&args.rom)?;
    let cfg = LearnerConfig { switches: args.switches, ..LearnerConfig::default() };
    let mut robot =
        LearningRobot::new(&image, cfg).map_err(|e| format!("{}: {e}", args.rom.display()))?;
    let filter = if args.all { TraceFilter::All } else { TraceFilter::Io };
    robot.hw.trace = Some(BusTrace::new(filter, args.limit));
    let mut env = FixedEchoes::default();
    if let Some(w) = &args.walls {
        if w.len() != 3 {
            return Err(format!(
                "--walls takes three distances FWD,LEFT,RIGHT in mm, not {}",
                w.len()
            ));
        }
        for (k, mm) in w.iter().enumerate().take(3) {
            if !(mm.is_finite() && *mm > 0.0) {
                return Err(format!("--walls: {mm} is not a distance in mm"));
            }
            env.0[k] = EchoProfile::wall(*mm);
        }
    }
    robot.run_until(Tstates::from_ms(args.ms), &mut env);
    let trace = robot.hw.trace.take().unwrap_or_else(|| BusTrace::new(filter, 0));
    say(&trace.to_text());
    let ir_bits = robot.hw.ir.take_tx_bits();
    say(&format!(
        "{} events, {} T-states, PC = {:04X}h{}, {} IR bits sent, {} writes to ROM\n",
        trace.events.len(),
        robot.cpu.t.0,
        robot.cpu.regs.pc,
        if robot.cpu.regs.halted { " (in HALT)" } else { "" },
        ir_bits.len(),
        robot.hw.rom_writes
    ));
    if let Some(path) = &args.vcd {
        let mut port = Signal::new("port", 8);
        let mut data = Signal::new("data", 8);
        let mut rd = Signal::new("iorq_rd", 1);
        let mut wr = Signal::new("iorq_wr", 1);
        let mut inta = Signal::new("int_ack", 1);
        for e in &trace.events {
            let strobe = match e.cycle {
                Cycle::IoRead => &mut rd,
                Cycle::IoWrite => &mut wr,
                Cycle::IntAck => &mut inta,
                _ => continue,
            };
            port.set(e.t.0, (e.addr & 0xFF) as u64);
            data.set(e.t.0, e.value as u64);
            strobe.set(e.t.0, 1);
            strobe.set(e.t.0 + 1, 0);
        }
        let mut ir = Signal::new("ir_tx", 1);
        ir.set(0, 1);
        for b in &ir_bits {
            ir.set(b.t, b.bit as u64);
        }
        let text = write_vcd("learning_robot", &[port, data, rd, wr, inta, ir]);
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        say(&format!("waveform in {}\n", path.display()));
    }
    Ok(())
}

pub fn run(args: TraceArgs) -> ExitCode {
    match trace(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robo80 trace: {e}");
            ExitCode::FAILURE
        }
    }
}
