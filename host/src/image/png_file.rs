//! PNG grey images (1-16 bit; depths below 8 are expanded to 8 bit by the decoder). Colour and
//! palette PNGs are refused: a camera frame is grey, and silently converting colour would hide a
//! wrong input.

use std::fs::File;
use std::io::{BufRead, BufReader, Seek};
use std::path::Path;

use super::{GrayImage, ImageError, declared_depth, io_err};
use crate::limits::{MAX_IMAGE_PIXELS, check_image};

pub fn read_png(path: &Path) -> Result<GrayImage, ImageError> {
    let file = File::open(path).map_err(io_err(path))?;
    read_png_from(BufReader::new(file), &path.display().to_string())
}

/// [`read_png`] from any reader; `name` is used in error messages. The header's size is checked
/// against [`crate::limits`] before any pixel buffer exists, and the decoder is held to the same
/// byte count, so a small file that inflates to gigabytes (a zlib bomb) stops with an error.
pub fn read_png_from(input: impl BufRead + Seek, name: &str) -> Result<GrayImage, ImageError> {
    let name = name.to_string();
    let png_err = |source| ImageError::Png {
        path: name.clone(),
        source,
    };
    let limit = MAX_IMAGE_PIXELS * 2;
    let mut decoder = png::Decoder::new_with_limits(
        input,
        png::Limits {
            bytes: usize::try_from(limit).unwrap_or(usize::MAX),
        },
    );
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(png_err)?;
    let info = reader.info();
    check_image(u64::from(info.width), u64::from(info.height)).map_err(|e| {
        ImageError::BadHeader {
            path: name.clone(),
            what: e.to_string(),
        }
    })?;
    let color = info.color_type;
    if color != png::ColorType::Grayscale {
        return Err(ImageError::Unsupported {
            path: name,
            what: format!(
                "PNG colour type {} (only grey PNGs are frames)",
                match color {
                    png::ColorType::Rgb => "RGB",
                    png::ColorType::Rgba => "RGBA",
                    png::ColorType::GrayscaleAlpha => "grey with alpha",
                    png::ColorType::Indexed => "palette",
                    png::ColorType::Grayscale => "grey",
                }
            ),
        });
    }
    // sBIT: the significant bits the writer declares for 16-bit samples (a 10-bit camera).
    let significant = info
        .sbit
        .as_deref()
        .and_then(|b| b.first().copied())
        .filter(|&b| (1..16).contains(&b));
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| ImageError::Unsupported {
            path: name.clone(),
            what: "PNG too large".into(),
        })?;
    let mut buf = vec![0u8; size];
    let out = reader.next_frame(&mut buf).map_err(png_err)?;
    let (w, h) = (out.width as usize, out.height as usize);
    let bytes = buf.get(..out.buffer_size()).unwrap_or(&buf);
    let (depth, pixels): (u8, Vec<u16>) = match out.bit_depth {
        png::BitDepth::Sixteen => (
            16,
            bytes
                .chunks_exact(out.line_size)
                .flat_map(|line| line.chunks_exact(2).take(w))
                .map(|b| u16::from_be_bytes([b[0], b[1]]))
                .collect(),
        ),
        _ => (
            8,
            bytes
                .chunks_exact(out.line_size)
                .flat_map(|line| line.iter().take(w))
                .map(|&b| u16::from(b))
                .collect(),
        ),
    };
    if pixels.len() != w * h {
        return Err(ImageError::Truncated {
            path: name,
            what: format!("{} of {} pixels decoded", pixels.len(), w * h),
        });
    }
    let bit_depth = if depth == 16 {
        declared_depth(significant, &pixels)
    } else {
        depth
    };
    Ok(GrayImage {
        width: out.width,
        height: out.height,
        bit_depth,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_png(
        path: &Path,
        w: u32,
        h: u32,
        depth: png::BitDepth,
        color: png::ColorType,
        data: &[u8],
    ) {
        let file = File::create(path).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_color(color);
        enc.set_depth(depth);
        let mut wr = enc.write_header().unwrap();
        wr.write_image_data(data).unwrap();
    }

    /// `png` with an sBIT chunk of `bits` inserted after IHDR.
    fn with_sbit(png: &[u8], bits: u8) -> Vec<u8> {
        let mut crc = 0xffff_ffffu32;
        for &b in b"sBIT".iter().chain(&[bits]) {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    0xedb8_8320 ^ (crc >> 1)
                } else {
                    crc >> 1
                };
            }
        }
        let ihdr_end = 8 + 4 + 4 + 13 + 4;
        let mut out = png[..ihdr_end].to_vec();
        out.extend(1u32.to_be_bytes());
        out.extend(b"sBIT");
        out.push(bits);
        out.extend((!crc).to_be_bytes());
        out.extend(&png[ihdr_end..]);
        out
    }

    #[test]
    fn sixteen_bit_png_takes_its_sbit_when_the_pixels_fit() {
        let encode = |pixels: &[u16]| {
            let mut out = Vec::new();
            let mut enc = png::Encoder::new(&mut out, pixels.len() as u32, 1);
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(png::BitDepth::Sixteen);
            let bytes: Vec<u8> = pixels.iter().flat_map(|p| p.to_be_bytes()).collect();
            enc.write_header()
                .unwrap()
                .write_image_data(&bytes)
                .unwrap();
            out
        };
        let low = encode(&[0, 512, 1023]);
        let read = |b: Vec<u8>| read_png_from(std::io::Cursor::new(b), "s.png").unwrap();
        assert_eq!(read(with_sbit(&low, 10)).bit_depth, 10);
        assert_eq!(read(low.clone()).bit_depth, 16);
        // Scaled up to the full range (the low bits zero): read as 16 bit, which is right.
        let high = encode(&[0, 512 << 6, 1023 << 6]);
        assert_eq!(read(with_sbit(&high, 10)).bit_depth, 16);
        assert_eq!(read(with_sbit(&low, 10)).pixels, vec![0, 512, 1023]);
    }

    #[test]
    fn grey_8_and_16_bit_and_colour_refused() {
        let dir = std::env::temp_dir().join(format!("rebound-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p8 = dir.join("g8.png");
        write_png(
            &p8,
            3,
            1,
            png::BitDepth::Eight,
            png::ColorType::Grayscale,
            &[0, 128, 255],
        );
        let img = read_png(&p8).unwrap();
        assert_eq!((img.width, img.height, img.bit_depth), (3, 1, 8));
        assert_eq!(img.pixels, vec![0, 128, 255]);

        let p16 = dir.join("g16.png");
        write_png(
            &p16,
            2,
            2,
            png::BitDepth::Sixteen,
            png::ColorType::Grayscale,
            &[1, 2, 0, 5, 255, 255, 0, 0],
        );
        let img = read_png(&p16).unwrap();
        assert_eq!(img.bit_depth, 16);
        assert_eq!(img.pixels, vec![0x0102, 5, 65535, 0]);

        let rgb = dir.join("rgb.png");
        write_png(
            &rgb,
            1,
            1,
            png::BitDepth::Eight,
            png::ColorType::Rgb,
            &[1, 2, 3],
        );
        let err = read_png(&rgb).unwrap_err();
        assert!(
            matches!(err, ImageError::Unsupported { .. }) && err.to_string().contains("rgb.png"),
            "{err}"
        );

        let bad = dir.join("bad.png");
        let full = std::fs::read(&p16).unwrap();
        std::fs::write(&bad, &full[..full.len() / 2]).unwrap();
        let err = read_png(&bad).unwrap_err();
        assert!(err.to_string().contains("bad.png"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
