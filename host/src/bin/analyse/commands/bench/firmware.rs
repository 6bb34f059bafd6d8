//! `analyse bench firmware`: the firmware's budget. Static RAM of the firmware state (the shared
//! analyser for a 384-pixel-wide sensor with 64 blobs and 64 tracks, plus line checks and link
//! queue), host time, and the instructions per row and per frame counted by callgrind on the
//! station loop the board image runs, projected to a 480 MHz Cortex-M7.
//!
//! The counts come from this binary run again under
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect=*bench::firmware::step_*`
//! with `--inner WORKLOAD`, and `callgrind_annotate --inclusive=yes` for the share of each part.
//! Without valgrind the counts are skipped with one line saying so.

use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, bail};
use rebound_firmware::deploy::{self, BoardStation};
use rebound_firmware::feeder::{Feeder, FixedSetpoint};
use rebound_firmware::line::Recorded;
use rebound_firmware::link::RecordLink;
use rebound_firmware::panel::{Panel, PanelConfig};
use rebound_firmware::pattern::{PatternConfig, TestPattern};
use rebound_firmware::placeholder::{CountingSerial, HeldHigh, MemoryDrive, MemoryLed};
use rebound_firmware::records::SLOT_LEN;
use rebound_firmware::station::Board;
use rebound_shared::FrontEnd;
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Skip the callgrind counts (host timing and static RAM only).
    #[arg(long)]
    no_callgrind: bool,
    /// Internal: run one workload once (this is what runs under callgrind).
    #[arg(long, hide = true)]
    inner: Option<String>,
}

const W: u16 = deploy::WIDTH as u16;
const H: u16 = 384;
/// Frames before the measured ones: the bootstrap frame, tracks being born.
const WARM: u32 = 8;
const MEASURED: u32 = 24;
/// The paper's camera at 384 x 384 and 5000 fps.
const CAMERA_LINES_PER_S: f64 = 384.0 * 5000.0;
const CM7_HZ: f64 = 480e6;
/// Assumed Cortex-M7 instructions per cycle on this integer code from TCM, and Thumb-2
/// instructions per host (x86-64) instruction: see the README's deployment section.
const CM7_IPC: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Empty,
    Typical,
    Dense,
    Stripes,
    Checker,
}

const KINDS: [(Kind, &str, &str); 5] = [
    (
        Kind::Empty,
        "empty",
        "back-light and one fixed 4 x 4 mark: the per-pixel work alone",
    ),
    (
        Kind::Typical,
        "typical",
        "~50 falling and rebounding particles 3-7 px across",
    ),
    (
        Kind::Dense,
        "dense",
        "64 particles 5-7 px across (every track slot)",
    ),
    (
        Kind::Stripes,
        "stripes",
        "1-px vertical lines every 3 px: 128 runs per row, label table full",
    ),
    (
        Kind::Checker,
        "checker",
        "1-px checkerboard: 192 runs per row, each merging two above",
    ),
];

type NullBoard<'a> =
    Board<Recorded<'a>, CountingSerial, MemoryDrive, FixedSetpoint, HeldHigh, MemoryLed>;

/// `WARM + MEASURED` frames of a workload, frame-major.
fn render(kind: Kind) -> Vec<u16> {
    let (w, h) = (usize::from(W), usize::from(H));
    let mut px = vec![0u16; w * h * (WARM + MEASURED) as usize];
    let particles = match kind {
        Kind::Empty => 0,
        Kind::Dense => 64,
        _ => 55,
    };
    let mut cfg = PatternConfig::jiang2019(particles, 2019);
    if kind == Kind::Dense {
        cfg.size = (2.5, 3.5);
    }
    let mut pattern = TestPattern::<{ deploy::WIDTH }, 64>::new(cfg, 0).expect("384 px fit");
    for (f, frame) in px.chunks_exact_mut(w * h).enumerate() {
        // The adversarial patterns start after the warm-up, with the threshold settled.
        let late = f as u32 >= WARM;
        for (r, row) in frame.chunks_exact_mut(w).enumerate() {
            pattern.render_row(r as u16, row);
            if kind == Kind::Empty && (10..14).contains(&r) {
                // A frame of noise alone would set its threshold inside the noise: keep one mark.
                row[10..14].fill(cfg.foreground);
            }
            for (x, p) in row.iter_mut().enumerate() {
                let fg = match kind {
                    Kind::Stripes if late => x % 3 == 0,
                    Kind::Checker if late => (x + r) % 2 == 0,
                    _ => break,
                };
                *p = if fg { cfg.foreground } else { cfg.background };
            }
        }
        pattern.advance();
    }
    px
}

// The measured steps: one station poll each, never inlined, so callgrind can toggle on them (the
// distinct constants keep the linker from folding the three identical bodies into one).
#[inline(never)]
fn step_row(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 1));
}
#[inline(never)]
fn step_frame(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 2));
}
#[inline(never)]
fn warm(st: &mut BoardStation, b: &mut NullBoard<'_>) {
    black_box((st.poll(b), 3));
}

/// Plays the frames through a fresh station: per frame one start poll, `H` row polls and one end
/// poll (the start and end polls are the frame's share). Returns the bytes sent.
fn play(pixels: &[u16]) -> anyhow::Result<u64> {
    let lines = Recorded::new(pixels, W, H, 0).context("recorded frames")?;
    let mut b: NullBoard<'_> = Board {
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
    };
    let mut st = Box::new(deploy::board_station(W, H).map_err(|e| anyhow::anyhow!("{e:?}"))?);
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
        bail!("the workload was not played whole: {s:?}");
    }
    Ok(b.serial.bytes)
}

/// Instructions of one workload from callgrind: the inclusive cost of each named function.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    /// The row steps (all the per-row work of the station, the analyser's included).
    row: u64,
    /// The frame start and end steps (threshold, tracking, impacts, records, link).
    frame: u64,
    /// Of the row steps: the front end's row (per-pixel work plus runs to blobs).
    frontend_row: u64,
}

fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
        && Command::new("callgrind_annotate")
            .arg("--version")
            .output()
            .is_ok()
}

/// Runs this binary on one workload under callgrind and reads the inclusive costs.
fn callgrind(name: &str) -> anyhow::Result<Counts> {
    let exe = std::env::current_exe().context("path of this binary")?;
    let out = std::env::temp_dir().join(format!(
        "rebound-bench-firmware-{}-{name}.cg",
        std::process::id()
    ));
    let status = Command::new("valgrind")
        .args([
            "--tool=callgrind",
            "--collect-atstart=no",
            "--toggle-collect=*bench::firmware::step_row*",
            "--toggle-collect=*bench::firmware::step_frame*",
        ])
        .arg(format!("--callgrind-out-file={}", out.display()))
        .arg(&exe)
        .args(["bench", "firmware", "--inner", name])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .context("running valgrind")?;
    if !status.success() {
        bail!("valgrind on workload {name} failed: {status}");
    }
    let counts = annotate(&out);
    let _ = std::fs::remove_file(&out);
    counts
}

fn annotate(file: &Path) -> anyhow::Result<Counts> {
    let out = Command::new("callgrind_annotate")
        .args(["--inclusive=yes", "--threshold=100"])
        .arg(file)
        .output()
        .context("running callgrind_annotate")?;
    let text = String::from_utf8_lossy(&out.stdout);
    let mut c = Counts::default();
    for line in text.lines() {
        let line = line.trim_start();
        let Some((num, rest)) = line.split_once(' ') else {
            continue;
        };
        let Ok(ir) = num.replace(',', "").parse::<u64>() else {
            continue;
        };
        let slot = if rest.contains("bench::firmware::step_row") {
            &mut c.row
        } else if rest.contains("bench::firmware::step_frame") {
            &mut c.frame
        } else if rest.contains("FrontEnd") && rest.contains(">::push_row") {
            &mut c.frontend_row
        } else {
            continue;
        };
        // The first (largest) entry of a name is its inclusive total.
        *slot = (*slot).max(ir);
    }
    if c.row == 0 || c.frame == 0 {
        bail!(
            "callgrind_annotate gave no cost for the measured steps of {}",
            file.display()
        );
    }
    Ok(c)
}

/// Median wall time of playing the workload, in seconds.
fn time(pixels: &[u16]) -> anyhow::Result<f64> {
    let mut t = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        black_box(play(pixels)?);
        t.push(start.elapsed().as_secs_f64());
    }
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(name) = &args.inner {
        let (kind, _, _) = KINDS
            .iter()
            .find(|k| k.1 == name.as_str())
            .context("unknown workload")?;
        play(&render(*kind))?;
        return Ok(());
    }
    let frontend = core::mem::size_of::<FrontEnd<{ deploy::WIDTH }, { deploy::BLOBS }>>();
    let link = core::mem::size_of::<RecordLink<{ deploy::LINK_SLOTS }, SLOT_LEN>>();
    println!("static RAM on this host (x86-64; the thumbv7em image's layout is a little smaller):");
    println!(
        "  analyser Analyser<384, 64, 64>       {:>7} bytes (budget 65536)",
        deploy::ANALYSER_BYTES
    );
    println!("    of which front end FrontEnd<384, 64> {frontend:>5} bytes");
    println!(
        "  link queue ({} slots x {SLOT_LEN} bytes) {link:>7} bytes",
        deploy::LINK_SLOTS
    );
    println!(
        "  whole firmware state (BoardStation)   {:>7} bytes",
        deploy::STATION_BYTES
    );
    let counting = !args.no_callgrind && valgrind_available();
    if !args.no_callgrind && !counting {
        println!("instruction counts skipped: valgrind (with callgrind_annotate) not found");
    }
    let frames = u64::from(MEASURED);
    let rows = frames * u64::from(H);
    let mut out = serde_json::Map::new();
    let mut empty: Option<Counts> = None;
    println!(
        "{:<9} {:>10} {:>10} {:>11} {:>12} {:>10} {:>13} {:>12}",
        "workload",
        "host ns/row",
        "host us/fr",
        "instr/row",
        "instr/frame",
        "pixel/row",
        "CM7 lines/s",
        "FPGA lines/s"
    );
    for (kind, name, what) in KINDS {
        let px = render(kind);
        let host_s = time(&px)?;
        let played = u64::from(WARM + MEASURED);
        let ns_row = host_s * 1e9 / (played * u64::from(H)) as f64;
        let us_frame = host_s * 1e6 / played as f64;
        let mut fig = json!({
            "what": what,
            "host_ns_per_row": ns_row,
            "host_us_per_frame": us_frame,
        });
        let mut line = format!("{name:<9} {ns_row:>10.1} {us_frame:>10.1}");
        if counting {
            let c = callgrind(name)?;
            let (row, frame) = (c.row as f64 / rows as f64, c.frame as f64 / frames as f64);
            // Cycles of one 384-row frame on the MCU: every row plus the frame's own work.
            let cycles = (row * f64::from(H) + frame) / CM7_IPC;
            let lines_s = CM7_HZ * f64::from(H) / cycles;
            // Behind an FPGA front end the MCU keeps the labeller, the station and the frame work:
            // the row cost less the per-pixel part (histogram, threshold compare, run scan), which
            // is the front end's row cost on the empty workload.
            let c_empty = *empty.get_or_insert(if kind == Kind::Empty {
                c
            } else {
                callgrind("empty")?
            });
            let per_pixel = c_empty.frontend_row as f64 / rows as f64;
            let fpga_cycles = ((row - per_pixel) * f64::from(H) + frame) / CM7_IPC;
            let fpga_lines_s = CM7_HZ * f64::from(H) / fpga_cycles;
            line += &format!(
                " {row:>11.0} {frame:>12.0} {per_pixel:>10.0} {lines_s:>13.3e} {fpga_lines_s:>12.3e}"
            );
            fig["instr_per_row"] = json!(row);
            fig["instr_per_frame"] = json!(frame);
            fig["per_pixel_instr_per_row"] = json!(per_pixel);
            fig["cm7_lines_per_s"] = json!(lines_s);
            fig["cm7_fps_384"] = json!(lines_s / f64::from(H));
            // The frame's own work alone (tracking, impacts, records) caps the frame rate at any
            // region of interest.
            fig["cm7_max_fps_frame_work"] = json!(CM7_HZ * CM7_IPC / frame);
            fig["cm7_fpga_fps_384"] = json!(fpga_lines_s / f64::from(H));
            fig["cm7_fpga_lines_per_s"] = json!(fpga_lines_s);
            fig["vs_camera"] = json!(lines_s / CAMERA_LINES_PER_S);
            fig["fpga_vs_camera"] = json!(fpga_lines_s / CAMERA_LINES_PER_S);
        }
        println!("{line}");
        out.insert(name.to_string(), fig);
    }
    println!(
        "projection: {CM7_HZ:.0} Hz Cortex-M7 at {CM7_IPC} instruction/cycle, one Thumb-2 instruction per \
         host instruction; camera: {CAMERA_LINES_PER_S:.3e} lines/s (384 x 384 at 5000 fps)"
    );
    println!(
        "{}",
        json!({
            "bench": "firmware",
            "analyser_bytes": deploy::ANALYSER_BYTES,
            "frontend_bytes": frontend,
            "link_bytes": link,
            "station_bytes": deploy::STATION_BYTES,
            "camera_lines_per_s": CAMERA_LINES_PER_S,
            "cm7_hz": CM7_HZ,
            "cm7_ipc": CM7_IPC,
            "measured_frames": MEASURED,
            "workloads": out,
        })
    );
    Ok(())
}
