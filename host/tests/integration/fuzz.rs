//! Property tests of every reader of outside input on arbitrary and damaged bytes (stable Rust,
//! proptest; the PGM and TIFF readers have theirs beside the code): a result or an error, never a
//! panic; sizes above the limits of `rebound_host::limits` are errors before any allocation; a
//! damaged record stream loses only counted frames. Sized to run in seconds on CI.

use std::io::Cursor;

use proptest::prelude::*;
use rebound_host::analysis::record_stream::{StreamWriter, decode_stream};
use rebound_host::camera::Scenario;
use rebound_host::collisions::CollisionTable;
use rebound_host::feeder::FeederScenario;
use rebound_host::image::read_png_from;
use rebound_host::limits::MAX_IMAGE_PIXELS;
use rebound_shared::record::{FrameRecord, Record};

fn png_bytes(w: u32, h: u32, depth: png::BitDepth, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(depth);
        let mut wr = enc.write_header().unwrap();
        wr.write_image_data(data).unwrap();
    }
    out
}

/// `bytes` with the IHDR width and height replaced and the chunk's CRC fixed, so the decoder
/// believes the size.
fn with_header_size(mut bytes: Vec<u8>, w: u32, h: u32) -> Vec<u8> {
    // Signature (8), length (4), "IHDR" (4), then width and height.
    bytes[16..20].copy_from_slice(&w.to_be_bytes());
    bytes[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    bytes
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn frame_record(i: u32) -> Record {
    Record::Frame(FrameRecord {
        frame: i,
        threshold: 500 + (i % 7) as u16,
        ..Default::default()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// PNG: damaged files and hostile header sizes give an image of width x height pixels or an
    /// error; a header above the limits is refused, whatever the data.
    #[test]
    fn png_reader_never_panics(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
        cut in any::<prop::sample::Index>(),
        w in 1u32..200_000, h in 1u32..200_000,
        sixteen in any::<bool>(),
    ) {
        let depth = if sixteen { png::BitDepth::Sixteen } else { png::BitDepth::Eight };
        let bpp = if sixteen { 2 } else { 1 };
        let data: Vec<u8> = (0..9 * 7 * bpp).map(|i| (i * 37 % 251) as u8).collect();
        let good = png_bytes(9, 7, depth, &data);
        let hostile = with_header_size(good.clone(), w, h);
        match read_png_from(Cursor::new(hostile), "h.png") {
            Ok(img) => prop_assert_eq!(img.pixels.len(), img.width as usize * img.height as usize),
            Err(e) => {
                let too_big = u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS
                    || u64::from(w.max(h)) > rebound_host::limits::MAX_IMAGE_SIDE;
                prop_assert!(e.to_string().contains("h.png"), "{}", e);
                if too_big {
                    prop_assert!(e.to_string().contains("limit"), "{}", e);
                }
            }
        }
        let mut bytes = good;
        for (i, v) in flips {
            let k = i.index(bytes.len());
            bytes[k] ^= v;
        }
        bytes.truncate(cut.index(bytes.len() + 1));
        if let Ok(img) = read_png_from(Cursor::new(bytes), "d.png") {
            prop_assert_eq!(img.pixels.len(), img.width as usize * img.height as usize);
        }
    }

    /// Record stream: arbitrary bytes decode to records and counted drops; a valid stream with
    /// bytes flipped loses only the frames the flips hit (each flip damages at most two).
    #[test]
    fn record_decoder_counts_what_it_drops(
        junk in proptest::collection::vec(any::<u8>(), 0..600),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 0..4),
    ) {
        let d = decode_stream(Cursor::new(&junk), "junk.bin").unwrap();
        let pieces = junk.split(|&b| b == 0).filter(|p| !p.is_empty()).count() as u64;
        prop_assert!(
            d.stats.records + d.stats.dropped_frames + d.stats.truncated >= pieces.min(1),
            "{:?}", d.stats
        );
        let n = 40u32;
        let mut w = StreamWriter::new(Vec::new(), "mem");
        for i in 0..n {
            w.write(&frame_record(i)).unwrap();
        }
        let mut bytes = w.finish().unwrap();
        let k = flips.len() as u64;
        for (i, v) in flips {
            let at = i.index(bytes.len());
            bytes[at] ^= v;
        }
        let d = decode_stream(Cursor::new(&bytes), "flipped.bin").unwrap();
        prop_assert!(d.stats.records + 2 * k >= u64::from(n), "{:?}", d.stats);
        prop_assert!(d.stats.records <= u64::from(n) + k, "{:?}", d.stats);
        if d.stats.records < u64::from(n) {
            prop_assert!(d.stats.dropped_frames + d.stats.truncated > 0, "{:?}", d.stats);
        }
    }

    /// collisions.csv: damaged tables are read or refused with the file's name, never a panic.
    #[test]
    fn collisions_reader_never_panics(
        cells in proptest::collection::vec(
            prop::sample::select(vec!["", "NaN", "inf", "-1", "0.5", "1e308", "x", "1,2", "\""]),
            0..40),
        cut in any::<prop::sample::Index>(),
        junk in proptest::collection::vec(any::<u8>(), 0..300),
    ) {
        let header = "track,impact_frame,e,en,et,omega2,theta1,theta2,dtheta,v1,v1n,v1t,v2,v2n,v2t,area_cv,aspect_cv,qualified\n";
        let mut text = header.to_string();
        for row in cells.chunks(18) {
            text.push_str(&row.join(","));
            text.push('\n');
        }
        let keep = cut.index(text.len() + 1);
        let bytes = text.as_bytes()[..keep].to_vec();
        match CollisionTable::read_from(Cursor::new(bytes), "c.csv") {
            Ok(t) => prop_assert!(t.rows.len() <= cells.len() / 18 + 1),
            Err(e) => prop_assert!(e.to_string().contains("c.csv"), "{}", e),
        }
        if let Err(e) = CollisionTable::read_from(Cursor::new(junk), "j.csv") {
            prop_assert!(e.to_string().contains("j.csv"), "{}", e);
        }
    }

    /// Scenario TOML (render and feeder): any number in any field, and arbitrary text, is a
    /// scenario within the limits or an error; never a panic, never a NaN accepted.
    #[test]
    fn scenario_toml_is_valid_or_refused(
        pick in any::<prop::sample::Index>(),
        value in prop::sample::select(vec![
            "nan", "inf", "-inf", "-1", "0", "1e9", "1e12", "1e300", "4294967296",
            "18446744073709551615", "\"x\"", "[]", "0.5",
        ]),
        text in "[ -~\n]{0,200}",
    ) {
        for (default, render) in [
            (Scenario::jiang2019().to_toml(), true),
            (toml::to_string(&FeederScenario::jiang2019()).unwrap(), false),
        ] {
            let lines: Vec<&str> = default.lines().collect();
            let numeric: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains(" = ") && !lines[i].contains('"'))
                .collect();
            let i = numeric[pick.index(numeric.len())];
            let key = lines[i].split(" = ").next().unwrap_or("");
            let mut changed: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            changed[i] = format!("{key} = {value}");
            let changed = changed.join("\n");
            let non_finite = ["nan", "inf", "-inf"].contains(&value);
            if render {
                if let Ok(s) = Scenario::from_toml(&changed) {
                    prop_assert!(!non_finite, "{} = {} accepted", key, value);
                    prop_assert!(u64::from(s.frames) <= rebound_host::limits::MAX_RENDER_FRAMES);
                }
                let _ = Scenario::from_toml(&text);
            } else {
                let parsed: Result<FeederScenario, _> = toml::from_str(&changed);
                if let Ok(s) = parsed {
                    prop_assert!(!non_finite || s.validate().is_err(), "{} = {} accepted", key, value);
                }
                let parsed: Result<FeederScenario, _> = toml::from_str(&text);
                if let Ok(s) = parsed {
                    let _ = s.validate();
                }
            }
        }
    }
}
