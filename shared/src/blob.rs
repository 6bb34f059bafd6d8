//! Blobs: connected components of foreground pixels, described by exact integer raw moments
//! (Eq. 4 of the paper with I = 1 on the region) and, at blob rate, by the features of their
//! equivalent ellipse (Eq. 5-10).
//!
//! Coordinates: column x to the right, row y downward, origin at the top-left pixel centre.

/// Exact raw moments of a binary region: `M_pq = sum over its pixels of x^p y^q`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RawMoments {
    pub m00: u64,
    pub m10: u64,
    pub m01: u64,
    pub m20: u64,
    pub m11: u64,
    pub m02: u64,
}

impl RawMoments {
    /// Add the pixel at (x, y) (the labeller adds whole runs at once; this is for regions built
    /// pixel by pixel, e.g. synthetic or simulated blobs).
    pub fn add_pixel(&mut self, x: u64, y: u64) {
        self.m00 += 1;
        self.m10 += x;
        self.m01 += y;
        self.m20 += x * x;
        self.m11 += x * y;
        self.m02 += y * y;
    }
}

/// Inclusive pixel bounding box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BBox {
    pub x_min: u16,
    pub y_min: u16,
    pub x_max: u16,
    pub y_max: u16,
}

/// Bit flags of a blob (`BlobFlags::TOUCHES_*` are the image borders).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BlobFlags(pub u8);

impl BlobFlags {
    pub const TOUCHES_LEFT: u8 = 1 << 0;
    pub const TOUCHES_RIGHT: u8 = 1 << 1;
    pub const TOUCHES_TOP: u8 = 1 << 2;
    pub const TOUCHES_BOTTOM: u8 = 1 << 3;
    /// A capacity overflow (runs per row, open blobs) may have cut pixels from this blob.
    pub const INCOMPLETE: u8 = 1 << 4;

    pub const fn contains(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
    pub const fn touches_border(self) -> bool {
        self.0 & 0x0f != 0
    }
}

/// A finished blob as the front end emits it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Blob {
    /// Frame number the blob was seen in (passed in by the caller; the analyser keeps no clock).
    pub frame: u32,
    pub moments: RawMoments,
    pub bbox: BBox,
    pub flags: BlobFlags,
}

/// Equivalent-ellipse features of a blob, fixed point (computed once per blob, never per pixel).
///
/// Units: `_q8` values are in 1/256 pixel; `aspect_q16` is Lmajor/Lminor in 1/65536 (>= 65536);
/// `orientation_mdeg` is the angle between the x axis and the major axis in milli-degrees, in
/// (-90000, 90000], measured with y pointing down as the image rows do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BlobFeatures {
    pub area: u32,
    pub cx_q8: i32,
    pub cy_q8: i32,
    /// Semi-axes of the equivalent ellipse as Eq. 8-9 print them (see reference/paper.toml).
    pub major_q8: u32,
    pub minor_q8: u32,
    pub orientation_mdeg: i32,
    pub aspect_q16: u32,
}
