//! Link check: the `shared` front end in a `#![no_std] #![no_main]` Cortex-M binary with no global
//! allocator, so any allocation anywhere in it fails the build. It streams a synthetic frame (a
//! dark blob on a noisy bright background) and computes the blob features.
//!
//! Built for `thumbv7em-none-eabihf` by CI; on the host the same code runs as a normal program
//! (`cargo run -p rebound-firmware --bin link-check`) so workspace builds and tests stay green.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use core::hint::black_box;
// With `--features defmt` the library logs; the RTT transport is the logger (and cortex-m's
// single-core critical section guards it).
use rebound_shared::{FrontEnd, FrontEndConfig};
#[cfg(all(target_os = "none", feature = "defmt"))]
use {cortex_m as _, defmt_rtt as _};

const WIDTH: usize = 384;
const HEIGHT: u16 = 16;

/// Streams one synthetic frame; returns (blobs found, sum of their areas, last orientation).
fn run() -> (u32, u32, i32) {
    let cfg = FrontEndConfig {
        height: HEIGHT,
        first_threshold: Some(500),
        ..FrontEndConfig::jiang2019()
    };
    let Ok(mut fe) = FrontEnd::<WIDTH, 64>::new(cfg) else {
        return (0, 0, 0);
    };
    let (mut n, mut area, mut orient) = (0u32, 0u32, 0i32);
    let mut sink = |b: rebound_shared::Blob| {
        let f = b.features();
        n += 1;
        area += f.area;
        orient = f.orientation_mdeg;
    };
    fe.begin_frame(0);
    let mut row = [0u16; WIDTH];
    let mut noise = 0x1234_5678u32;
    for y in 0..HEIGHT {
        for (x, px) in row.iter_mut().enumerate() {
            noise ^= noise << 13;
            noise ^= noise >> 17;
            noise ^= noise << 5;
            let inside =
                (100..106).contains(&x) && (4..9).contains(&y) && x - 100 >= usize::from(y - 4);
            *px = if inside { 150 } else { 800 } + (noise & 31) as u16;
        }
        let _ = fe.push_row(black_box(&row), &mut sink);
    }
    let _ = fe.end_frame(&mut sink);
    (n, area, orient)
}

#[cfg(target_os = "none")]
#[cortex_m_rt::entry]
fn main() -> ! {
    let result = run();
    loop {
        black_box(&result);
    }
}

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let (n, area, orient) = run();
    println!("link-check frame: {n} blob(s), {area} px, orientation {orient} mdeg");
}
