//! `analyse bench firmware`: the firmware's budget. Static RAM of the firmware state (the shared
//! analyser for a 384-pixel-wide sensor with 64 blobs and 64 tracks, plus line checks and link
//! queue), host time, and the instructions per row and per frame counted by callgrind on the
//! station loop the board image runs, projected to a 480 MHz Cortex-M7
//! (`rebound_host::bench::firmware`).
//!
//! The counts come from this binary run again under callgrind with `--inner WORKLOAD`. Without
//! valgrind the counts are skipped with one line saying so.

use anyhow::Context;
use rebound_host::bench::callgrind;
use rebound_host::bench::firmware::{
    self, CAMERA_LINES_PER_S, CM7_HZ, CM7_IPC, Counts, H, MEASURED, Projection, RAM, WARM, Workload,
};
use rebound_host::experiment::JIANG2019;
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Skip the callgrind counts (host timing and static RAM only).
    #[arg(long)]
    no_callgrind: bool,
    /// Internal: run one workload once (this is what runs under callgrind).
    #[arg(long, hide = true, value_enum)]
    inner: Option<WorkloadArg>,
}

/// `--inner NAME`: the workloads by the library's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkloadArg(pub Workload);

impl clap::ValueEnum for WorkloadArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [WorkloadArg; 5] = {
            let mut v = [WorkloadArg(Workload::Empty); 5];
            let mut i = 0;
            while i < v.len() {
                v[i] = WorkloadArg(Workload::ALL[i]);
                i += 1;
            }
            v
        };
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()))
    }
}

/// Counts workload `w` with this binary under callgrind.
fn count(w: Workload) -> anyhow::Result<Counts> {
    let exe = std::env::current_exe().context("path of this binary")?;
    Ok(firmware::count(
        &exe,
        &["bench", "firmware", "--inner", w.name()],
        w,
    )?)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(WorkloadArg(w)) = args.inner {
        firmware::play_workload(w)?;
        return Ok(());
    }
    println!("static RAM on this host (x86-64; the thumbv7em image's layout is a little smaller):");
    println!(
        "  analyser Analyser<384, 64, 64>       {:>7} bytes (budget 65536)",
        RAM.analyser
    );
    println!(
        "    of which front end FrontEnd<384, 64> {:>5} bytes",
        RAM.frontend
    );
    println!(
        "  link queue ({} slots x {} bytes) {:>7} bytes",
        rebound_firmware::deploy::LINK_SLOTS,
        rebound_firmware::records::SLOT_LEN,
        RAM.link
    );
    println!(
        "  whole firmware state (BoardStation)   {:>7} bytes",
        RAM.station
    );
    let counting = !args.no_callgrind && callgrind::available();
    if !args.no_callgrind && !counting {
        println!("instruction counts skipped: valgrind (with callgrind_annotate) not found");
    }
    let mut out = serde_json::Map::new();
    let mut empty: Option<Counts> = None;
    println!(
        "{:<9} {:>10} {:>10} {:>11} {:>12} {:>10} {:>13} {:>8} {:>13} {:>9} {:>9}",
        "workload",
        "host ns/row",
        "host us/fr",
        "instr/row",
        "instr/frame",
        "pixel/row",
        "CM7 lines/s",
        "CM7 fps",
        "FPGA instr/fr",
        "FPGA fps",
        "2-core fps"
    );
    for w in Workload::ALL {
        let px = firmware::frames(w);
        let host_s = firmware::host_time(&px)?;
        let played = u64::from(WARM + MEASURED);
        let ns_row = host_s * 1e9 / (played * u64::from(H)) as f64;
        let us_frame = host_s * 1e6 / played as f64;
        let mut fig = json!({
            "what": w.what(),
            "host_ns_per_row": ns_row,
            "host_us_per_frame": us_frame,
        });
        let name = w.name();
        let mut line = format!("{name:<9} {ns_row:>10.1} {us_frame:>10.1}");
        if counting {
            let c = count(w)?;
            let c_empty = match empty {
                Some(e) => e,
                None => {
                    let e = if w == Workload::Empty {
                        c
                    } else {
                        count(Workload::Empty)?
                    };
                    empty = Some(e);
                    e
                }
            };
            let p = Projection::of(&c, &c_empty);
            let h = f64::from(H);
            line += &format!(
                " {:>11.0} {:>12.0} {:>10.0} {:>13.3e} {:>8.0} {:>13.0} {:>9.0} {:>9.0}",
                p.instr_per_row,
                p.instr_per_frame,
                p.per_pixel_instr_per_row,
                p.cm7_lines_per_s,
                p.cm7_lines_per_s / h,
                p.fpga_instr_per_frame,
                p.cm7_fpga_fps,
                p.dual_fpga_fps
            );
            fig["instr_per_row"] = json!(p.instr_per_row);
            fig["instr_per_frame"] = json!(p.instr_per_frame);
            fig["per_pixel_instr_per_row"] = json!(p.per_pixel_instr_per_row);
            fig["cm7_lines_per_s"] = json!(p.cm7_lines_per_s);
            fig["cm7_fps_384"] = json!(p.cm7_lines_per_s / h);
            fig["cm7_max_fps_frame_work"] = json!(p.cm7_max_fps_frame_work);
            fig["fpga_instr_per_frame"] = json!(p.fpga_instr_per_frame);
            fig["cm7_fpga_fps_384"] = json!(p.cm7_fpga_fps);
            fig["cm7_fpga_lines_per_s"] = json!(p.cm7_fpga_fps * h);
            fig["cm7_fpga_rows_lines_per_s"] = json!(p.cm7_fpga_rows_lines_per_s);
            fig["dual_cm7_fpga_fps_384"] = json!(p.dual_fpga_fps);
            fig["vs_camera"] = json!(p.cm7_lines_per_s / CAMERA_LINES_PER_S);
            fig["fpga_vs_camera"] = json!(p.cm7_fpga_fps * h / CAMERA_LINES_PER_S);
        }
        println!("{line}");
        out.insert(name.to_string(), fig);
    }
    println!(
        "projection: {CM7_HZ:.0} Hz Cortex-M7 at {CM7_IPC} instruction/cycle, one Thumb-2 instruction per \
         host instruction; camera: {CAMERA_LINES_PER_S:.3e} lines/s ({} x {} at {} fps)",
        JIANG2019.width_px, JIANG2019.height_px, JIANG2019.frame_rate_hz
    );
    println!(
        "FPGA: the FPGA thresholds, histograms and run-codes the pixels and sends blocks of runs of \
         whole rows (no MCU work for rows without particles) and the histogram at the frame end; \
         the MCU does everything else (labelling, threshold, tracking, impacts, records, link); \
         FPGA fps = {CM7_HZ:.0} x {CM7_IPC} / FPGA instr/fr; 2-core: the frame work (instr/frame) \
         on a second core of the same speed, pipelined (docs/validation/firmware.md)"
    );
    println!(
        "{}",
        json!({
            "bench": "firmware",
            "analyser_bytes": RAM.analyser,
            "frontend_bytes": RAM.frontend,
            "link_bytes": RAM.link,
            "station_bytes": RAM.station,
            "camera_lines_per_s": CAMERA_LINES_PER_S,
            "cm7_hz": CM7_HZ,
            "cm7_ipc": CM7_IPC,
            "measured_frames": MEASURED,
            "workloads": out,
        })
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn inner_takes_the_library_workload_names() {
        let names: Vec<String> = WorkloadArg::value_variants()
            .iter()
            .map(|w| w.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(names, Workload::ALL.map(|w| w.name().to_string()));
        for w in Workload::ALL {
            assert_eq!(WorkloadArg::from_str(w.name(), false), Ok(WorkloadArg(w)));
        }
        assert!(WorkloadArg::from_str("busy", false).is_err());
    }
}
