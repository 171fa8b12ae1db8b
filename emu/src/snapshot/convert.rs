//! Internal state to [`schema`] and back. This is the only place that knows both: a renamed
//! or restructured internal field changes a line here, never the file.
//!
//! Loading checks only what a conversion itself needs (hex digits and lengths, indices that
//! must fit); what the simulation can run with is checked afterwards on the internal state
//! (`super::check`). Errors carry the schema path of the field.

use super::schema::*;
use crate::board::memory::{RAM_SIZE, ROM_SIZE};
use crate::board::{LearnerHardware, LearningRobot, SevenDwarf};
use crate::scenario::RobotKind;
use crate::sim::{Event, Link, Machine, PoseRecord, SavedSim, Sim, SimOptions, SimRobot};
use crate::time::Tstates;
use crate::world::crosstalk::Ping;
use crate::world::{
    Arena, ArenaShape, Body, BodyMotion, Chassis, GilbertElliott, IrParams, Material, Materials,
    Obstacle, Pose, SonarParams, Target, Transducer, World,
};
use glam::DVec2;
use robo80_peripherals::dwarf::{DwarfSonar, Eeprom256};
use robo80_peripherals::intc::InterruptController;
use robo80_peripherals::ir::{IrBit, IrModem};
use robo80_peripherals::motor::{DwarfMotor, MotorDriver};
use robo80_peripherals::panel::Panel;
use robo80_peripherals::sonar::Sonar;
use robo80_peripherals::timer::Timer;
use robo80_z80::{Registers, StepKind, Z80};

/// A conversion refused: `path: reason`.
type Res<T> = Result<T, String>;

// ---- to the file ----------------------------------------------------------------------------

pub fn sim_state(sim: &Sim) -> SimState {
    let w = &sim.world;
    SimState {
        now_t: sim.now.0,
        seed: sim.seed,
        threads: sim.options.threads.min(u32::MAX as usize) as u32,
        record_period_t: sim.options.record_period_t,
        next_record_t: sim.next_record_t,
        sonar_model: sonar_model(&sim.sonar_params),
        infrared_model: ir_model(&sim.ir_params),
        link_loss: LinkLossState {
            p_good_to_bad: sim.link_loss.p_good_to_bad,
            p_bad_to_good: sim.link_loss.p_bad_to_good,
            error_in_bad: sim.link_loss.error_in_bad,
        },
        world: WorldState {
            arenas: w
                .arenas
                .iter()
                .enumerate()
                .map(|(i, a)| ArenaState {
                    shape: arena_shape(&a.shape),
                    wall_height_mm: a.wall_height_mm,
                    material: material(w.materials.arena(i)),
                })
                .collect(),
            obstacles: w
                .obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| ObstacleState {
                    shape: obstacle_shape(o),
                    material: material(w.materials.obstacle(i)),
                })
                .collect(),
            bodies: w.robots.iter().map(body).collect(),
        },
        robots: sim.robots.iter().map(robot).collect(),
        links: sim.saved_links().into_iter().map(link).collect(),
        pings: sim.pings.iter().map(ping).collect(),
        new_pings: sim.new_pings.iter().map(ping).collect(),
        events: sim
            .events
            .iter()
            .map(|e| EventState { t: e.t.0, robot: e.robot as u32, what: e.what.clone() })
            .collect(),
        poses: sim
            .poses
            .iter()
            .map(|p| PoseRowState {
                t: p.t.0,
                robot: p.robot as u32,
                x_mm: p.x_mm,
                y_mm: p.y_mm,
                heading_deg: p.heading_deg,
                left_mm_s: p.left_mm_s,
                right_mm_s: p.right_mm_s,
            })
            .collect(),
    }
}

fn xy(v: DVec2) -> [f64; 2] {
    [v.x, v.y]
}

fn sonar_model(s: &SonarParams) -> SonarModelState {
    SonarModelState {
        rays: s.rays.min(u32::MAX as usize) as u32,
        absorption_db_per_m: s.absorption_db_per_m,
        diffuse_cell_mm: s.diffuse_cell_mm,
        second_order: s.second_order,
        min_amplitude: s.min_amplitude,
        max_range_mm: s.max_range_mm,
    }
}

fn ir_model(p: &IrParams) -> IrModelState {
    IrModelState {
        led_count: p.led_count.min(u32::MAX as usize) as u32,
        led_half_power_full_angle_deg: p.led_half_power_full_angle_deg,
        led_intensity_w_sr: p.led_intensity_w_sr,
        led_height_mm: p.led_height_mm,
        photodiode_count: p.photodiode_count.min(u32::MAX as usize) as u32,
        photodiode_half_power_full_angle_deg: p.photodiode_half_power_full_angle_deg,
        photodiode_area_mm2: p.photodiode_area_mm2,
        responsivity_a_w: p.responsivity_a_w,
        photodiode_height_mm: p.photodiode_height_mm,
        noise_a_rt_hz: p.noise_a_rt_hz,
        bit_rate_hz: p.bit_rate_hz,
    }
}

fn material(m: Material) -> MaterialName {
    match m {
        Material::Smooth => MaterialName::Smooth,
        Material::Painted => MaterialName::Painted,
        Material::Rough => MaterialName::Rough,
        Material::Fabric => MaterialName::Fabric,
    }
}

fn arena_shape(s: &ArenaShape) -> ArenaShapeState {
    match s {
        ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
            ArenaShapeState::Ellipse(EllipseState {
                centre_mm: xy(*centre),
                semi_x_mm: *semi_x_mm,
                semi_y_mm: *semi_y_mm,
            })
        }
        ArenaShape::Rect { centre, size_mm } => {
            ArenaShapeState::Rect(RectState { centre_mm: xy(*centre), size_mm: xy(*size_mm) })
        }
        ArenaShape::Polygon { vertices } => ArenaShapeState::Polygon(PolygonState {
            vertices_mm: vertices.iter().map(|v| xy(*v)).collect(),
        }),
    }
}

fn obstacle_shape(o: &Obstacle) -> ObstacleShapeState {
    match o {
        Obstacle::Box { centre, size_mm, angle_rad, height_mm } => {
            ObstacleShapeState::Box(BoxState {
                centre_mm: xy(*centre),
                size_mm: xy(*size_mm),
                angle_rad: *angle_rad,
                height_mm: *height_mm,
            })
        }
        Obstacle::Cylinder { centre, radius_mm, height_mm } => {
            ObstacleShapeState::Cylinder(CylinderState {
                centre_mm: xy(*centre),
                radius_mm: *radius_mm,
                height_mm: *height_mm,
            })
        }
    }
}

fn body(b: &Body) -> BodyState {
    let c = &b.chassis;
    BodyState {
        x_mm: b.pose.x_mm,
        y_mm: b.pose.y_mm,
        heading_rad: b.pose.heading_rad,
        chassis: ChassisState {
            wheel_base_mm: c.wheel_base_mm,
            wheel_diameter_mm: c.wheel_diameter_mm,
            back_x_mm: c.back_x_mm,
            front_x_mm: c.front_x_mm,
            width_mm: c.width_mm,
            height_mm: c.height_mm,
        },
        arena: b.arena as u32,
        collisions: b.collisions,
        in_contact: b.in_contact,
        touching: b
            .touching
            .iter()
            .map(|t| match *t {
                Target::Wall(i) => TargetState::Wall(i as u32),
                Target::Obstacle(i) => TargetState::Obstacle(i as u32),
                Target::Robot(i) => TargetState::Robot(i as u32),
            })
            .collect(),
        distance_mm: b.distance_mm,
        motion_left_mm_s: b.motion.left_mm_s,
        motion_right_mm_s: b.motion.right_mm_s,
        motion_lateral_mm_s: b.motion.lateral_mm_s,
        slide_left: b.motion.sliding[0],
        slide_right: b.motion.sliding[1],
        slide_sideways: b.motion.sliding[2],
    }
}

fn robot(r: &SimRobot) -> RobotState {
    RobotState {
        name: r.name.clone(),
        board: match &r.machine {
            Machine::Learning(m) => BoardState::Learning(Box::new(learner(m))),
            Machine::Dwarf(d) => BoardState::Dwarf(Box::new(dwarf(d))),
        },
        transducers: r
            .transducers
            .iter()
            .map(|t| TransducerState {
                position_mm: xy(t.position_mm),
                angle_rad: t.angle_rad,
                beam_width_deg: t.beam_width_deg,
            })
            .collect(),
        symbols: r.symbols.clone(),
        ir_tx_log: r.ir_tx_log.iter().map(IrBit::state).collect(),
    }
}

fn learner(m: &LearningRobot) -> LearnerState {
    let h = &m.hw;
    LearnerState {
        cpu: cpu(&m.cpu),
        rom: hex(&h.rom),
        ram: hex(&h.ram),
        intc: h.intc.state(),
        timer: h.timer.state(),
        sonar: h.sonar.state(),
        motors: h.motors.state(),
        ir: h.ir.state(),
        panel: h.panel.state(),
        rom_writes: h.rom_writes,
        last_fetch_was_ed: h.last_fetch_was_ed,
        int_valid_until_t: h.int_valid_until.0,
        int_level: h.int_level,
    }
}

fn cpu(c: &Z80) -> CpuState {
    let r = &c.regs;
    CpuState {
        a: r.a,
        f: r.f,
        b: r.b,
        c: r.c,
        d: r.d,
        e: r.e,
        h: r.h,
        l: r.l,
        af_alt: r.af_,
        bc_alt: r.bc_,
        de_alt: r.de_,
        hl_alt: r.hl_,
        ix: r.ix,
        iy: r.iy,
        sp: r.sp,
        pc: r.pc,
        wz: r.wz,
        i: r.i,
        r: r.r,
        iff1: r.iff1,
        iff2: r.iff2,
        im: r.im,
        ei_delay: r.ei,
        reti_delay: r.reti_delay,
        p: r.p,
        q: r.q,
        halted: r.halted,
        t: c.t.0,
        pending_prefix: c.pending_prefix,
        last_q: c.last_q(),
        last_step: c.last_step().map(|k| match k {
            StepKind::Instruction => StepName::Instruction,
            StepKind::Prefix => StepName::Prefix,
            StepKind::Halted => StepName::Halted,
            StepKind::Interrupt => StepName::Interrupt,
            StepKind::Nmi => StepName::Nmi,
        }),
    }
}

fn dwarf(d: &SevenDwarf) -> DwarfState {
    DwarfState {
        eeprom: hex(d.eeprom.image()),
        sonar: d.sonar.state(),
        left: d.left.state(),
        right: d.right.state(),
        mode: d.mode,
        now_t: d.now.0,
        latches: d
            .latches
            .iter()
            .map(|l| LatchState { t: l.t.0, address: l.address, data: l.data })
            .collect(),
        latch_limit: d.latch_limit.min(u32::MAX as usize) as u32,
    }
}

/// A link as the file holds it.
pub fn link(l: &Link) -> LinkState {
    LinkState {
        tx: l.tx as u32,
        rx: l.rx as u32,
        p_good_to_bad: l.loss.p_good_to_bad,
        p_bad_to_good: l.loss.p_bad_to_good,
        error_in_bad: l.loss.error_in_bad,
        bad: l.loss.bad,
        rng: l.rng.clone(),
        period: l.period,
        bits_sent: l.bits_sent,
        bits_flipped: l.bits_flipped,
    }
}

fn ping(p: &Ping) -> PingState {
    PingState {
        robot: p.robot as u32,
        set: p.set.state(),
        t0: p.t0,
        origin_mm: xy(p.origin),
        axis_rad: p.axis_rad,
        beam_width_deg: p.beam_width_deg,
    }
}

/// Bytes as lowercase hex digits, two per byte.
fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(2 * bytes.len());
    for b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

// ---- from the file --------------------------------------------------------------------------

/// Hex digits to exactly `len` bytes.
fn unhex(s: &str, len: usize, at: &str) -> Res<Vec<u8>> {
    if s.len() != 2 * len {
        return Err(format!("{at}: {} hex digits, expected {} ({len} bytes)", s.len(), 2 * len));
    }
    let digit = |c: u8, k: usize| -> Res<u8> {
        (c as char)
            .to_digit(16)
            .map(|d| d as u8)
            .ok_or_else(|| format!("{at}: character {k} is not a hex digit"))
    };
    let b = s.as_bytes();
    (0..len).map(|i| Ok(digit(b[2 * i], 2 * i)? << 4 | digit(b[2 * i + 1], 2 * i + 1)?)).collect()
}

fn index(v: u32, n: usize, at: &str, what: &str) -> Res<usize> {
    if (v as usize) < n {
        Ok(v as usize)
    } else {
        Err(format!("{at}: {what} {v} does not exist ({n} of them)"))
    }
}

pub fn sim(s: &SimState) -> Res<Sim> {
    let w = &s.world;
    // Through the world's constructor, so anything it derives from the geometry is made.
    let mut world = World::new(
        w.arenas
            .iter()
            .map(|a| Arena { shape: to_arena_shape(&a.shape), wall_height_mm: a.wall_height_mm })
            .collect(),
        w.obstacles.iter().map(|o| to_obstacle(&o.shape)).collect(),
    );
    world.robots = w.bodies.iter().map(to_body).collect();
    world.materials = Materials {
        arenas: w.arenas.iter().map(|a| to_material(a.material)).collect(),
        obstacles: w.obstacles.iter().map(|o| to_material(o.material)).collect(),
    };
    let robots = s
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| to_robot(r, &format!("sim.robots[{i}]")))
        .collect::<Res<Vec<_>>>()?;
    let n = robots.len();
    let links = s
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let at = format!("sim.links[{i}]");
            Ok(Link {
                tx: index(l.tx, n, &format!("{at}.tx"), "robot")?,
                rx: index(l.rx, n, &format!("{at}.rx"), "robot")?,
                loss: GilbertElliott {
                    p_good_to_bad: l.p_good_to_bad,
                    p_bad_to_good: l.p_bad_to_good,
                    error_in_bad: l.error_in_bad,
                    bad: l.bad,
                },
                rng: l.rng.clone(),
                period: l.period,
                bits_sent: l.bits_sent,
                bits_flipped: l.bits_flipped,
            })
        })
        .collect::<Res<Vec<_>>>()?;
    let m = &s.sonar_model;
    let p = &s.infrared_model;
    Ok(Sim::from_saved(SavedSim {
        world,
        robots,
        links,
        link_loss: GilbertElliott {
            p_good_to_bad: s.link_loss.p_good_to_bad,
            p_bad_to_good: s.link_loss.p_bad_to_good,
            error_in_bad: s.link_loss.error_in_bad,
            bad: false,
        },
        now: Tstates(s.now_t),
        sonar_params: SonarParams {
            rays: m.rays as usize,
            absorption_db_per_m: m.absorption_db_per_m,
            diffuse_cell_mm: m.diffuse_cell_mm,
            second_order: m.second_order,
            min_amplitude: m.min_amplitude,
            max_range_mm: m.max_range_mm,
        },
        ir_params: IrParams {
            led_count: p.led_count as usize,
            led_half_power_full_angle_deg: p.led_half_power_full_angle_deg,
            led_intensity_w_sr: p.led_intensity_w_sr,
            led_height_mm: p.led_height_mm,
            photodiode_count: p.photodiode_count as usize,
            photodiode_half_power_full_angle_deg: p.photodiode_half_power_full_angle_deg,
            photodiode_area_mm2: p.photodiode_area_mm2,
            responsivity_a_w: p.responsivity_a_w,
            photodiode_height_mm: p.photodiode_height_mm,
            noise_a_rt_hz: p.noise_a_rt_hz,
            bit_rate_hz: p.bit_rate_hz,
        },
        events: s
            .events
            .iter()
            .map(|e| Event { t: Tstates(e.t), robot: e.robot as usize, what: e.what.clone() })
            .collect(),
        poses: s
            .poses
            .iter()
            .map(|p| PoseRecord {
                t: Tstates(p.t),
                robot: p.robot as usize,
                x_mm: p.x_mm,
                y_mm: p.y_mm,
                heading_deg: p.heading_deg,
                left_mm_s: p.left_mm_s,
                right_mm_s: p.right_mm_s,
            })
            .collect(),
        options: SimOptions { threads: s.threads as usize, record_period_t: s.record_period_t },
        seed: s.seed,
        next_record_t: s.next_record_t,
        pings: s.pings.iter().map(to_ping).collect(),
        new_pings: s.new_pings.iter().map(to_ping).collect(),
    }))
}

fn v2(a: [f64; 2]) -> DVec2 {
    DVec2::new(a[0], a[1])
}

fn to_material(m: MaterialName) -> Material {
    match m {
        MaterialName::Smooth => Material::Smooth,
        MaterialName::Painted => Material::Painted,
        MaterialName::Rough => Material::Rough,
        MaterialName::Fabric => Material::Fabric,
    }
}

fn to_arena_shape(s: &ArenaShapeState) -> ArenaShape {
    match s {
        ArenaShapeState::Ellipse(e) => ArenaShape::Ellipse {
            centre: v2(e.centre_mm),
            semi_x_mm: e.semi_x_mm,
            semi_y_mm: e.semi_y_mm,
        },
        ArenaShapeState::Rect(r) => {
            ArenaShape::Rect { centre: v2(r.centre_mm), size_mm: v2(r.size_mm) }
        }
        ArenaShapeState::Polygon(p) => {
            ArenaShape::Polygon { vertices: p.vertices_mm.iter().map(|v| v2(*v)).collect() }
        }
    }
}

fn to_obstacle(s: &ObstacleShapeState) -> Obstacle {
    match s {
        ObstacleShapeState::Box(b) => Obstacle::Box {
            centre: v2(b.centre_mm),
            size_mm: v2(b.size_mm),
            angle_rad: b.angle_rad,
            height_mm: b.height_mm,
        },
        ObstacleShapeState::Cylinder(c) => Obstacle::Cylinder {
            centre: v2(c.centre_mm),
            radius_mm: c.radius_mm,
            height_mm: c.height_mm,
        },
    }
}

fn to_body(b: &BodyState) -> Body {
    let c = &b.chassis;
    Body {
        pose: Pose { x_mm: b.x_mm, y_mm: b.y_mm, heading_rad: b.heading_rad },
        chassis: Chassis {
            wheel_base_mm: c.wheel_base_mm,
            wheel_diameter_mm: c.wheel_diameter_mm,
            back_x_mm: c.back_x_mm,
            front_x_mm: c.front_x_mm,
            width_mm: c.width_mm,
            height_mm: c.height_mm,
        },
        arena: b.arena as usize,
        collisions: b.collisions,
        in_contact: b.in_contact,
        touching: b
            .touching
            .iter()
            .map(|t| match *t {
                TargetState::Wall(i) => Target::Wall(i as usize),
                TargetState::Obstacle(i) => Target::Obstacle(i as usize),
                TargetState::Robot(i) => Target::Robot(i as usize),
            })
            .collect(),
        distance_mm: b.distance_mm,
        motion: BodyMotion {
            left_mm_s: b.motion_left_mm_s,
            right_mm_s: b.motion_right_mm_s,
            lateral_mm_s: b.motion_lateral_mm_s,
            sliding: [b.slide_left, b.slide_right, b.slide_sideways],
        },
    }
}

fn to_ping(p: &PingState) -> Ping {
    Ping {
        robot: p.robot as usize,
        set: robo80_peripherals::sonar::SonarSet::from_state(p.set),
        t0: p.t0,
        origin: v2(p.origin_mm),
        axis_rad: p.axis_rad,
        beam_width_deg: p.beam_width_deg,
    }
}

fn to_robot(r: &RobotState, at: &str) -> Res<SimRobot> {
    let (kind, machine) = match &r.board {
        BoardState::Learning(l) => (
            RobotKind::Learning,
            Machine::Learning(Box::new(to_learner(l, &format!("{at}.board.learning"))?)),
        ),
        BoardState::Dwarf(d) => {
            (RobotKind::Dwarf, Machine::Dwarf(Box::new(to_dwarf(d, &format!("{at}.board.dwarf"))?)))
        }
    };
    Ok(SimRobot {
        name: r.name.clone(),
        kind,
        machine,
        transducers: r
            .transducers
            .iter()
            .map(|t| Transducer {
                position_mm: v2(t.position_mm),
                angle_rad: t.angle_rad,
                beam_width_deg: t.beam_width_deg,
            })
            .collect(),
        symbols: r.symbols.clone(),
        ir_tx_log: r.ir_tx_log.iter().map(IrBit::from_state).collect(),
    })
}

fn to_learner(l: &LearnerState, at: &str) -> Res<LearningRobot> {
    let hw = LearnerHardware {
        rom: unhex(&l.rom, ROM_SIZE, &format!("{at}.rom"))?.into_boxed_slice(),
        ram: unhex(&l.ram, RAM_SIZE, &format!("{at}.ram"))?.into_boxed_slice(),
        intc: InterruptController::from_state(&l.intc).map_err(|e| format!("{at}.intc.{e}"))?,
        timer: Timer::from_state(&l.timer),
        sonar: Sonar::from_state(&l.sonar),
        motors: MotorDriver::from_state(&l.motors),
        ir: IrModem::from_state(&l.ir),
        panel: Panel::from_state(&l.panel),
        rom_writes: l.rom_writes,
        trace: None,
        last_fetch_was_ed: l.last_fetch_was_ed,
        int_valid_until: Tstates(l.int_valid_until_t),
        int_level: l.int_level,
    };
    Ok(LearningRobot { cpu: to_cpu(&l.cpu), hw })
}

fn to_cpu(c: &CpuState) -> Z80 {
    let mut cpu = Z80::default();
    cpu.regs = Registers {
        a: c.a,
        f: c.f,
        b: c.b,
        c: c.c,
        d: c.d,
        e: c.e,
        h: c.h,
        l: c.l,
        af_: c.af_alt,
        bc_: c.bc_alt,
        de_: c.de_alt,
        hl_: c.hl_alt,
        ix: c.ix,
        iy: c.iy,
        sp: c.sp,
        pc: c.pc,
        wz: c.wz,
        i: c.i,
        r: c.r,
        iff1: c.iff1,
        iff2: c.iff2,
        im: c.im,
        ei: c.ei_delay,
        reti_delay: c.reti_delay,
        p: c.p,
        q: c.q,
        halted: c.halted,
    };
    cpu.t = Tstates(c.t);
    cpu.pending_prefix = c.pending_prefix;
    cpu.restore_last(
        c.last_q,
        c.last_step.map(|k| match k {
            StepName::Instruction => StepKind::Instruction,
            StepName::Prefix => StepKind::Prefix,
            StepName::Halted => StepKind::Halted,
            StepName::Interrupt => StepKind::Interrupt,
            StepName::Nmi => StepKind::Nmi,
        }),
    );
    cpu
}

fn to_dwarf(d: &DwarfState, at: &str) -> Res<SevenDwarf> {
    let image = unhex(&d.eeprom, 256, &format!("{at}.eeprom"))?;
    let eeprom = Eeprom256::from_image(&image).map_err(|e| format!("{at}.eeprom: {e}"))?;
    Ok(SevenDwarf {
        eeprom,
        sonar: DwarfSonar::from_state(&d.sonar),
        left: DwarfMotor::from_state(&d.left),
        right: DwarfMotor::from_state(&d.right),
        mode: d.mode,
        now: Tstates(d.now_t),
        latches: d
            .latches
            .iter()
            .map(|l| crate::board::DwarfLatch { t: Tstates(l.t), address: l.address, data: l.data })
            .collect(),
        latch_limit: d.latch_limit as usize,
    })
}
