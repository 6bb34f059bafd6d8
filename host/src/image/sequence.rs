//! A recording as a stream of frames: folders of PGM/TIFF/PNG files sorted by name, single files,
//! multi-page TIFFs, in the order given. Frames are decoded one at a time into the caller's buffer,
//! and every frame must have the first frame's size and bit depth.

use std::cmp::Ordering;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use super::{
    FileKind, FrameFormat, GrayImage, ImageError, TiffPages, io_err, read_pgm_file_into, read_png,
    read_tiff_pages,
};

/// Compare file names with runs of digits as numbers ("f9" < "f10"), so unpadded frame numbers
/// also sort in time order; zero-padded names sort as plain text would.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a.as_bytes(), b.as_bytes());
    loop {
        match (a.first(), b.first()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(x), Some(y)) if x.is_ascii_digit() && y.is_ascii_digit() => {
                let da = a.iter().take_while(|c| c.is_ascii_digit()).count();
                let db = b.iter().take_while(|c| c.is_ascii_digit()).count();
                let (na, nb) = (trim_zeros(&a[..da]), trim_zeros(&b[..db]));
                let ord = na
                    .len()
                    .cmp(&nb.len())
                    .then_with(|| na.cmp(nb))
                    .then(da.cmp(&db));
                if ord != Ordering::Equal {
                    return ord;
                }
                a = &a[da..];
                b = &b[db..];
            }
            (Some(x), Some(y)) => {
                if x != y {
                    return x.cmp(y);
                }
                a = &a[1..];
                b = &b[1..];
            }
        }
    }
}

fn trim_zeros(d: &[u8]) -> &[u8] {
    let k = d.iter().take_while(|&&c| c == b'0').count();
    &d[k..]
}

/// Where a frame came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameInfo {
    /// 0-based index in the whole sequence.
    pub index: u64,
    pub path: PathBuf,
    /// Page within a multi-page TIFF (0 otherwise).
    pub page: usize,
}

/// The frames of a recording, decoded on demand.
#[derive(Debug)]
pub struct FrameSequence {
    files: Vec<PathBuf>,
    next_file: usize,
    tiff: Option<(PathBuf, usize, TiffPages<BufReader<File>>)>,
    format: Option<FrameFormat>,
    frames: u64,
    /// The bytes of the last PGM file, reused.
    scratch: Vec<u8>,
    /// Significant bits given by the user (`--bit-depth`); `None`: from the files and the data.
    bit_depth: Option<u8>,
    /// Read every file at its sample depth (no detection from the data).
    sample_depth: bool,
    /// How the significant bits were found (set with the first frame), and its text.
    first_source: Option<DepthSource>,
    depth_source: String,
}

/// Where the significant bits of a sequence come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum DepthSource {
    Given,
    File,
    Data,
}

impl FrameSequence {
    /// Resolve `paths` (folders are listed, their frame files sorted by name) without reading
    /// pixels. An empty folder, or a file of unknown kind, is an error.
    pub fn open(paths: &[PathBuf]) -> Result<Self, ImageError> {
        let mut files = Vec::new();
        for path in paths {
            if path.is_dir() {
                let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                    .map_err(io_err(path))?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.is_file() && FileKind::of(p).is_some())
                    .collect();
                if found.is_empty() {
                    return Err(ImageError::NoFrames {
                        path: path.display().to_string(),
                    });
                }
                found.sort_by(|a, b| natural_cmp(&file_name(a), &file_name(b)));
                files.extend(found);
            } else if !path.exists() {
                return Err(ImageError::Missing {
                    path: path.display().to_string(),
                });
            } else if FileKind::of(path).is_some() {
                files.push(path.clone());
            } else {
                return Err(ImageError::UnknownFormat {
                    path: path.display().to_string(),
                });
            }
        }
        if files.is_empty() {
            return Err(ImageError::NoFrames {
                path: "(no paths given)".into(),
            });
        }
        Ok(Self {
            files,
            next_file: 0,
            tiff: None,
            format: None,
            frames: 0,
            scratch: Vec::new(),
            bit_depth: None,
            sample_depth: false,
            first_source: None,
            depth_source: String::new(),
        })
    }

    /// Read every frame with `bits` significant bits (`None`: from the files and the data, see
    /// [`FrameSequence::depth_source`]). A pixel above `2^bits - 1` is an error naming it.
    pub fn set_bit_depth(&mut self, bits: Option<u8>) {
        self.bit_depth = bits;
    }

    /// Read every file at the depth of its samples (the PGM maxval, PNG/TIFF sample size): for
    /// readers to whom the grey levels' resolution does not matter (CT slices).
    pub fn keep_sample_depth(&mut self) {
        self.sample_depth = true;
    }

    /// How the significant bits were found, once the first frame is read: "given",
    /// "from the PGM maxval", "from the data", ...
    pub fn depth_source(&self) -> &str {
        &self.depth_source
    }

    /// The files in reading order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// The number of frames if known without decoding (no TIFFs, which may hold several pages).
    pub fn len_hint(&self) -> Option<u64> {
        let any_tiff = self
            .files
            .iter()
            .any(|f| FileKind::of(f) == Some(FileKind::Tiff));
        (!any_tiff).then_some(self.files.len() as u64)
    }

    /// The format of the first frame, once it has been read.
    pub fn format(&self) -> Option<FrameFormat> {
        self.format
    }

    /// Frames read so far.
    pub fn frames_read(&self) -> u64 {
        self.frames
    }

    /// Decode the next frame into `img` (its buffer is reused). `Ok(None)` at the end.
    pub fn next_into(&mut self, img: &mut GrayImage) -> Result<Option<FrameInfo>, ImageError> {
        loop {
            if let Some((path, page, pages)) = &mut self.tiff {
                if pages.next_page_into(img)? {
                    let info = FrameInfo {
                        index: self.frames,
                        path: path.clone(),
                        page: *page,
                    };
                    *page += 1;
                    return self.accept(img, info).map(Some);
                }
                self.tiff = None;
            }
            let Some(path) = self.files.get(self.next_file).cloned() else {
                return Ok(None);
            };
            self.next_file += 1;
            match FileKind::of(&path) {
                Some(FileKind::Pgm) => read_pgm_file_into(&path, img, &mut self.scratch)?,
                Some(FileKind::Png) => *img = read_png(&path)?,
                Some(FileKind::Tiff) => {
                    let pages = read_tiff_pages(&path)?;
                    self.tiff = Some((path, 0, pages));
                    continue;
                }
                None => {
                    return Err(ImageError::UnknownFormat {
                        path: path.display().to_string(),
                    });
                }
            }
            let info = FrameInfo {
                index: self.frames,
                path,
                page: 0,
            };
            return self.accept(img, info).map(Some);
        }
    }

    /// The significant bits of `img` under the sequence's rule, and where they came from.
    fn depth_of(&self, img: &GrayImage) -> (u8, DepthSource) {
        if let Some(b) = self.bit_depth {
            return (b, DepthSource::Given);
        }
        if let (Some(f), Some(source)) = (self.format, self.first_source) {
            // Every frame is read at the first frame's depth (a later frame that needs more is
            // an error, not a silent change of the threshold's resolution). A deeper file later
            // on is held to the first frame's bits; a shallower one is a format change (below).
            return (f.bit_depth, source);
        }
        if img.bit_depth == 16 && !self.sample_depth {
            // 16-bit samples with no declaration: 10- and 12-bit cameras write these.
            (super::depth_from_data(&img.pixels), DepthSource::Data)
        } else {
            (img.bit_depth, DepthSource::File)
        }
    }

    fn accept(&mut self, img: &mut GrayImage, info: FrameInfo) -> Result<FrameInfo, ImageError> {
        let sample_bits = img.bit_depth;
        let (bits, source) = self.depth_of(img);
        let frame_path = || {
            if info.page > 0 {
                format!("{} (page {})", info.path.display(), info.page)
            } else {
                info.path.display().to_string()
            }
        };
        if self.format.is_none() {
            self.first_source = Some(source);
            self.depth_source = match source {
                DepthSource::Given => "given (--bit-depth)".to_string(),
                DepthSource::File => format!("from the file ({sample_bits}-bit samples)"),
                DepthSource::Data => format!(
                    "from the data (16-bit samples, largest pixel of the first frame {}; --bit-depth sets them)",
                    img.pixels.iter().copied().max().unwrap_or(0)
                ),
            };
        }
        if bits > sample_bits {
            return Err(ImageError::Unsupported {
                path: frame_path(),
                what: format!(
                    "--bit-depth {bits} is more than its {sample_bits}-bit samples hold (give at most {sample_bits})"
                ),
            });
        }
        if bits < sample_bits || source == DepthSource::Given {
            let max = super::max_for_depth(bits);
            if let Some(i) = img.pixels.iter().position(|&p| p > max) {
                let w = img.width.max(1) as usize;
                return Err(ImageError::AboveDepth {
                    path: frame_path(),
                    x: (i % w) as u32,
                    y: (i / w) as u32,
                    value: img.pixels[i],
                    max,
                    bits,
                    source_of_bits: self.depth_source.clone(),
                });
            }
            img.bit_depth = bits;
        }
        let got = img.format();
        match self.format {
            None => self.format = Some(got),
            Some(expected) if expected != got => {
                return Err(ImageError::FormatChange {
                    path: frame_path(),
                    frame: info.index,
                    expected,
                    got,
                });
            }
            Some(_) => {}
        }
        self.frames += 1;
        Ok(info)
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::super::{write_pgm, write_tiff_gray16};
    use super::*;

    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> Self {
            let p = std::env::temp_dir().join(format!("rebound-seq-{tag}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            Self(p)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn frame(w: u32, h: u32, depth: u8, value: u16) -> GrayImage {
        let mut img = GrayImage::new(w, h, depth);
        img.pixels.fill(value);
        img
    }

    fn read_all(seq: &mut FrameSequence) -> Result<Vec<(u16, FrameInfo)>, ImageError> {
        let mut img = GrayImage::new(0, 0, 0);
        let mut out = Vec::new();
        while let Some(info) = seq.next_into(&mut img)? {
            out.push((img.pixels[0], info));
        }
        Ok(out)
    }

    #[test]
    fn natural_order() {
        let mut v = vec!["f10.pgm", "f9.pgm", "f009b.pgm", "f0011.pgm", "a.pgm"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(v, ["a.pgm", "f9.pgm", "f009b.pgm", "f10.pgm", "f0011.pgm"]);
    }

    #[test]
    fn folder_is_read_in_name_order_and_other_files_ignored() {
        let d = TempDir::new("order");
        for i in [3u16, 1, 10, 2] {
            write_pgm(&frame(4, 3, 10, i), &d.0.join(format!("frame_{i}.pgm"))).unwrap();
        }
        std::fs::write(d.0.join("notes.txt"), "not a frame").unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        assert_eq!(seq.len_hint(), Some(4));
        let got = read_all(&mut seq).unwrap();
        let values: Vec<u16> = got.iter().map(|g| g.0).collect();
        assert_eq!(values, [1, 2, 3, 10]);
        assert_eq!(got[3].1.index, 3);
        assert_eq!(seq.format().unwrap().bit_depth, 10);
    }

    #[test]
    fn multi_page_tiff_is_streamed() {
        let d = TempDir::new("tiff");
        let path = d.0.join("rec.tif");
        let pages: Vec<GrayImage> = (0..5).map(|i| frame(6, 2, 16, 100 + i)).collect();
        write_tiff_gray16(&pages, &path).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&path)).unwrap();
        assert_eq!(seq.len_hint(), None);
        let got = read_all(&mut seq).unwrap();
        assert_eq!(
            got.iter().map(|g| g.0).collect::<Vec<_>>(),
            [100, 101, 102, 103, 104]
        );
        assert_eq!(got[4].1.page, 4);
    }

    #[test]
    fn sixteen_bit_samples_are_read_at_the_bits_their_data_need() {
        let d = TempDir::new("depth");
        // 10-bit data in 16-bit samples (PGM maxval 65535): read as 10 bit.
        write_pgm(&frame(4, 3, 16, 1000), &d.0.join("f1.pgm")).unwrap();
        write_pgm(&frame(4, 3, 16, 700), &d.0.join("f2.pgm")).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        read_all(&mut seq).unwrap();
        assert_eq!(seq.format().unwrap().bit_depth, 10);
        assert!(seq.depth_source().contains("from the data"));
        // A later frame that needs more bits is an error naming it and the remedy.
        write_pgm(&frame(4, 3, 16, 3000), &d.0.join("f3.pgm")).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        let err = read_all(&mut seq).unwrap_err().to_string();
        assert!(
            err.contains("f3.pgm") && err.contains("--bit-depth"),
            "{err}"
        );
        // Given bits are used as given.
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        seq.set_bit_depth(Some(12));
        read_all(&mut seq).unwrap();
        assert_eq!(seq.format().unwrap().bit_depth, 12);
        // Declared bits (a 12-bit PGM) are not second-guessed from a dark first frame.
        let e = TempDir::new("depth12");
        write_pgm(&frame(4, 3, 12, 5), &e.0.join("f1.pgm")).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&e.0)).unwrap();
        read_all(&mut seq).unwrap();
        assert_eq!(seq.format().unwrap().bit_depth, 12);
        assert_eq!(crate::image::depth_from_data(&[0, 300]), 10);
        assert_eq!(crate::image::depth_from_data(&[2047]), 12);
        assert_eq!(crate::image::depth_from_data(&[3]), 8);
        assert_eq!(crate::image::declared_depth(Some(10), &[1023]), 10);
        assert_eq!(crate::image::declared_depth(Some(10), &[64 * 1023]), 16);
    }

    #[test]
    fn size_or_depth_change_mid_sequence_names_the_file() {
        let d = TempDir::new("change");
        write_pgm(&frame(4, 3, 16, 1), &d.0.join("f1.pgm")).unwrap();
        write_pgm(&frame(4, 3, 16, 2), &d.0.join("f2.pgm")).unwrap();
        write_pgm(&frame(5, 3, 16, 3), &d.0.join("f3.pgm")).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        let err = read_all(&mut seq).unwrap_err();
        let msg = err.to_string();
        assert!(
            matches!(err, ImageError::FormatChange { frame: 2, .. }),
            "{msg}"
        );
        assert!(
            msg.contains("f3.pgm") && msg.contains("5x3") && msg.contains("4x3"),
            "{msg}"
        );

        // A declared depth (12-bit PGMs) then another (10 bit): a change of format.
        write_pgm(&frame(4, 3, 12, 1), &d.0.join("f1.pgm")).unwrap();
        write_pgm(&frame(4, 3, 12, 2), &d.0.join("f2.pgm")).unwrap();
        write_pgm(&frame(4, 3, 10, 3), &d.0.join("f3.pgm")).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        let err = read_all(&mut seq).unwrap_err();
        assert!(err.to_string().contains("10-bit"), "{err}");

        let tif = d.0.join("pages.tif");
        write_tiff_gray16(&[frame(4, 3, 16, 1), frame(4, 4, 16, 1)], &tif).unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&tif)).unwrap();
        let err = read_all(&mut seq).unwrap_err();
        assert!(err.to_string().contains("pages.tif (page 1)"), "{err}");
    }

    #[test]
    fn empty_folder_unknown_file_and_bad_frame_are_errors() {
        let d = TempDir::new("empty");
        std::fs::write(d.0.join("readme.txt"), "x").unwrap();
        let err = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap_err();
        assert!(matches!(err, ImageError::NoFrames { .. }), "{err}");
        assert!(
            err.to_string().contains(&d.0.display().to_string()),
            "{err}"
        );

        let err = FrameSequence::open(&[d.0.join("readme.txt")]).unwrap_err();
        assert!(matches!(err, ImageError::UnknownFormat { .. }), "{err}");
        let err = FrameSequence::open(&[d.0.join("missing.pgm")]).unwrap_err();
        assert!(err.to_string().contains("missing.pgm"), "{err}");

        write_pgm(&frame(4, 3, 16, 1), &d.0.join("a.pgm")).unwrap();
        std::fs::write(d.0.join("b.pgm"), b"P5 4 3 65535\n\x00\x01").unwrap();
        let mut seq = FrameSequence::open(std::slice::from_ref(&d.0)).unwrap();
        let mut img = GrayImage::new(0, 0, 0);
        assert!(seq.next_into(&mut img).unwrap().is_some());
        let err = seq.next_into(&mut img).unwrap_err();
        assert!(
            matches!(err, ImageError::Truncated { .. }) && err.to_string().contains("b.pgm"),
            "{err}"
        );
    }
}
