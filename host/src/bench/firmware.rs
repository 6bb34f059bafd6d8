//! The firmware's budget (`analyse bench firmware`): the workloads the board's station loop is
//! played on, the measured steps callgrind counts, and the projection of those counts to a 480 MHz
//! Cortex-M7 with and without an FPGA front end.
//!
//! The counts come from a program that plays one workload ([`play_workload`]) run under
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect=*bench::firmware::step_*`
//! (see [`count`]) and `callgrind_annotate --inclusive=yes` for the share of each part.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use rebound_firmware::deploy::{self, BoardStation, DeployError};
use rebound_firmware::feeder::{Feeder, FixedSetpoint};
use rebound_firmware::line::Recorded;
use rebound_firmware::link::RecordLink;
use rebound_firmware::panel::{Panel, PanelConfig};
use rebound_firmware::pattern::{PatternConfig, TestPattern};
use rebound_firmware::placeholder::{CountingSerial, HeldHigh, MemoryDrive, MemoryLed};
use rebound_firmware::records::SLOT_LEN;
use rebound_firmware::runs::FpgaModel;
use rebound_firmware::station::Board;
use rebound_shared::{ConfigError, FrontEnd};

use super::callgrind::{self, CallgrindError};
use crate::experiment::JIANG2019;
use crate::synthetic::blobs::Pattern;

/// Frame width and height of the workloads: the board's sensor.
pub const W: u16 = deploy::WIDTH as u16;
pub const H: u16 = JIANG2019.height_px;
/// Frames before the measured ones: the bootstrap frame, tracks being born.
pub const WARM: u32 = 8;
/// Frames counted and timed.
pub const MEASURED: u32 = 24;
/// The paper's camera: lines per second at its sensor size and frame rate (384 x 384 at 5000 fps).
pub const CAMERA_LINES_PER_S: f64 = JIANG2019.height_px as f64 * JIANG2019.frame_rate_hz;
/// The projected microcontroller's clock.
pub const CM7_HZ: f64 = 480e6;
/// Assumed Cortex-M7 instructions per cycle on this integer code from TCM, and Thumb-2
/// instructions per host (x86-64) instruction: see docs/validation/firmware.md.
pub const CM7_IPC: f64 = 1.0;

/// What the station is played on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Workload {
    Empty,
    Typical,
    Dense,
    Stripes,
    Checker,
}

impl Workload {
    /// Every workload, in the order the benchmark prints them.
    pub const ALL: [Workload; 5] = [
        Workload::Empty,
        Workload::Typical,
        Workload::Dense,
        Workload::Stripes,
        Workload::Checker,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Workload::Empty => "empty",
            Workload::Typical => "typical",
            Workload::Dense => "dense",
            Workload::Stripes => "stripes",
            Workload::Checker => "checker",
        }
    }

    /// What the frames show.
    pub fn what(self) -> &'static str {
        match self {
            Workload::Empty => "back-light and one fixed 4 x 4 mark: the per-pixel work alone",
            Workload::Typical => "~50 falling and rebounding particles 3-7 px across",
            Workload::Dense => "64 particles 5-7 px across (every track slot)",
            Workload::Stripes => {
                "1-px vertical lines every 3 px: 128 runs per row, label table full"
            }
            Workload::Checker => "1-px checkerboard: 192 runs per row, each merging two above",
        }
    }

    /// The adversarial pattern drawn over the measured frames, if any.
    pub fn pattern(self) -> Option<Pattern> {
        match self {
            Workload::Stripes => Some(Pattern::Stripes { period: 3 }),
            Workload::Checker => Some(Pattern::Checker),
            _ => None,
        }
    }
}

/// A workload that could not be played.
#[derive(Debug, thiserror::Error)]
pub enum FirmwareBenchError {
    #[error("the board station: {0}")]
    Station(#[from] DeployError),
    #[error("the board's front end: {0}")]
    FrontEnd(#[from] ConfigError),
    #[error("the recorded frames do not fit {W} x {H}")]
    Frames,
    #[error("the workload was not played whole: {frames} frames and {rows} rows analysed")]
    Incomplete { frames: u32, rows: u32 },
    #[error(transparent)]
    Callgrind(#[from] CallgrindError),
}

/// The board every workload runs on, around its line or run source: a serial link that only
/// counts, a feeder at a fixed set-point, the trigger held active.
fn bench_board<S>(
    lines: S,
) -> Board<S, CountingSerial, MemoryDrive, FixedSetpoint, HeldHigh, MemoryLed> {
    Board {
        lines,
        serial: CountingSerial::default(),
        feeder: Feeder::new(
            MemoryDrive::default(),
            FixedSetpoint::new(60_000).expect("in range"),
        ),
        panel: Panel::new(
            HeldHigh,
            MemoryLed::default(),
            PanelConfig {
                active_high: true,
                debounce: 1,
            },
        ),
    }
}

type NullBoard<'a> =
    Board<Recorded<'a>, CountingSerial, MemoryDrive, FixedSetpoint, HeldHigh, MemoryLed>;

/// `WARM + MEASURED` frames of a workload, frame-major: the firmware's own `TestPattern` (what the
/// board's self-test shows), with the adversarial pattern over the measured frames.
pub fn frames(w: Workload) -> Vec<u16> {
    let (width, height) = (usize::from(W), usize::from(H));
    let mut px = vec![0u16; width * height * (WARM + MEASURED) as usize];
    let particles = match w {
        Workload::Empty => 0,
        Workload::Dense => 64,
        _ => 55,
    };
    let mut cfg = PatternConfig::jiang2019(particles, 2019);
    if w == Workload::Dense {
        cfg.size = (2.5, 3.5);
    }
    let mut pattern = TestPattern::<{ deploy::WIDTH }, 64>::new(cfg, 0).expect("384 px fit");
    for (f, frame) in px.chunks_exact_mut(width * height).enumerate() {
        // The adversarial patterns start after the warm-up, with the threshold settled.
        let late = f as u32 >= WARM;
        for (r, row) in frame.chunks_exact_mut(width).enumerate() {
            pattern.render_row(r as u16, row);
            if w == Workload::Empty && (10..14).contains(&r) {
                // A frame of noise alone would set its threshold inside the noise: keep one mark.
                row[10..14].fill(cfg.foreground);
            }
            if let (true, Some(p)) = (late, w.pattern()) {
                p.fill_row(r, row, cfg.foreground, cfg.background);
            }
        }
        pattern.advance();
    }
    px
}

/// The symbols callgrind toggles on ([`callgrind::toggle`]): the paths of [`step_row`],
/// [`step_frame`] and [`step_frontend_row`] (a test checks them against `std::any::type_name`).
pub const STEP_ROW: &str = "rebound_host::bench::firmware::step_row";
pub const STEP_FRAME: &str = "rebound_host::bench::firmware::step_frame";
pub const STEP_FRONTEND_ROW: &str = "rebound_host::bench::firmware::step_frontend_row";

// The measured steps: one station poll each, never inlined, so callgrind can toggle on them (the
// distinct constants keep the linker from folding the three identical bodies into one).
#[inline(never)]
pub fn step_row(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 1));
}
#[inline(never)]
pub fn step_frame(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 2));
}
#[inline(never)]
fn warm(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 3));
}

/// Runs per block the FPGA writes into the MCU's memory (by DMA; 1024 runs of 6 bytes, 6 KiB):
/// a typical frame's runs in one block, and always at least the runs of a whole row.
pub const FIFO_RUNS: usize = 1024;

type RunBoard<'a> = Board<
    FpgaModel<'a, FIFO_RUNS>,
    CountingSerial,
    MemoryDrive,
    FixedSetpoint,
    HeldHigh,
    MemoryLed,
>;

/// The symbol of [`step_runs`] and of the FPGA model's segmentation (the FPGA's work, inside
/// the measured polls and taken out of the MCU's count).
pub const STEP_RUNS: &str = "rebound_host::bench::firmware::step_runs";
pub const FPGA_WORK: &str = "fill_fifo";

/// One station poll behind the FPGA front end (`Station::poll_runs`): every event of a measured
/// frame, its frame start and end included.
#[inline(never)]
pub fn step_runs(st: &mut BoardStation, b: &mut RunBoard<'_>) {
    black_box((st.poll_runs(b), 4));
}
#[inline(never)]
fn warm_runs(st: &mut BoardStation, b: &mut RunBoard<'_>) {
    black_box((st.poll_runs(b), 5));
}

/// Plays the frames through a fresh station behind the software FPGA ([`FpgaModel`]): what the
/// MCU does with the run stream. Returns the bytes sent.
pub fn play_runs(pixels: &[u16]) -> Result<u64, FirmwareBenchError> {
    let cfg = deploy::board_config(W, H).frontend;
    let lines =
        FpgaModel::<'_, FIFO_RUNS>::new(pixels, &cfg, 0).ok_or(FirmwareBenchError::Frames)?;
    let mut b: RunBoard<'_> = bench_board(lines);
    let mut st = Box::new(deploy::board_station(W, H)?);
    // Every event is a poll; a frame has at most H blocks plus its start and end.
    let limit = u64::from(WARM + MEASURED) * (u64::from(H) + 4);
    for _ in 0..limit {
        if b.lines.is_done() {
            break;
        }
        if st.stats().frames_analysed < WARM {
            warm_runs(&mut st, &mut b);
        } else {
            step_runs(&mut st, &mut b);
        }
    }
    let s = st.stats();
    if s.frames_analysed != WARM + MEASURED {
        return Err(FirmwareBenchError::Incomplete {
            frames: s.frames_analysed,
            rows: s.rows_analysed,
        });
    }
    Ok(b.serial.bytes)
}

/// The board's front end alone, as the station's analyser holds it.
type BoardFrontEnd = FrontEnd<{ deploy::WIDTH }, { deploy::BLOBS }>;

/// One row through the front end alone: the per-pixel work plus runs to blobs (the front end's
/// `push_row` is inlined into the station's poll in some builds, so its cost there has no symbol).
#[inline(never)]
pub fn step_frontend_row(fe: &mut BoardFrontEnd, row: &[u16]) {
    black_box(fe.push_row(row, &mut |b| {
        black_box(b);
    }))
    .ok();
}
#[inline(never)]
fn warm_frontend_row(fe: &mut BoardFrontEnd, row: &[u16]) {
    black_box(fe.push_row(row, &mut |b| {
        black_box(b);
    }))
    .ok();
}

/// Plays the frames through a fresh front end configured as the station's, the measured frames
/// row by row through [`step_frontend_row`].
pub fn play_front_end(pixels: &[u16]) -> Result<(), FirmwareBenchError> {
    let (width, height) = (usize::from(W), usize::from(H));
    let mut fe = Box::new(BoardFrontEnd::new(deploy::board_config(W, H).frontend)?);
    for (f, frame) in pixels.chunks_exact(width * height).enumerate() {
        fe.begin_frame(f as u32);
        for row in frame.chunks_exact(width) {
            if (f as u32) < WARM {
                warm_frontend_row(&mut fe, row);
            } else {
                step_frontend_row(&mut fe, row);
            }
        }
        fe.end_frame(&mut |b| {
            black_box(b);
        });
    }
    Ok(())
}

/// Plays the frames through a fresh station: per frame one start poll, `H` row polls and one end
/// poll (the start and end polls are the frame's share). Returns the bytes sent.
pub fn play(pixels: &[u16]) -> Result<u64, FirmwareBenchError> {
    let lines = Recorded::new(pixels, W, H, 0).ok_or(FirmwareBenchError::Frames)?;
    let mut b: NullBoard<'_> = bench_board(lines);
    let mut st = Box::new(deploy::board_station(W, H)?);
    for f in 0..WARM + MEASURED {
        if f < WARM {
            (0..usize::from(H) + 2).for_each(|_| warm(&mut st, &mut b));
            continue;
        }
        step_frame(&mut st, &mut b);
        (0..H).for_each(|_| step_row(&mut st, &mut b));
        step_frame(&mut st, &mut b);
    }
    let s = st.stats();
    if s.frames_analysed != WARM + MEASURED || s.rows_analysed != (WARM + MEASURED) * u32::from(H) {
        return Err(FirmwareBenchError::Incomplete {
            frames: s.frames_analysed,
            rows: s.rows_analysed,
        });
    }
    Ok(b.serial.bytes)
}

/// Plays workload `w` once through the station, through the front end alone, and through the
/// station behind the FPGA model: what runs under callgrind.
pub fn play_workload(w: Workload) -> Result<u64, FirmwareBenchError> {
    let px = frames(w);
    let bytes = play(&px)?;
    play_front_end(&px)?;
    play_runs(&px)?;
    Ok(bytes)
}

/// Median wall time of playing the frames, in seconds (5 plays).
pub fn host_time(pixels: &[u16]) -> Result<f64, FirmwareBenchError> {
    let mut t = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        black_box(play(pixels)?);
        t.push(start.elapsed().as_secs_f64());
    }
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

/// Instructions of one workload from callgrind: the inclusive cost of each measured part.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    /// The row steps (all the per-row work of the station, the analyser's included).
    pub row: u64,
    /// The frame start and end steps (threshold, tracking, impacts, records, link).
    pub frame: u64,
    /// The same rows through the front end alone (per-pixel work plus runs to blobs).
    pub frontend_row: u64,
    /// Every poll of the measured frames behind the FPGA model, the model's own work included.
    pub runs: u64,
    /// Of which the FPGA model's segmentation (the FPGA's work, not the MCU's).
    pub fpga_model: u64,
}

/// The counts in a `callgrind_annotate --inclusive=yes` listing of one workload; an error names
/// the measured steps the listing lacks.
pub fn counts_from(listing: &str) -> Result<Counts, CallgrindError> {
    let [row, frame, frontend_row, runs] = [STEP_ROW, STEP_FRAME, STEP_FRONTEND_ROW, STEP_RUNS]
        .map(|name| callgrind::inclusive(listing, |r| r.contains(name)).filter(|&c| c > 0));
    let fpga_model = callgrind::inclusive(listing, |r| {
        r.contains("FpgaModel") && r.contains(FPGA_WORK)
    })
    .unwrap_or(0);
    match (row, frame, frontend_row, runs) {
        (Some(row), Some(frame), Some(frontend_row), Some(runs)) => Ok(Counts {
            row,
            frame,
            frontend_row,
            runs,
            fpga_model,
        }),
        _ => Err(CallgrindError::Missing {
            missing: [
                (row, STEP_ROW),
                (frame, STEP_FRAME),
                (frontend_row, STEP_FRONTEND_ROW),
                (runs, STEP_RUNS),
            ]
            .into_iter()
            .filter(|(c, _)| c.is_none())
            .map(|(_, name)| name)
            .collect::<Vec<_>>()
            .join(", "),
        }),
    }
}

/// Counts workload `w` by running `program args` (which must play it once, see [`play_workload`])
/// under callgrind.
pub fn count(program: &Path, args: &[&str], w: Workload) -> Result<Counts, FirmwareBenchError> {
    let toggles = [STEP_ROW, STEP_FRAME, STEP_FRONTEND_ROW, STEP_RUNS].map(callgrind::toggle);
    let listing = callgrind::annotate_run(program, args, &toggles, w.name())?;
    Ok(counts_from(&listing)?)
}

/// A workload's counts per row and per frame, projected to the Cortex-M7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    pub instr_per_row: f64,
    pub instr_per_frame: f64,
    /// The per-pixel part of a row (histogram, threshold compare, run scan): the front end's row
    /// cost on the empty workload, where it has hardly any runs to label.
    pub per_pixel_instr_per_row: f64,
    /// The MCU alone, every row through it.
    pub cm7_lines_per_s: f64,
    /// Behind the FPGA front end, measured: the MCU's instructions per frame on the run stream
    /// (run blocks, frame start and end: threshold, tracking, impacts, records, link), the FPGA
    /// model's own work taken out.
    pub fpga_instr_per_frame: f64,
    pub cm7_fpga_fps: f64,
    /// The same, estimated the old way from the line path (the row cost less the per-pixel part,
    /// every row still polled): what a run interface saves against a pixel FIFO.
    pub cm7_fpga_rows_lines_per_s: f64,
    /// The frame's own work alone (tracking, impacts, records) caps the frame rate at any region
    /// of interest.
    pub cm7_max_fps_frame_work: f64,
    /// Behind the FPGA on two cores of the M7's speed, frame k's tracking, impacts and records
    /// (the line path's frame work) on the second while the first takes frame k + 1's runs: the
    /// slower of the two sets the rate.
    pub dual_fpga_fps: f64,
}

impl Projection {
    /// From the counts `c` of a workload and `empty` of the empty one (its front-end row cost is
    /// the per-pixel part).
    pub fn of(c: &Counts, empty: &Counts) -> Self {
        let (frames, rows) = (f64::from(MEASURED), f64::from(MEASURED) * f64::from(H));
        let (row, frame) = (c.row as f64 / rows, c.frame as f64 / frames);
        // Cycles of one 384-row frame on the MCU: every row plus the frame's own work.
        let cycles = (row * f64::from(H) + frame) / CM7_IPC;
        let per_pixel = empty.frontend_row as f64 / rows;
        let fpga_rows_cycles = ((row - per_pixel) * f64::from(H) + frame) / CM7_IPC;
        let fpga = c.runs.saturating_sub(c.fpga_model) as f64 / frames;
        Projection {
            instr_per_row: row,
            instr_per_frame: frame,
            per_pixel_instr_per_row: per_pixel,
            cm7_lines_per_s: CM7_HZ * f64::from(H) / cycles,
            fpga_instr_per_frame: fpga,
            cm7_fpga_fps: CM7_HZ * CM7_IPC / fpga,
            cm7_fpga_rows_lines_per_s: CM7_HZ * f64::from(H) / fpga_rows_cycles,
            cm7_max_fps_frame_work: CM7_HZ * CM7_IPC / frame,
            dual_fpga_fps: CM7_HZ * CM7_IPC / (fpga - frame).max(frame),
        }
    }
}

/// Static RAM of the firmware state on this host, bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ram {
    /// `Analyser<384, 64, 64>`.
    pub analyser: usize,
    /// Of which the front end, `FrontEnd<384, 64>`.
    pub frontend: usize,
    /// The link queue.
    pub link: usize,
    /// The whole firmware state (`BoardStation`).
    pub station: usize,
}

pub const RAM: Ram = Ram {
    analyser: deploy::ANALYSER_BYTES,
    frontend: core::mem::size_of::<FrontEnd<{ deploy::WIDTH }, { deploy::BLOBS }>>(),
    link: core::mem::size_of::<RecordLink<{ deploy::LINK_SLOTS }, SLOT_LEN>>(),
    station: deploy::STATION_BYTES,
};

#[cfg(test)]
mod tests {
    use super::*;

    /// A real `callgrind_annotate --inclusive=yes --threshold=100` listing of the `empty`
    /// workload with the four measured steps toggled (valgrind 3.19; paths made relative to the
    /// workspace).
    const LISTING: &str = include_str!("../../tests/data/callgrind_annotate.txt");

    #[test]
    fn the_toggled_symbols_are_the_step_functions() {
        assert_eq!(std::any::type_name_of_val(&step_row), STEP_ROW);
        assert_eq!(std::any::type_name_of_val(&step_frame), STEP_FRAME);
        assert_eq!(
            std::any::type_name_of_val(&step_frontend_row),
            STEP_FRONTEND_ROW
        );
        assert_eq!(std::any::type_name_of_val(&step_runs), STEP_RUNS);
    }

    #[test]
    fn counts_are_read_from_a_saved_listing() {
        let c = counts_from(LISTING).unwrap();
        assert_eq!(
            c,
            Counts {
                row: 18_303_144,
                frame: 607_064,
                frontend_row: 17_318_016,
                runs: 107_292_140,
                fpga_model: 106_520_616,
            }
        );
        // The per-pixel part is most of an empty row.
        let p = Projection::of(&c, &c);
        assert!(p.per_pixel_instr_per_row < p.instr_per_row);
        assert!(p.per_pixel_instr_per_row > 0.8 * p.instr_per_row);
        // Behind the FPGA the MCU has only the frame's work and the mark's runs left.
        let mcu = (c.runs - c.fpga_model) as f64 / f64::from(MEASURED);
        assert_eq!(p.fpga_instr_per_frame, mcu);
        assert!(p.cm7_fpga_fps > 10.0 * p.cm7_lines_per_s / f64::from(H));
        assert!(p.dual_fpga_fps >= p.cm7_fpga_fps);
    }

    #[test]
    fn a_listing_without_the_steps_is_a_clear_error() {
        let e = counts_from("").unwrap_err().to_string();
        assert!(e.contains(STEP_ROW) && e.contains(STEP_FRAME), "{e}");
        let no_frame: String = LISTING
            .lines()
            .filter(|l| !l.contains(STEP_FRAME))
            .map(|l| format!("{l}\n"))
            .collect();
        let e = counts_from(&no_frame).unwrap_err().to_string();
        assert!(e.contains(STEP_FRAME) && !e.contains(STEP_ROW), "{e}");
    }

    #[test]
    fn workloads_fill_the_frames_and_the_patterns_start_after_the_warm_up() {
        let (w, h) = (usize::from(W), usize::from(H));
        let px = frames(Workload::Stripes);
        assert_eq!(px.len(), w * h * (WARM + MEASURED) as usize);
        let frame = |f: u32| &px[f as usize * w * h..(f as usize + 1) * w * h];
        let fg = PatternConfig::jiang2019(55, 2019).foreground;
        let runs = |row: &[u16]| {
            row.iter()
                .zip(std::iter::once(&0).chain(row))
                .filter(|(p, q)| **p == fg && **q != fg)
                .count()
        };
        assert_eq!(runs(&frame(WARM)[..w]), 128);
        assert!(runs(&frame(0)[..w]) < 10);
        assert_eq!(
            Workload::ALL.map(Workload::name),
            ["empty", "typical", "dense", "stripes", "checker"]
        );
    }
}
