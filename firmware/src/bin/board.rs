//! The firmware image for a Cortex-M7 board (STM32H743-class: 480 MHz, 2 MiB flash, 512 KiB AXI
//! SRAM; see `memory.x`). Everything here except the lines marked BOARD-SPECIFIC is the portable
//! core of `rebound-firmware`, tested on the host.
//!
//! Build: `cargo build --release --target thumbv7em-none-eabihf -p rebound-firmware --bin rebound-board`
//! (add `--features defmt` for RTT logging). Flash and run with probe-rs:
//! `probe-rs run --chip STM32H743ZITx target/thumbv7em-none-eabihf/release/rebound-board`.
//!
//! On the host this file compiles to a stub that says so, so `cargo test --workspace` builds it.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod image {
    use cortex_m_rt::entry;
    #[cfg(feature = "defmt")]
    use defmt_rtt as _;
    use panic_probe as _;

    use rebound_firmware::deploy::{self, BoardStation};
    use rebound_firmware::feeder::{ControlledRate, Feeder};
    use rebound_firmware::panel::{Panel, PanelConfig};
    use rebound_firmware::pattern::{PatternConfig, TestPattern};
    use rebound_firmware::placeholder::{CountingSerial, HeldHigh, MemoryDrive, MemoryLed};
    use rebound_firmware::station::Board;
    use rebound_shared::feeder::FeederConfig;

    #[entry]
    fn main() -> ! {
        // The whole firmware state lives in one static (.bss), not on the stack.
        let station: &'static mut BoardStation = cortex_m::singleton!(
            : BoardStation = deploy::board_station(384, 384).expect("the board configuration is valid")
        )
        .expect("main runs once");

        // BOARD-SPECIFIC: clocks (480 MHz), caches, and the drivers below come from the board's HAL.
        // BOARD-SPECIFIC: the camera. Replace the test pattern by the DCMI + DMA (or FPGA FIFO)
        // driver implementing `rebound_firmware::line::LineSource`.
        let lines = TestPattern::<{ deploy::WIDTH }, 64>::new(PatternConfig::jiang2019(50, 1), 0)
            .expect("384 px fit");
        let mut board = Board {
            lines,
            // BOARD-SPECIFIC: the UART (or USB CDC) transmitter carrying the records.
            serial: CountingSerial::default(),
            // BOARD-SPECIFIC: the timer driving the feeder's power stage.
            feeder: Feeder::new(
                MemoryDrive::default(),
                // The feeder-rate controller, each frame from the analyser's counts; it starts at
                // the park setpoint (50 Hz). BOARD-SPECIFIC: call `board.feeder.rate_mut().tick(ms)`
                // from a millisecond clock so the feeder parks when the camera stops.
                ControlledRate::<8>::new(FeederConfig::jiang2019())
                    .expect("the paper's feeder configuration is valid"),
            ),
            // BOARD-SPECIFIC: trigger switch and status LED GPIOs.
            panel: Panel::new(HeldHigh, MemoryLed::default(), PanelConfig::default()),
        };
        loop {
            station.poll(&mut board);
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!("rebound-board is the Cortex-M7 image: build it with --target thumbv7em-none-eabihf");
}
