//! Grey-level images and the frame readers of `analyse frames`: PGM (P5 and P2), PNG grey and TIFF
//! grey (single and multi-page), and a streamed frame sequence over files and folders.
//!
//! Pixels are `u16` whatever the file's sample size; `bit_depth` says how many bits are significant
//! (PGM: from maxval, e.g. 1023 -> 10 bit; PNG/TIFF: the sample size). Every error names the file.

mod pgm;
mod png_file;
mod sequence;
mod tiff_file;

pub use pgm::{PgmReader, read_pgm, read_pgm_file_into, read_pgm_from, write_pgm, write_pgm_to};
pub use png_file::{read_png, read_png_from};
pub use sequence::{FrameSequence, natural_cmp};
pub use tiff_file::{TiffPages, read_tiff_pages, write_tiff_gray16};

use std::path::Path;

use thiserror::Error;

/// A grey image, row-major, origin top-left.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GrayImage {
    pub width: u32,
    pub height: u32,
    /// Significant bits per pixel (1..=16); every pixel is at most `2^bit_depth - 1`.
    pub bit_depth: u8,
    pub pixels: Vec<u16>,
}

impl GrayImage {
    /// A black image.
    pub fn new(width: u32, height: u32, bit_depth: u8) -> Self {
        Self {
            width,
            height,
            bit_depth,
            pixels: vec![0; width as usize * height as usize],
        }
    }

    /// Resize to `width` x `height` at `bit_depth`, every pixel `fill` (the buffer is reused).
    pub fn reset(&mut self, width: u32, height: u32, bit_depth: u8, fill: u16) {
        self.width = width;
        self.height = height;
        self.bit_depth = bit_depth;
        self.pixels.clear();
        self.pixels.resize(width as usize * height as usize, fill);
    }

    /// The largest value a pixel may take.
    pub fn max_value(&self) -> u16 {
        max_for_depth(self.bit_depth)
    }

    /// Row `y` (`None` past the last row).
    pub fn row(&self, y: u32) -> Option<&[u16]> {
        let w = self.width as usize;
        self.pixels.get(y as usize * w..(y as usize + 1) * w)
    }

    /// The rows top to bottom.
    pub fn rows(&self) -> impl Iterator<Item = &[u16]> {
        self.pixels.chunks_exact(self.width.max(1) as usize)
    }

    pub fn get(&self, x: u32, y: u32) -> Option<u16> {
        if x >= self.width {
            return None;
        }
        self.row(y).and_then(|r| r.get(x as usize).copied())
    }

    pub fn set(&mut self, x: u32, y: u32, v: u16) {
        if x < self.width && y < self.height {
            let i = y as usize * self.width as usize + x as usize;
            if let Some(p) = self.pixels.get_mut(i) {
                *p = v;
            }
        }
    }

    /// Size and depth, what every frame of a sequence must share.
    pub fn format(&self) -> FrameFormat {
        FrameFormat {
            width: self.width,
            height: self.height,
            bit_depth: self.bit_depth,
        }
    }
}

/// Width, height and bit depth of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameFormat {
    pub width: u32,
    pub height: u32,
    pub bit_depth: u8,
}

impl std::fmt::Display for FrameFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{} {}-bit", self.width, self.height, self.bit_depth)
    }
}

/// `2^bits - 1`, saturating at 16 bits.
pub fn max_for_depth(bits: u8) -> u16 {
    if bits >= 16 {
        u16::MAX
    } else {
        (1u16 << bits) - 1
    }
}

/// The bits needed for values up to `maxval` (1023 -> 10, 255 -> 8, 1000 -> 10).
pub fn depth_for_max(maxval: u16) -> u8 {
    (16 - maxval.leading_zeros()) as u8
}

/// The depth of 16-bit samples given the significant bits a file declares (PNG sBIT, TIFF
/// MaxSampleValue): the declared bits when every pixel fits them (the data sit in the low bits),
/// 16 otherwise (no declaration, or data scaled up to the full range, which 16 bits read right).
pub fn declared_depth(declared: Option<u8>, pixels: &[u16]) -> u8 {
    match declared {
        Some(b) if (1..16).contains(&b) => {
            let max = pixels.iter().copied().max().unwrap_or(0);
            if max <= max_for_depth(b) { b } else { 16 }
        }
        _ => 16,
    }
}

/// The significant bits of 16-bit samples read from the data alone: the bits the largest pixel
/// needs, rounded up to an even count of at least 8 (cameras write 8, 10, 12, 14 or 16 bits).
pub fn depth_from_data(pixels: &[u16]) -> u8 {
    let needed = depth_for_max(pixels.iter().copied().max().unwrap_or(0));
    (needed.max(8) + 1) & !1
}

#[derive(Debug, Error)]
pub enum ImageError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: bad header: {what}")]
    BadHeader { path: String, what: String },
    #[error("{path}: maxval {maxval} is out of range (1..=65535)")]
    BadMaxval { path: String, maxval: u64 },
    #[error("{path}: truncated: {what}")]
    Truncated { path: String, what: String },
    #[error("{path}: pixel ({x}, {y}) is {value}, above maxval {maxval}")]
    AboveMaxval {
        path: String,
        x: u32,
        y: u32,
        value: u16,
        maxval: u16,
    },
    #[error("{path}: unsupported: {what}")]
    Unsupported { path: String, what: String },
    #[error("{path}: {source}")]
    Png {
        path: String,
        #[source]
        source: png::DecodingError,
    },
    #[error("{path}: {source}")]
    PngEncode {
        path: String,
        #[source]
        source: png::EncodingError,
    },
    #[error("{path}: {source}")]
    Tiff {
        path: String,
        #[source]
        source: tiff::TiffError,
    },
    #[error(
        "{path}: frame {frame} is {got}, but the sequence began with {expected} frames (every frame must have the first frame's size and bit depth)"
    )]
    FormatChange {
        path: String,
        frame: u64,
        expected: FrameFormat,
        got: FrameFormat,
    },
    #[error(
        "{path}: pixel ({x}, {y}) is {value}, above {max}, the largest value of the {bits} significant bits {source_of_bits}"
    )]
    AboveDepth {
        path: String,
        x: u32,
        y: u32,
        value: u16,
        max: u16,
        bits: u8,
        source_of_bits: String,
    },
    #[error("{path}: no frames (no .pgm, .tif, .tiff or .png files)")]
    NoFrames { path: String },
    #[error("{path}: no such file or folder")]
    Missing { path: String },
    #[error("{path}: not a frame file (expected .pgm, .pnm, .tif, .tiff or .png)")]
    UnknownFormat { path: String },
}

pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> ImageError + '_ {
    move |source| ImageError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The kind of frame file, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    Pgm,
    Tiff,
    Png,
}

impl FileKind {
    pub fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "pgm" | "pnm" => Some(Self::Pgm),
            "tif" | "tiff" => Some(Self::Tiff),
            "png" => Some(Self::Png),
            _ => None,
        }
    }
}

/// Read one image file (the first page of a TIFF), by extension.
pub fn read_image(path: &Path) -> Result<GrayImage, ImageError> {
    match FileKind::of(path) {
        Some(FileKind::Pgm) => read_pgm(path),
        Some(FileKind::Png) => read_png(path),
        Some(FileKind::Tiff) => {
            let mut pages = read_tiff_pages(path)?;
            pages.next_page()?.ok_or_else(|| ImageError::NoFrames {
                path: path.display().to_string(),
            })
        }
        None => Err(ImageError::UnknownFormat {
            path: path.display().to_string(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_and_max_agree() {
        assert_eq!(depth_for_max(1023), 10);
        assert_eq!(depth_for_max(255), 8);
        assert_eq!(depth_for_max(1000), 10);
        assert_eq!(depth_for_max(65535), 16);
        assert_eq!(depth_for_max(1), 1);
        for b in 1..=16u8 {
            assert_eq!(depth_for_max(max_for_depth(b)), b);
        }
    }

    #[test]
    fn rows_and_pixels() {
        let mut img = GrayImage::new(3, 2, 10);
        img.set(2, 1, 7);
        img.set(3, 1, 9); // outside: ignored
        assert_eq!(img.get(2, 1), Some(7));
        assert_eq!(img.get(3, 1), None);
        assert_eq!(img.row(1), Some(&[0, 0, 7][..]));
        assert_eq!(img.row(2), None);
        assert_eq!(img.rows().count(), 2);
        assert_eq!(img.max_value(), 1023);
    }
}
