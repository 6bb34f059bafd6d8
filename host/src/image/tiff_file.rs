//! TIFF grey images, single or multi-page, 8 or 16 bit unsigned (any compression the `tiff` crate
//! decodes). Pages are read one at a time, so a long multi-page recording is never held whole.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, Write};
use std::path::Path;

use tiff::ColorType;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::{GrayImage, ImageError, declared_depth, depth_for_max, io_err};
use crate::limits::check_image;

/// A TIFF colour layout in words ("RGB, 8 bit per sample").
fn layout_name(c: ColorType) -> String {
    let (what, bits) = match c {
        ColorType::Gray(b) => ("grey", b),
        ColorType::RGB(b) => ("RGB", b),
        ColorType::RGBA(b) => ("RGBA", b),
        ColorType::GrayA(b) => ("grey with alpha", b),
        ColorType::Palette(b) => ("palette", b),
        ColorType::CMYK(b) => ("CMYK", b),
        ColorType::YCbCr(b) => ("YCbCr", b),
        ColorType::CMYKA(b) => ("CMYK with alpha", b),
        ColorType::Lab(b) => ("Lab", b),
        ColorType::Multiband { bit_depth, .. } => ("several samples per pixel", bit_depth),
        _ => ("another colour type", 0),
    };
    if bits > 0 {
        format!("{what}, {bits} bit per sample")
    } else {
        what.to_string()
    }
}

/// A TIFF decoding error of page `page` of `name`; a file that ends early says so.
fn tiff_error(name: &str, page: usize, source: tiff::TiffError) -> ImageError {
    let path = format!("{name} (page {page})");
    match source {
        tiff::TiffError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            ImageError::Truncated {
                path,
                what: "the file ends inside this page's header or pixel data".into(),
            }
        }
        source => ImageError::Tiff { path, source },
    }
}

/// The pages of one TIFF file, decoded on demand.
#[derive(Debug)]
pub struct TiffPages<R: Read + Seek> {
    decoder: Decoder<R>,
    name: String,
    started: bool,
    done: bool,
    /// Index of the page the next call returns.
    page: usize,
}

/// Open a TIFF file for reading page by page.
pub fn read_tiff_pages(path: &Path) -> Result<TiffPages<BufReader<File>>, ImageError> {
    let file = File::open(path).map_err(io_err(path))?;
    TiffPages::new(
        BufReader::with_capacity(1 << 16, file),
        &path.display().to_string(),
    )
}

impl<R: Read + Seek> TiffPages<R> {
    /// `name` is used in error messages.
    pub fn new(input: R, name: &str) -> Result<Self, ImageError> {
        let decoder = Decoder::new(input).map_err(|source| tiff_error(name, 0, source))?;
        Ok(Self {
            decoder,
            name: name.to_string(),
            started: false,
            done: false,
            page: 0,
        })
    }

    fn tiff_err(&self, page: usize) -> impl Fn(tiff::TiffError) -> ImageError + '_ {
        move |source| tiff_error(&self.name, page, source)
    }

    /// The next page, `None` after the last one.
    pub fn next_page(&mut self) -> Result<Option<GrayImage>, ImageError> {
        let mut img = GrayImage::new(0, 0, 0);
        Ok(self.next_page_into(&mut img)?.then_some(img))
    }

    /// Decode the next page into `img` (reusing its buffer); `false` after the last one.
    pub fn next_page_into(&mut self, img: &mut GrayImage) -> Result<bool, ImageError> {
        if self.done {
            return Ok(false);
        }
        let page = self.page;
        if self.started {
            if !self.decoder.more_images() {
                self.done = true;
                return Ok(false);
            }
            self.decoder.next_image().map_err(self.tiff_err(page))?;
        }
        self.started = true;
        self.page += 1;
        let (w, h) = self.decoder.dimensions().map_err(self.tiff_err(page))?;
        // The header's size against the limits before the decoder allocates the page.
        if let Err(e) = check_image(u64::from(w), u64::from(h)) {
            self.done = true;
            return Err(ImageError::BadHeader {
                path: format!("{} (page {page})", self.name),
                what: e.to_string(),
            });
        }
        let color = self.decoder.colortype().map_err(self.tiff_err(page))?;
        let depth = match color {
            ColorType::Gray(8) => 8,
            ColorType::Gray(16) => 16,
            other => {
                self.done = true;
                return Err(ImageError::Unsupported {
                    path: format!("{} (page {page})", self.name),
                    what: format!(
                        "TIFF layout {} (frames must be one grey sample of 8 or 16 bit)",
                        layout_name(other)
                    ),
                });
            }
        };
        let data = match self.decoder.read_image() {
            Ok(d) => d,
            Err(e) => {
                self.done = true;
                return Err(self.tiff_err(page)(e));
            }
        };
        img.width = w;
        img.height = h;
        img.bit_depth = depth;
        img.pixels.clear();
        match data {
            DecodingResult::U8(v) => img.pixels.extend(v.iter().map(|&b| u16::from(b))),
            DecodingResult::U16(v) => img.pixels = v,
            _ => {
                self.done = true;
                return Err(ImageError::Unsupported {
                    path: format!("{} (page {page})", self.name),
                    what: "TIFF sample format (frames must be unsigned integers)".into(),
                });
            }
        }
        if depth == 16 {
            // MaxSampleValue: what the writer says the samples reach (a 10-bit camera: 1023).
            let declared = self
                .decoder
                .find_tag_unsigned::<u32>(Tag::MaxSampleValue)
                .ok()
                .flatten()
                .and_then(|m| u16::try_from(m).ok())
                .map(depth_for_max);
            img.bit_depth = declared_depth(declared, &img.pixels);
        }
        if img.pixels.len() != w as usize * h as usize {
            self.done = true;
            return Err(ImageError::Truncated {
                path: format!("{} (page {page})", self.name),
                what: format!(
                    "{} of {} pixels decoded",
                    img.pixels.len(),
                    w as u64 * h as u64
                ),
            });
        }
        Ok(true)
    }
}

/// Write grey 16-bit pages (uncompressed) into one TIFF: one page per image.
pub fn write_tiff_gray16_to<W: Write + Seek>(
    pages: &[GrayImage],
    out: W,
    name: &str,
) -> Result<(), ImageError> {
    let err = |source| ImageError::Tiff {
        path: name.to_string(),
        source,
    };
    let mut enc = tiff::encoder::TiffEncoder::new(out).map_err(err)?;
    for p in pages {
        enc.write_image::<tiff::encoder::colortype::Gray16>(p.width, p.height, &p.pixels)
            .map_err(err)?;
    }
    Ok(())
}

/// Write grey 16-bit pages to a TIFF file.
pub fn write_tiff_gray16(pages: &[GrayImage], path: &Path) -> Result<(), ImageError> {
    let file = File::create(path).map_err(io_err(path))?;
    write_tiff_gray16_to(pages, BufWriter::new(file), &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use super::*;

    fn page(w: u32, h: u32, seed: u16) -> GrayImage {
        let mut img = GrayImage::new(w, h, 16);
        for (i, p) in img.pixels.iter_mut().enumerate() {
            *p = (i as u16).wrapping_mul(977).wrapping_add(seed);
        }
        img
    }

    #[test]
    fn multi_page_16_bit_round_trips() {
        let pages = [page(5, 4, 1), page(5, 4, 2), page(5, 4, 3)];
        let mut buf = Cursor::new(Vec::new());
        write_tiff_gray16_to(&pages, &mut buf, "mem").unwrap();
        buf.set_position(0);
        let mut r = TiffPages::new(buf, "mem.tif").unwrap();
        for want in &pages {
            assert_eq!(&r.next_page().unwrap().unwrap(), want);
        }
        assert!(r.next_page().unwrap().is_none());
        assert!(r.next_page().unwrap().is_none());
    }

    #[test]
    fn max_sample_value_gives_the_significant_bits_when_the_pixels_fit() {
        let tagged = |pixels: &[u16], max: u16| {
            let mut buf = Cursor::new(Vec::new());
            let mut enc = tiff::encoder::TiffEncoder::new(&mut buf).unwrap();
            let mut img = enc
                .new_image::<tiff::encoder::colortype::Gray16>(pixels.len() as u32, 1)
                .unwrap();
            img.encoder().write_tag(Tag::MaxSampleValue, max).unwrap();
            img.write_data(pixels).unwrap();
            buf.set_position(0);
            TiffPages::new(buf, "t.tif")
                .unwrap()
                .next_page()
                .unwrap()
                .unwrap()
        };
        assert_eq!(tagged(&[0, 4000, 4095], 4095).bit_depth, 12);
        // A tag the data contradict is not believed.
        assert_eq!(tagged(&[0, 5000], 1023).bit_depth, 16);
    }

    #[test]
    fn eight_bit_grey_is_read() {
        let mut buf = Cursor::new(Vec::new());
        let mut enc = tiff::encoder::TiffEncoder::new(&mut buf).unwrap();
        enc.write_image::<tiff::encoder::colortype::Gray8>(3, 1, &[0, 100, 255])
            .unwrap();
        buf.set_position(0);
        let img = TiffPages::new(buf, "g8.tif")
            .unwrap()
            .next_page()
            .unwrap()
            .unwrap();
        assert_eq!(img.bit_depth, 8);
        assert_eq!(img.pixels, vec![0, 100, 255]);
    }

    #[test]
    fn colour_and_truncated_tiffs_are_named_errors() {
        let mut buf = Cursor::new(Vec::new());
        let mut enc = tiff::encoder::TiffEncoder::new(&mut buf).unwrap();
        enc.write_image::<tiff::encoder::colortype::RGB8>(2, 1, &[1, 2, 3, 4, 5, 6])
            .unwrap();
        buf.set_position(0);
        let err = TiffPages::new(buf, "rgb.tif")
            .unwrap()
            .next_page()
            .unwrap_err();
        assert!(matches!(err, ImageError::Unsupported { .. }), "{err}");
        assert!(err.to_string().contains("rgb.tif"), "{err}");

        let mut buf = Cursor::new(Vec::new());
        write_tiff_gray16_to(&[page(64, 64, 0)], &mut buf, "mem").unwrap();
        let bytes = buf.into_inner();
        for cut in [4, 16, bytes.len() / 2, bytes.len() - 10] {
            let data = Cursor::new(bytes[..cut].to_vec());
            let res = TiffPages::new(data, "cut.tif").and_then(|mut r| r.next_page());
            let err = match res {
                Err(e) => e,
                Ok(p) => panic!("cut at {cut} read as {:?}", p.map(|p| p.format())),
            };
            assert!(err.to_string().contains("cut.tif"), "{err}");
        }
    }
}

#[cfg(test)]
mod no_panic {
    use std::io::Cursor;

    use proptest::prelude::*;

    use super::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// A valid two-page TIFF with bytes flipped or cut: pages or errors, never a panic.
        #[test]
        fn damaged_tiffs_never_panic(flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6), cut in any::<prop::sample::Index>()) {
            let page = GrayImage { width: 9, height: 7, bit_depth: 16, pixels: (0..63).collect() };
            let mut buf = Cursor::new(Vec::new());
            write_tiff_gray16_to(&[page.clone(), page], &mut buf, "mem").unwrap();
            let mut bytes = buf.into_inner();
            for (i, v) in flips {
                let k = i.index(bytes.len());
                bytes[k] ^= v;
            }
            let keep = cut.index(bytes.len() + 1);
            bytes.truncate(keep.max(8));
            if let Ok(mut pages) = TiffPages::new(Cursor::new(bytes), "d.tif") {
                for _ in 0..4 {
                    match pages.next_page() {
                        Ok(Some(p)) => prop_assert_eq!(p.pixels.len(), p.width as usize * p.height as usize),
                        _ => break,
                    }
                }
            }
        }
    }
}
