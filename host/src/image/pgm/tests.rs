//! PGM reader and writer tests; the bad files are made here.

use super::*;

fn ramp(w: u32, h: u32, depth: u8) -> GrayImage {
    let mut img = GrayImage::new(w, h, depth);
    let max = u32::from(max_for_depth(depth));
    for (i, p) in img.pixels.iter_mut().enumerate() {
        *p = ((i as u32 * 37) % (max + 1)) as u16;
    }
    img
}

fn round_trip(img: &GrayImage) -> GrayImage {
    let mut buf = Vec::new();
    write_pgm_to(img, &mut buf, "mem").unwrap();
    read_pgm_from(&buf[..], "mem").unwrap()
}

#[test]
fn p5_round_trips_8_10_16_bit() {
    for depth in [8, 10, 16] {
        let img = ramp(7, 5, depth);
        assert_eq!(round_trip(&img), img, "{depth}-bit");
    }
}

#[test]
fn p5_16_bit_is_big_endian_and_maxval_sets_depth() {
    let mut data = b"P5\n# a comment\n2 1\n1023\n".to_vec();
    data.extend_from_slice(&[0x03, 0xFF, 0x01, 0x02]);
    let img = read_pgm_from(&data[..], "be.pgm").unwrap();
    assert_eq!(img.bit_depth, 10);
    assert_eq!(img.pixels, vec![1023, 0x0102]);
}

#[test]
fn p2_ascii_is_read() {
    let text = b"P2 3 2 255\n# c\n0 1 2\n253 254 255\n";
    let img = read_pgm_from(&text[..], "a.pgm").unwrap();
    assert_eq!((img.width, img.height, img.bit_depth), (3, 2, 8));
    assert_eq!(img.pixels, vec![0, 1, 2, 253, 254, 255]);
}

#[test]
fn truncated_data_names_file_and_row() {
    let mut buf = Vec::new();
    write_pgm_to(&ramp(4, 3, 16), &mut buf, "x").unwrap();
    buf.truncate(buf.len() - 3);
    let err = read_pgm_from(&buf[..], "cut.pgm").unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ImageError::Truncated { .. }), "{msg}");
    assert!(
        msg.contains("cut.pgm") && msg.contains("row 2 of 3"),
        "{msg}"
    );
    let err = read_pgm_from(&b"P2 2 1 255 7"[..], "cut2.pgm").unwrap_err();
    assert!(matches!(err, ImageError::Truncated { .. }), "{err}");
}

#[test]
fn bad_headers_and_maxvals_are_errors() {
    for (data, want) in [
        (&b"P6 2 2 255\n"[..], "magic"),
        (&b"P5 2\n"[..], "height"),
        (&b"P5 0 2 255\n"[..], "size"),
        (&b"P5 2 x 255\n"[..], "height"),
        (&b""[..], "magic"),
        (&b"P5 99999999999999999999999 2 255\n"[..], "width"),
    ] {
        let err = read_pgm_from(data, "h.pgm").unwrap_err();
        assert!(
            matches!(err, ImageError::BadHeader { .. }) && err.to_string().contains(want),
            "{err}"
        );
    }
    for maxval in ["0", "65536", "100000"] {
        let data = format!("P5 1 1 {maxval}\n\0\0");
        let err = read_pgm_from(data.as_bytes(), "m.pgm").unwrap_err();
        assert!(matches!(err, ImageError::BadMaxval { .. }), "{err}");
        assert!(err.to_string().contains(maxval), "{err}");
    }
}

#[test]
fn whole_file_fast_path_agrees_with_the_row_reader() {
    let dir = std::env::temp_dir().join(format!("rebound-pgm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut img = GrayImage::new(0, 0, 0);
    let mut scratch = Vec::new();
    for depth in [8, 10, 16] {
        let want = ramp(9, 4, depth);
        let path = dir.join(format!("r{depth}.pgm"));
        write_pgm(&want, &path).unwrap();
        read_pgm_file_into(&path, &mut img, &mut scratch).unwrap();
        assert_eq!(img, want);
        assert_eq!(read_pgm(&path).unwrap(), want);
    }
    let p2 = dir.join("a.pgm");
    std::fs::write(&p2, "P2 2 1 1023 5 1023\n").unwrap();
    read_pgm_file_into(&p2, &mut img, &mut scratch).unwrap();
    assert_eq!((img.pixels.clone(), img.bit_depth), (vec![5, 1023], 10));
    let cut = dir.join("cut.pgm");
    std::fs::write(&cut, b"P5 4 2 65535\n\0\x01\0\x02\0\x03\0\x04\0\x05").unwrap();
    let err = read_pgm_file_into(&cut, &mut img, &mut scratch).unwrap_err();
    assert!(
        err.to_string().contains("cut.pgm") && err.to_string().contains("row 1 of 2 (2 of 8 bytes"),
        "{err}"
    );
    let hi = dir.join("hi.pgm");
    std::fs::write(&hi, b"P5 2 1 1023\n\x00\x01\x04\x00").unwrap();
    let err = read_pgm_file_into(&hi, &mut img, &mut scratch).unwrap_err();
    assert!(
        matches!(
            err,
            ImageError::AboveMaxval {
                x: 1,
                y: 0,
                value: 1024,
                ..
            }
        ),
        "{err}"
    );
    let err = read_pgm_file_into(&dir.join("none.pgm"), &mut img, &mut scratch).unwrap_err();
    assert!(matches!(err, ImageError::Io { .. }) && err.to_string().contains("none.pgm"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sample_above_maxval_is_an_error() {
    let mut data = b"P5 2 1 1023\n".to_vec();
    data.extend_from_slice(&[0x00, 0x01, 0x04, 0x00]);
    let err = read_pgm_from(&data[..], "hi.pgm").unwrap_err();
    assert!(
        matches!(
            err,
            ImageError::AboveMaxval {
                x: 1,
                y: 0,
                value: 1024,
                ..
            }
        ),
        "{err}"
    );
    let mut img = GrayImage::new(1, 1, 10);
    img.pixels[0] = 2000;
    assert!(write_pgm_to(&img, Vec::new(), "w").is_err());
}

mod no_panic {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// Any bytes after any header: an image or an error, never a panic; a returned image
        /// always has width * height pixels within maxval.
        #[test]
        fn arbitrary_pgm_bytes_never_panic(
            magic in prop::sample::select(vec!["P5", "P2", "P6", ""]),
            w in 0u32..20, h in 0u32..20, maxval in prop::sample::select(vec![0u32, 1, 255, 256, 1023, 65535, 65536]),
            body in proptest::collection::vec(any::<u8>(), 0..1200),
        ) {
            let mut data = format!("{magic} {w} {h} {maxval}\n").into_bytes();
            data.extend_from_slice(&body);
            if let Ok(img) = read_pgm_from(&data[..], "p.pgm") {
                prop_assert_eq!(img.pixels.len(), (w * h) as usize);
                prop_assert!(img.pixels.iter().all(|&p| u32::from(p) <= maxval));
            }
            // Completely arbitrary bytes too.
            let _ = read_pgm_from(&body[..], "q.pgm");
        }
    }
}
