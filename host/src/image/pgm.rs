//! PGM (netpbm grey map): binary P5 and ASCII P2. Samples are one byte when maxval < 256 and two
//! bytes, most significant first, otherwise (as the format says); maxval gives the bit depth.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::Path;

use super::{GrayImage, ImageError, depth_for_max, io_err, max_for_depth};

/// A PGM whose header has been read; the pixels are read row by row into the caller's buffer.
#[derive(Debug)]
pub struct PgmReader<R> {
    input: R,
    name: String,
    pub width: u32,
    pub height: u32,
    pub maxval: u16,
    ascii: bool,
    next_row: u32,
    bytes: Vec<u8>,
}

impl PgmReader<BufReader<File>> {
    pub fn open(path: &Path) -> Result<Self, ImageError> {
        let file = File::open(path).map_err(io_err(path))?;
        Self::new(
            BufReader::with_capacity(1 << 16, file),
            &path.display().to_string(),
        )
    }
}

impl<R: BufRead> PgmReader<R> {
    /// Parse the header; `name` is used in error messages.
    pub fn new(mut input: R, name: &str) -> Result<Self, ImageError> {
        let bad = |what: String| ImageError::BadHeader {
            path: name.to_string(),
            what,
        };
        let io = |source| ImageError::Io {
            path: name.to_string(),
            source,
        };
        let mut magic = [0u8; 2];
        let got = read_full(&mut input, &mut magic).map_err(io)?;
        let ascii = match &magic[..got] {
            b"P5" => false,
            b"P2" => true,
            other => {
                return Err(bad(format!(
                    "magic number is {:?}, expected \"P5\" or \"P2\"",
                    String::from_utf8_lossy(other)
                )));
            }
        };
        let mut field = |what: &str| -> Result<u64, ImageError> {
            header_number(&mut input)
                .map_err(io)?
                .ok_or_else(|| bad(format!("missing or non-numeric {what}")))
        };
        let width = field("width")?;
        let height = field("height")?;
        let maxval = field("maxval")?;
        // A malformed header must not make us allocate gigabytes: the size is checked first.
        if width == 0 || height == 0 {
            return Err(bad(format!(
                "size {width}x{height} (each side must be at least 1)"
            )));
        }
        crate::limits::check_image(width, height).map_err(|e| bad(e.to_string()))?;
        if maxval == 0 || maxval > 65535 {
            return Err(ImageError::BadMaxval {
                path: name.to_string(),
                maxval,
            });
        }
        // header_number consumed exactly the one whitespace byte that ends the header.
        Ok(Self {
            input,
            name: name.to_string(),
            width: width as u32,
            height: height as u32,
            maxval: maxval as u16,
            ascii,
            next_row: 0,
            bytes: Vec::new(),
        })
    }

    pub fn bit_depth(&self) -> u8 {
        depth_for_max(self.maxval)
    }

    /// Read the next row into `row` (`width` long). `Ok(false)` after the last row.
    pub fn read_row(&mut self, row: &mut [u16]) -> Result<bool, ImageError> {
        if self.next_row >= self.height {
            return Ok(false);
        }
        let w = self.width as usize;
        let Some(row) = row.get_mut(..w) else {
            return Err(ImageError::Unsupported {
                path: self.name.clone(),
                what: format!("row buffer of {} for width {w}", row.len()),
            });
        };
        let y = self.next_row;
        if self.ascii {
            self.read_ascii_row(row, y)?;
        } else {
            self.read_binary_row(row, y)?;
        }
        self.next_row += 1;
        Ok(true)
    }

    fn read_binary_row(&mut self, row: &mut [u16], y: u32) -> Result<(), ImageError> {
        let wide = self.maxval > 255;
        let n = row.len() * if wide { 2 } else { 1 };
        self.bytes.resize(n, 0);
        let got = read_full(&mut self.input, &mut self.bytes).map_err(|source| ImageError::Io {
            path: self.name.clone(),
            source,
        })?;
        if got < n {
            return Err(ImageError::Truncated {
                path: self.name.clone(),
                what: format!(
                    "pixel data ends in row {y} of {} ({got} of {n} bytes of that row)",
                    self.height
                ),
            });
        }
        convert_row(&self.bytes, wide, row);
        check_row(row, self.maxval, y, &self.name)
    }

    fn read_ascii_row(&mut self, row: &mut [u16], y: u32) -> Result<(), ImageError> {
        for (x, p) in row.iter_mut().enumerate() {
            let v = header_number(&mut self.input).map_err(|source| ImageError::Io {
                path: self.name.clone(),
                source,
            })?;
            let Some(v) = v else {
                return Err(ImageError::Truncated {
                    path: self.name.clone(),
                    what: format!("missing or non-numeric sample at ({x}, {y})"),
                });
            };
            if v > u64::from(self.maxval) {
                return Err(ImageError::AboveMaxval {
                    path: self.name.clone(),
                    x: x as u32,
                    y,
                    value: v.min(65535) as u16,
                    maxval: self.maxval,
                });
            }
            *p = v as u16;
        }
        Ok(())
    }

    /// Read all remaining rows into `img`, resizing it to this file's format.
    pub fn read_into(&mut self, img: &mut GrayImage) -> Result<(), ImageError> {
        img.width = self.width;
        img.height = self.height;
        img.bit_depth = self.bit_depth();
        img.pixels
            .resize(self.width as usize * self.height as usize, 0);
        let w = self.width as usize;
        let start = self.next_row as usize;
        for row in img.pixels.chunks_exact_mut(w).skip(start) {
            self.read_row(row)?;
        }
        Ok(())
    }
}

/// Samples of one row from their bytes (big-endian pairs when `wide`). Kept branch-free so the
/// compiler vectorises it: this loop is most of the time of reading a recording.
fn convert_row(bytes: &[u8], wide: bool, row: &mut [u16]) {
    if wide {
        for (p, b) in row.iter_mut().zip(bytes.chunks_exact(2)) {
            *p = u16::from_be_bytes([b[0], b[1]]);
        }
    } else {
        for (p, &b) in row.iter_mut().zip(bytes) {
            *p = u16::from(b);
        }
    }
}

/// Big-endian samples read in place to native ones; the row's largest. One pass, in fixed-size
/// chunks so that it compiles to vector shifts (the reading's whole per-pixel cost).
fn swap_row(row: &mut [u16]) -> u16 {
    let mut hi = [0u16; 16];
    let mut chunks = row.chunks_exact_mut(16);
    for c in &mut chunks {
        for (p, h) in c.iter_mut().zip(hi.iter_mut()) {
            let v = u16::from_be(*p);
            *p = v;
            *h = (*h).max(v);
        }
    }
    let mut top = hi.iter().copied().max().unwrap_or(0);
    for p in chunks.into_remainder() {
        *p = u16::from_be(*p);
        top = top.max(*p);
    }
    top
}

/// The first sample above maxval is an error (the format forbids it).
fn check_row(row: &[u16], maxval: u16, y: u32, name: &str) -> Result<(), ImageError> {
    if row.iter().copied().max().unwrap_or(0) <= maxval {
        return Ok(());
    }
    let (x, &value) = row
        .iter()
        .enumerate()
        .find(|(_, v)| **v > maxval)
        .unwrap_or((0, &0));
    Err(ImageError::AboveMaxval {
        path: name.to_string(),
        x: x as u32,
        y,
        value,
        maxval,
    })
}

/// Read a whole PGM file into `img`, through `scratch` for 8-bit samples (both reused from frame
/// to frame: no allocation per frame once they have grown). This is the fast path of a frame
/// sequence: 16-bit samples are read straight into the frame's pixels and byte-swapped there,
/// one pass over the frame (a copy through a file-sized buffer was most of the reading's time).
pub fn read_pgm_file_into(
    path: &Path,
    img: &mut GrayImage,
    scratch: &mut Vec<u8>,
) -> Result<(), ImageError> {
    let file = File::open(path).map_err(io_err(path))?;
    let name = path.display().to_string();
    // A small buffer for the header; the pixels bypass it (reads larger than it go straight
    // into the destination).
    let mut r = PgmReader::new(BufReader::with_capacity(4096, file), &name)?;
    if r.ascii {
        return r.read_into(img);
    }
    let (w, h) = (r.width as usize, r.height as usize);
    let wide = r.maxval > 255;
    let row_bytes = w * if wide { 2 } else { 1 };
    img.width = r.width;
    img.height = r.height;
    img.bit_depth = depth_for_max(r.maxval);
    img.pixels.resize(w * h, 0);
    let io = |source| ImageError::Io {
        path: name.clone(),
        source,
    };
    let got = if wide {
        read_full(&mut r.input, bytemuck::cast_slice_mut(&mut img.pixels[..])).map_err(io)?
    } else {
        scratch.resize(w * h, 0);
        read_full(&mut r.input, scratch).map_err(io)?
    };
    if got < row_bytes * h {
        let rows = got / row_bytes;
        return Err(ImageError::Truncated {
            path: name,
            what: format!(
                "pixel data ends in row {rows} of {h} ({} of {row_bytes} bytes of that row)",
                got - rows * row_bytes,
            ),
        });
    }
    for (y, row) in img.pixels.chunks_exact_mut(w).enumerate() {
        let hi = if wide {
            swap_row(row)
        } else {
            convert_row(&scratch[y * w..(y + 1) * w], false, row);
            row.iter().copied().max().unwrap_or(0)
        };
        if hi > r.maxval {
            check_row(row, r.maxval, y as u32, &name)?;
        }
    }
    Ok(())
}

/// Read as much of `buf` as the input has; the count read.
fn read_full(input: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match input.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// Skip whitespace and `#` comments, then read a decimal number and the one byte that ends it.
/// `None` when the input ends or the next token is not a number (or overflows).
fn header_number(input: &mut impl BufRead) -> std::io::Result<Option<u64>> {
    let mut byte = [0u8; 1];
    // Skip separators.
    let first = loop {
        if input.read(&mut byte)? == 0 {
            return Ok(None);
        }
        match byte[0] {
            b'#' => {
                let mut comment = Vec::new();
                input.read_until(b'\n', &mut comment)?;
            }
            b if b.is_ascii_whitespace() => {}
            b => break b,
        }
    };
    if !first.is_ascii_digit() {
        return Ok(None);
    }
    let mut value = u64::from(first - b'0');
    loop {
        if input.read(&mut byte)? == 0 {
            return Ok(Some(value));
        }
        match byte[0] {
            b if b.is_ascii_digit() => {
                value = match value
                    .checked_mul(10)
                    .and_then(|v| v.checked_add(u64::from(b - b'0')))
                {
                    Some(v) => v,
                    None => return Ok(None),
                };
            }
            b if b.is_ascii_whitespace() => return Ok(Some(value)),
            b'#' => {
                let mut comment = Vec::new();
                input.read_until(b'\n', &mut comment)?;
                return Ok(Some(value));
            }
            _ => return Ok(None),
        }
    }
}

/// Read a PGM file.
pub fn read_pgm(path: &Path) -> Result<GrayImage, ImageError> {
    let mut r = PgmReader::open(path)?;
    let mut img = GrayImage::new(0, 0, 0);
    r.read_into(&mut img)?;
    Ok(img)
}

/// Read a PGM from any reader; `name` is used in error messages.
pub fn read_pgm_from(input: impl BufRead, name: &str) -> Result<GrayImage, ImageError> {
    let mut r = PgmReader::new(input, name)?;
    let mut img = GrayImage::new(0, 0, 0);
    r.read_into(&mut img)?;
    Ok(img)
}

/// Write `img` as binary P5 with maxval `2^bit_depth - 1` (two bytes per sample, big-endian, for
/// depths above 8 bits, as the format says).
pub fn write_pgm_to(img: &GrayImage, mut out: impl Write, name: &str) -> Result<(), ImageError> {
    let io = |source| ImageError::Io {
        path: name.to_string(),
        source,
    };
    if !(1..=16).contains(&img.bit_depth)
        || img.pixels.len() != img.width as usize * img.height as usize
        || img.width == 0
        || img.height == 0
    {
        return Err(ImageError::Unsupported {
            path: name.to_string(),
            what: format!(
                "cannot write a {}x{} {}-bit image of {} pixels",
                img.width,
                img.height,
                img.bit_depth,
                img.pixels.len()
            ),
        });
    }
    let maxval = max_for_depth(img.bit_depth);
    if let Some(i) = img.pixels.iter().position(|&p| p > maxval) {
        let w = img.width as usize;
        return Err(ImageError::AboveMaxval {
            path: name.to_string(),
            x: (i % w) as u32,
            y: (i / w) as u32,
            value: img.pixels[i],
            maxval,
        });
    }
    write!(out, "P5\n{} {}\n{}\n", img.width, img.height, maxval).map_err(io)?;
    let bytes: Vec<u8> = if maxval > 255 {
        img.pixels.iter().flat_map(|p| p.to_be_bytes()).collect()
    } else {
        img.pixels.iter().map(|&p| p as u8).collect()
    };
    out.write_all(&bytes).map_err(io)?;
    out.flush().map_err(io)
}

/// Write `img` to a PGM file (see [`write_pgm_to`]).
pub fn write_pgm(img: &GrayImage, path: &Path) -> Result<(), ImageError> {
    let file = File::create(path).map_err(io_err(path))?;
    write_pgm_to(img, BufWriter::new(file), &path.display().to_string())
}

#[cfg(test)]
mod tests;
